"""Shared test configuration: benchmarks marked ``slow`` run only with ``-m slow``; property
tests are derandomized (the same examples every run) when ``CI`` is set in the environment."""

import os

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, database=None, deadline=None,
                          print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


def pytest_collection_modifyitems(config, items):
    if "slow" in (config.getoption("-m") or ""):
        return
    skip = pytest.mark.skip(reason="slow benchmark: run with -m slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
