"""Optional packages: the one place that imports a package behind an extra.

Every feature that needs a package outside the core dependencies asks
:func:`require` for it. A missing package raises
:class:`~stitchmesh.errors.MissingPackageError` (an ``InputError`` and an
``ImportError``), which the command line turns into exit status 2 and one line
with the pip command.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import MissingPackageError

EXTRAS = {
    "matplotlib": "plot",
    "h5py": "xdmf",
    "skfem": "fem",
    "pypardiso": "solvers",
    "pyamg": "solvers",
    "threadpoolctl": "solvers",
    "pymetis": "partition",
    "dask": "sweep",
    "distributed": "sweep",
    "pyarrow": "sweep",
    "gmsh": "bench",
    "pyvista": "bench",
}
"""The stitchmesh extra that installs each optional module (by import name)."""

PACKAGES = {"skfem": "scikit-fem", "distributed": "dask[distributed]", "dask": "dask"}
"""The PyPI name of an optional module where it differs from its import name."""


def require(module: str, feature: str, *, extra: str | None = None) -> ModuleType:
    """Import an optional module, or say how to install it.

    Parameters
    ----------
    module : str
        The module's import name, e.g. ``"pymetis"`` or ``"pyarrow.parquet"``.
    feature : str
        What needs it, for the message, e.g. ``"partitioning"`` or ``"writing .xdmf"``.
    extra : str, optional
        The stitchmesh extra that installs it; by default the one :data:`EXTRAS`
        names for the module's top-level package.

    Returns
    -------
    module
        The imported module.

    Raises
    ------
    MissingPackageError
        If the module (or a package it needs) is not installed.
    """
    top = module.partition(".")[0]
    try:
        return importlib.import_module(module)
    except ImportError as error:
        missing = (getattr(error, "name", None) or top).partition(".")[0]
        if missing != top and missing in EXTRAS:
            top = missing  # the optional module is there, a package it needs is not
        raise MissingPackageError(feature, PACKAGES.get(top, top),
                                  extra or EXTRAS.get(top, top)) from None


def available(module: str) -> bool:
    """Whether an optional module can be imported (without raising)."""
    try:
        importlib.import_module(module)
    except ImportError:
        return False
    return True
