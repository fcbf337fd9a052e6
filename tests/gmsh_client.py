"""Gmsh's own reader, for tests that check what Gmsh sees in a file stitchmesh wrote."""

from contextlib import contextmanager

import pytest


@contextmanager
def opened_in_gmsh(path):
    """The ``gmsh`` module with `path` open in a fresh session (skips without gmsh)."""
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        yield gmsh
    finally:
        gmsh.finalize()
