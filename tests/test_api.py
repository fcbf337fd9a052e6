"""The public API: what ``__all__`` promises exists, and the entry point is installed."""

import importlib.metadata
import inspect
import subprocess
import sys

import pytest

import stitchmesh


def test_every_name_in___all___exists_and_is_documented():
    assert len(set(stitchmesh.__all__)) == len(stitchmesh.__all__)
    for name in stitchmesh.__all__:
        value = getattr(stitchmesh, name)
        if callable(value):
            assert inspect.getdoc(value), f"{name} has no docstring"


def test_console_script_points_at_the_cli_main():
    entry_points = importlib.metadata.entry_points(group="console_scripts")
    (script,) = [e for e in entry_points if e.name == "stitchmesh"]
    assert script.load() is stitchmesh.cli.main


def test_version_matches_the_package_metadata():
    assert stitchmesh.__version__ == importlib.metadata.version("stitchmesh")


def _imported_after(code: str) -> set[str]:
    """The top-level packages a fresh interpreter has imported after running `code`."""
    script = f"import sys\n{code}\nprint(' '.join(sorted(sys.modules)))"
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            check=True)
    return set(result.stdout.split())


HEAVY = {"numpy", "scipy", "scipy.sparse", "meshio", "tqdm", "matplotlib"}


def test_importing_the_package_loads_no_numpy_scipy_or_meshio():
    assert not HEAVY & _imported_after("import stitchmesh")


def test_every_public_name_resolves_lazily_to_its_module_object():
    from stitchmesh import compose, load_model
    from stitchmesh.composition import compose as composition_compose
    from stitchmesh.model import build_model
    from stitchmesh.model import load_model as model_load_model

    assert compose is composition_compose and load_model is model_load_model
    assert stitchmesh.build_model is build_model
    assert {"load_model", "build_model", "compose", "Mesh"} <= set(stitchmesh.__all__)
    assert set(stitchmesh.__all__) <= set(dir(stitchmesh))
    assert stitchmesh.io.read is stitchmesh.read  # a submodule, as after an eager import


def test_a_function_named_as_its_module_stays_the_function_after_the_module_is_imported():
    code = ("import stitchmesh, stitchmesh.stitch, stitchmesh.renumber\n"
            "print(callable(stitchmesh.stitch), callable(stitchmesh.renumber),"
            " type(stitchmesh.stitch).__name__)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.split() == ["True", "True", "function"]
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        stitchmesh.no_such_name  # noqa: B018
