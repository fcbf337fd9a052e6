"""Shared test configuration: benchmarks marked ``slow`` run only with ``-m slow``; property
tests are derandomized (the same examples every run) when ``CI`` is set in the environment;
the XDMF cases of a test parametrized by format skip without h5py (meshio's XDMF needs it)."""

import os

import pytest
from hypothesis import settings

from stitchmesh.optional import available

settings.register_profile("ci", derandomize=True, database=None, deadline=None,
                          print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


def _xdmf_case(item) -> bool:
    params = getattr(getattr(item, "callspec", None), "params", {})
    return params.get("file_format") == "xdmf" or params.get("suffix") in (".xdmf", ".xmf")


def pytest_collection_modifyitems(config, items):
    if not available("h5py"):
        no_h5py = pytest.mark.skip(reason="h5py is not installed (pip install "
                                          "'stitchmesh[xdmf]'): meshio's XDMF needs it")
        for item in items:
            if _xdmf_case(item):
                item.add_marker(no_h5py)
    if "slow" in (config.getoption("-m") or ""):
        return
    skip = pytest.mark.skip(reason="slow benchmark: run with -m slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
