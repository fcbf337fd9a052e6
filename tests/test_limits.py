"""Resource estimates: requests too large for the machine are refused before allocation."""

import time

import numpy as np
import pytest

import stitchmesh as sm
from stitchmesh import limits
from stitchmesh.errors import InputError, ParameterError, ResourceError


def square(divisions):
    return sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], divisions)


@pytest.mark.parametrize("build", [
    lambda: sm.box(divisions=(9223372036854775807, 1, 1)),
    lambda: sm.box(divisions=(10**6, 10**6, 10**6), order=2),
    lambda: sm.quadrilateral([[0, 0], [1, 0], [1, 1], [0, 1]], (10**9, 10**9)),
    lambda: sm.extrude(square((2, 2)), 1.0, 100_000_000),
    lambda: sm.box_with_spherical_notch((1, 1, 1), 0.5, (10**6, 10**3)),
    lambda: sm.line([0, 0], [1, 0], 10**12),
    lambda: sm.quarter_annulus((1, 1), (2, 2), (10**6, 10**6), origin=(0, 0)),
])
def test_huge_shapes_are_refused_at_once_with_the_estimate_and_the_limit(build, monkeypatch):
    monkeypatch.setenv("STITCHMESH_MEMORY_LIMIT", str(24e9))  # the memory available varies
    start = time.perf_counter()
    with pytest.raises(ResourceError, match="more than the limit") as caught:
        build()
    assert time.perf_counter() - start < 5.0  # building any of them would take minutes
    error = caught.value
    assert error.estimate > error.limit == limits.memory_limit()
    assert error.field in ("divisions", "layers")
    assert isinstance(error, InputError)


def test_a_200_cubed_box_fits_a_24_gb_machine(monkeypatch):
    monkeypatch.setenv("STITCHMESH_MEMORY_LIMIT", str(24e9))
    limits.check_mesh_size(200**3, 8, "a box")  # 5.1 GB: accepted
    with pytest.raises(ResourceError):
        limits.check_mesh_size(400**3, 8, "a box")


def test_the_limit_can_be_set_in_the_environment(monkeypatch):
    monkeypatch.setenv("STITCHMESH_MEMORY_LIMIT", "1e6")
    assert limits.memory_limit() == 10**6
    with pytest.raises(ResourceError, match=r"1 MB") as caught:
        sm.box(divisions=(20, 20, 20))
    assert caught.value.limit == 10**6
    monkeypatch.setenv("STITCHMESH_MEMORY_LIMIT", "lots")
    with pytest.raises(ResourceError, match="STITCHMESH_MEMORY_LIMIT"):
        limits.memory_limit()


def test_format_bytes():
    assert limits.format_bytes(512) == "512 bytes"
    assert limits.format_bytes(5.12e9) == "5.12 GB"
    assert limits.format_bytes(2**63 * 640) == "5.9e+21 bytes"


def test_a_grading_whose_elements_vanish_is_named():
    with pytest.raises(ParameterError, match="grading") as caught:
        sm.box(divisions=(400, 1, 1), grading=10.0)
    assert caught.value.field == "grading"
    mesh = sm.box(divisions=(10, 1, 1), grading=10.0 ** (12 / 9) * 0.999)  # just inside
    assert np.isfinite(mesh.points).all()


def test_numbers_on_a_large_mesh_are_refused_before_drawing():
    pytest.importorskip("matplotlib")
    from stitchmesh.plot import plot_mesh

    mesh = square((80, 80))
    start = time.perf_counter()
    with pytest.raises(ResourceError, match="node numbers") as caught:
        plot_mesh(mesh, numbers=True)
    assert time.perf_counter() - start < 2.0
    assert (caught.value.estimate, caught.value.limit) == (mesh.n, limits.MAX_NUMBERED_NODES)


def test_a_resolution_too_large_is_refused_before_rendering(tmp_path):
    pytest.importorskip("matplotlib")
    from stitchmesh.plot import plot_mesh, save_figure

    figure = plot_mesh(square((2, 2))).get_figure()
    with pytest.raises(ResourceError, match="pixels") as caught:
        save_figure(figure, tmp_path / "x.png", dpi=30000)
    assert caught.value.field == "dpi"
    for dpi in (0, -1, float("nan"), "300"):
        with pytest.raises(ParameterError, match="dpi"):
            save_figure(figure, tmp_path / "x.png", dpi=dpi)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("solver", ["banded", "sparse", "auto"])
def test_a_solve_that_cannot_fit_is_refused_with_the_estimate(monkeypatch, solver):
    import scipy.sparse as sp

    from stitchmesh.fem.solvers import solve_system

    matrix = sp.diags([-np.ones(999), 4 * np.ones(1000), -np.ones(999)], [-1, 0, 1]).tocsr()
    monkeypatch.setenv("STITCHMESH_MEMORY_LIMIT", "1000")
    with pytest.raises(ResourceError, match="more than the limit of 1 kB") as caught:
        solve_system(matrix, np.ones(1000), solver)
    assert caught.value.field == "solver" and caught.value.estimate > 1000
    monkeypatch.delenv("STITCHMESH_MEMORY_LIMIT")
    x, _ = solve_system(matrix, np.ones(1000), solver)
    assert np.allclose(matrix @ x, 1.0)


def test_generate_lines_are_refused_by_their_total_before_any_is_expanded(tmp_path):
    import tracemalloc

    path = tmp_path / "m.inp"
    path.write_text("*NODE\n1, 0, 0\n2, 1, 0\n3, 1, 1\n4, 0, 1\n*ELEMENT, TYPE=CPS4\n"
                    "1, 1, 2, 3, 4\n" + "".join(f"*NSET, NSET=s{k}, GENERATE\n1, 20000000, 1\n"
                                                for k in range(60)))
    tracemalloc.start()
    with pytest.raises(ResourceError, match="1,200,000,000 numbers in all"):
        sm.read(path)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 10_000_000  # one line's 20 M numbers would be 1.3 GB
