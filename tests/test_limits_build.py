"""The whole build's size, estimated from the model before anything is meshed
(stitchmesh.model.estimate): exact cell counts, an upper bound of the peak memory within a
small factor, and requests beyond the limit refused before any allocation."""

import time
import tracemalloc

import pytest
from cli_promise import assert_clean_error, hidden_files, run_cli
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from stitchmesh.errors import ModelError, ResourceError
from stitchmesh.limits import BASE_BYTES
from stitchmesh.model import build_model, load_model
from stitchmesh.model.estimate import check_build, estimate_build

SQUARE = "vertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]"


def shape_table(shape: str, n: int, m: int) -> str:
    """A subarea of `shape` with divisions from n and m (n even)."""
    return {
        "quadrilateral": f'shape = "quadrilateral"\n{SQUARE}\ndivisions = [{n}, {m}]',
        "box": f'shape = "box"\nsize = [1.0, 1.0, 1.0]\ndivisions = [{n}, {m}, 2]',
        "line": f'shape = "line"\nstart = [0.0, 0.0]\nend = [1.0, 0.0]\ndivisions = {n * m}',
        "polyline": f'shape = "polyline"\npoints = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]\n'
                    f'divisions = [{n}, {m}]',
        "notched_rectangle": f'shape = "notched_rectangle"\nsize = [2.0, 1.0]\n'
                             f'notch_radii = [0.4, 0.4]\ndivisions = [{n}, {m}, 3]',
        "quarter_annulus": f'shape = "quarter_annulus"\ninner_radii = [1.0, 1.0]\n'
                           f'outer_radii = [2.0, 2.0]\ndivisions = [{n}, {m}]',
        "quarter_ellipse": f'shape = "quarter_ellipse"\nradii = [1.0, 1.0]\n'
                           f'divisions = [{n}, {m}, 2]',
        "rectangle_with_hole": f'shape = "rectangle_with_hole"\nsize = [2.0, 2.0]\n'
                               f'hole_radii = [0.5, 0.5]\ndivisions = [{n}, {n}, {m}]',
        "box_with_cylindrical_hole": f'shape = "box_with_cylindrical_hole"\n'
                                     f'size = [2.0, 2.0, 1.0]\nhole_radius = 0.5\n'
                                     f'divisions = [{n}, {n}, 2, {m}]',
        "box_with_spherical_cavity": f'shape = "box_with_spherical_cavity"\n'
                                     f'size = [2.0, 2.0, 2.0]\ncavity_radius = 0.5\n'
                                     f'divisions = [{n}, {m}]',
        "box_with_spherical_notch": f'shape = "box_with_spherical_notch"\n'
                                    f'size = [1.0, 1.0, 1.0]\nnotch_radius = 0.5\n'
                                    f'divisions = [{n}, {m}]',
        "box_with_cylindrical_recess": f'shape = "box_with_cylindrical_recess"\n'
                                       f'size = [2.0, 1.0, 1.0]\nrecess_radius = 0.4\n'
                                       f'divisions = [{n}, {m}, 2, 2]',
        "extrude": f'shape = "extrude"\nheight = 1.0\ndivisions = {m}\n[subarea.section]\n'
                   f'shape = "quadrilateral"\n{SQUARE}\ndivisions = [{n}, 2]',
        "revolve": f'shape = "revolve"\nangle = 90.0\ndivisions = {m}\n[subarea.section]\n'
                   f'shape = "quadrilateral"\n'
                   'vertices = [[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0]]\n'
                   f'divisions = [{n}, 2]',
    }[shape]


def model_file(tmp_path, table: str, *, order=1, serendipity=False, copies=1, refine=1):
    lines = ["[model]", f"refine = {refine}"]
    if order == 2:
        lines += ["order = 2", f"serendipity = {'true' if serendipity else 'false'}"]
    lines += ["", "[[subarea]]", table]
    if copies > 1:
        dim = 1 if "line" in table else 3 if any(w in table for w in ("box", "extrude",
                                                                       "revolve")) else 2
        step = [5.0] + [0.0] * (max(dim, 2) - 1)
        if "line" in table or "polyline" in table:
            step = [0.0, 5.0]
        lines.insert(lines.index("[[subarea]]") + 1,
                     f'pattern = {{ kind = "linear", count = {copies}, step = {step} }}')
    path = tmp_path / "model.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


# no shrinking phase: shrinking a failure of this test took minutes
@settings(max_examples=20, deadline=None, derandomize=True, phases=[Phase.generate],
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(shape=st.sampled_from(["quadrilateral", "box", "line", "polyline", "notched_rectangle",
                              "quarter_annulus", "quarter_ellipse", "rectangle_with_hole",
                              "box_with_cylindrical_hole", "box_with_spherical_cavity",
                              "box_with_spherical_notch", "box_with_cylindrical_recess",
                              "extrude", "revolve"]),
       half=st.integers(1, 6), m=st.integers(1, 10), order=st.sampled_from([1, 2]),
       serendipity=st.booleans(), copies=st.integers(1, 4), refine=st.integers(1, 2))
def test_the_estimate_counts_the_cells_and_bounds_the_peak_within_a_small_factor(
        tmp_path, shape, half, m, order, serendipity, copies, refine):
    path = model_file(tmp_path, shape_table(shape, 2 * half, m), order=order,
                      serendipity=serendipity and order == 2, copies=copies, refine=refine)
    model = load_model(path)
    estimate = estimate_build(model, refine)
    tracemalloc.start()
    try:
        built = build_model(model)
    except ModelError:  # a shape that refuses these parameters: nothing to compare
        tracemalloc.stop()
        return
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert estimate.cells == built.composed.m
    assert estimate.nodes >= built.composed.n
    assert estimate.parts == len(built.report.to_dict()["steps"])
    assert peak <= estimate.peak_bytes
    assert estimate.peak_bytes <= 6 * peak + BASE_BYTES


@pytest.mark.parametrize("refine", [1, 3])
def test_a_build_beyond_memory_is_refused_before_anything_is_allocated(tmp_path, refine):
    divisions = 300 // refine
    path = tmp_path / "big.toml"
    path.write_text(f'[model]\nrefine = {refine}\n[[subarea]]\nshape = "box"\n'
                    f'divisions = [{divisions}, {divisions}, {divisions}]\n')
    model = load_model(path)
    tracemalloc.start()
    start = time.perf_counter()
    with pytest.raises(ResourceError, match="more than the limit") as caught:
        build_model(model)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert time.perf_counter() - start < 2.0
    assert peak < 2_000_000
    error = caught.value
    assert error.estimate > error.limit
    assert error.field == ("model.refine" if refine > 1 else "subarea[1].divisions")
    assert isinstance(error, ModelError) and error.file == str(path)
    assert "27,000,000 cells" in str(error)


def test_pattern_copies_refinement_and_order_multiply_the_estimate(tmp_path, monkeypatch):
    one = estimate_build(load_model(model_file(tmp_path, shape_table("box", 4, 4))))
    many = estimate_build(load_model(model_file(tmp_path, shape_table("box", 4, 4),
                                                copies=1000, order=2, refine=2)), 2)
    assert many.cells == 1000 * 8 * one.cells and many.parts == 1000
    assert many.cell_nodes == 27 * many.cells
    monkeypatch.setenv("STITCHMESH_MEMORY_LIMIT", str(many.peak_bytes - 1))
    with pytest.raises(ResourceError, match="use a smaller refine"):
        check_build(load_model(tmp_path / "model.toml"), 2)


@pytest.mark.parametrize("text, field", [
    ('[[subarea]]\nshape = "box"\ndivisions = [300, 300, 300]\n', "subarea[1].divisions"),
    ('[model]\nelement_size = 1e-6\n[[subarea]]\nshape = "box"\n', "subarea[1].divisions"),
    ('[[subarea]]\nshape = "quadrilateral"\n' + SQUARE + '\ndivisions = [2, 2]\n'
     'pattern = { kind = "linear", count = 99000, step = [1.0, 0.0] }\n', "model.refine"),
])
def test_the_command_refuses_a_build_beyond_memory_in_one_line(tmp_path, text, field):
    path = tmp_path / "big.toml"
    path.write_text(text)
    extra = ["--refine", "40"] if field == "model.refine" else []
    start = time.perf_counter()
    status, _, err = run_cli("build", path, "-o", tmp_path / "big.vtu", *extra, timeout=60)
    assert time.perf_counter() - start < 20
    line = assert_clean_error(status, err, match="of memory, more than the limit")
    assert f"{field}: building the model's" in line
    assert ("smaller refine" if field == "model.refine" else "fewer divisions") in line
    assert not (tmp_path / "big.vtu").exists() and hidden_files(tmp_path) == []


@pytest.mark.parametrize("name", ["cavity_block.toml", "bolted_plate.toml"])
@pytest.mark.parametrize("refine", [1, 2])
def test_the_estimate_of_a_body_bounds_its_cells_and_peak(name, refine):
    from cli_promise import EXAMPLES

    model = load_model(EXAMPLES / name)
    estimate = estimate_build(model, refine)
    tracemalloc.start()
    built = build_model(model, refine=refine)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert built.composed.m <= estimate.cells <= 4 * built.composed.m
    assert peak <= estimate.peak_bytes <= 6 * peak + BASE_BYTES
