"""CalculiX (``ccx``) runs the ``.inp`` files stitchmesh writes, unchanged, and agrees with
stitchmesh.fem on the same models.

Each model is loaded by a pressure on an exported ``*SURFACE`` and supported on exported
``*NSET``s; the deck only adds the material, the section on ``EALL`` and the step.
"""

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import stitchmesh as sm
from stitchmesh.fem import Material, Pressure, Symmetry, solve, von_mises
from stitchmesh.fem.recovery import cell_stresses, nodal_stresses
from stitchmesh.fem.reference import gauss
from stitchmesh.model import build_model, load_model

CCX = shutil.which("ccx")
pytestmark = pytest.mark.skipif(CCX is None, reason="CalculiX (ccx) is not installed "
                                "(Debian: apt-get install calculix-ccx)")
ROOT = Path(__file__).parents[1]
E, NU, REMOTE = 210000.0, 0.3, 100.0


def _run(tmp_path: Path, mesh, body: str, job: str = "job") -> Path:
    sm.write(mesh, tmp_path / "mesh.inp")
    (tmp_path / f"{job}.inp").write_text(
        f"*INCLUDE, INPUT=mesh.inp\n*MATERIAL, NAME=STEEL\n*ELASTIC\n{E}, {NU}\n{body}")
    done = subprocess.run([CCX, "-i", job], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0 and "*ERROR" not in done.stdout, done.stdout[-3000:]
    return tmp_path / f"{job}.dat"


def _dat_blocks(path: Path) -> dict[str, np.ndarray]:
    """The tables of a ccx .dat file by the first word of their header."""
    blocks: dict[str, list] = {}
    current = None
    for line in path.read_text().splitlines():
        words = line.split()
        if not words:
            continue
        try:
            blocks[current].append([float(w) for w in words])
        except (ValueError, KeyError):
            current = words[0]
            blocks[current] = []
    return {k: np.array(v) for k, v in blocks.items() if v}


def _frd(path: Path) -> dict[str, np.ndarray]:
    """Nodal results of a ccx .frd file (ASCII): ``{"DISP": (n, 4), "STRESS": (n, 6)}``."""
    out: dict[str, dict[int, list[float]]] = {}
    name = None
    for line in path.read_text().splitlines():
        if line.startswith(" -4"):
            name = line.split()[1]
            out[name] = {}
        elif line.startswith(" -3"):
            name = None
        elif line.startswith(" -1") and name is not None:
            count = (len(line) - 13) // 12
            out[name][int(line[3:13])] = [float(line[13 + 12 * k:25 + 12 * k])
                                          for k in range(count)]
    return {k: np.array([v[i] for i in sorted(v)]) for k, v in out.items()}


def _von_mises_of_rows(s: np.ndarray) -> np.ndarray:
    # ccx lists xx, yy, zz, xy, xz, yz; von Mises does not mind the shear order
    return von_mises(s[:, [0, 1, 2, 3, 5, 4]])


SOLID_STEP = """*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL
*STEP
*STATIC
*BOUNDARY
xmin, 1, 1
ymax, 2, 2
zmin, 3, 3
*DLOAD
xmax, P, {pressure}
*NODE PRINT, NSET=NALL
U
*EL PRINT, ELSET=EALL
S
*NODE FILE
U
*EL FILE
S
*END STEP
"""


def _plate_3d(order: int):
    """A quarter plate with a hole: 4 x 4 x 1, hole radius 1, graded toward the hole."""
    return sm.box_with_cylindrical_recess((4.0, 4.0, 1.0), 1.0, (4, 4, 2, 4), grading=1.2,
                                          order=order, serendipity=order == 2, recess_x=0.0)


def _gauss_von_mises(mesh, displacement, points_per_axis: int) -> np.ndarray:
    """stitchmesh's von Mises stress at the tensor Gauss points of every cell."""
    xi = gauss(mesh.dim, points_per_axis)[0]
    return von_mises(cell_stresses(mesh, Material(E=E, nu=NU), displacement, xi).reshape(-1, 6))


@pytest.mark.parametrize("order, cell_type, element, points", [
    (1, "hexahedron", "C3D8", 2), (2, "hexahedron20", "C3D20", 3)])
def test_ccx_solves_the_plate_with_a_hole_as_stitchmesh_does(tmp_path, order, cell_type,
                                                              element, points):
    mesh = _plate_3d(order)
    assert mesh.cell_type == cell_type and {"xmin", "xmax", "ymax", "zmin"} <= set(
        mesh.facet_sets)
    dat = _run(tmp_path, mesh, SOLID_STEP.format(pressure=-REMOTE))
    text = (tmp_path / "mesh.inp").read_text()
    assert f"*ELEMENT, TYPE={element}, ELSET=EALL" in text and "*SURFACE, NAME=xmax" in text
    blocks = _dat_blocks(dat)
    u_ccx = blocks["displacements"][:, 1:]
    s_ccx = blocks["stresses"][:, 2:]
    assert len(u_ccx) == mesh.n and len(s_ccx) == mesh.m * points ** 3
    ours = solve(mesh, Material(E=E, nu=NU), [Symmetry("xmin"), Symmetry("ymax"),
                                               Symmetry("zmin")], [Pressure("xmax", -REMOTE)])
    np.testing.assert_allclose(np.linalg.norm(u_ccx, axis=1).max(),
                               np.linalg.norm(ours.displacement, axis=1).max(), rtol=1e-4)
    np.testing.assert_allclose(u_ccx, ours.displacement, rtol=0, atol=1e-4 * np.abs(
        ours.displacement).max())
    # the same stresses at the same (full-integration) Gauss points
    np.testing.assert_allclose(_von_mises_of_rows(s_ccx).max(),
                               _gauss_von_mises(mesh, ours.displacement, points).max(),
                               rtol=1e-4)
    if order == 1:  # both extrapolate from the 2 x 2 x 2 points and average at the nodes
        nodal = _frd(tmp_path / "job.frd")["STRESS"]
        averaged = nodal_stresses(mesh, Material(E=E, nu=NU), ours.displacement, "average")
        np.testing.assert_allclose(_von_mises_of_rows(nodal).max(),
                                   von_mises(averaged).max(), rtol=1e-4)


def test_ccx_solves_a_plane_stress_plate_close_to_stitchmesh(tmp_path):
    """CPS4 in ccx is a layer of 3D bricks of the section's thickness, not plane stress.

    On a thin plate (thickness 0.05 for a 5 x 5 quarter plate) the largest displacement
    agrees to 2e-4 and the peak nodal von Mises stress (both extrapolated from the Gauss
    points and averaged at the nodes) to 0.8 %; with thickness 10 (as in
    examples/plate_hole_tension.toml) the brick layer is a thick 3D body and the peaks
    differ by 1.3 % and 11 % (sigma_zz reaches 80 MPa at the hole).
    """
    mesh = sm.notched_rectangle((5.0, 5.0), (1.0, 1.0), (8, 8, 8), grading=1.3, notch_x=0.0)
    body = """*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL
0.05
*STEP
*STATIC
*BOUNDARY
left, 1, 1
top, 2, 2
*DLOAD
right, P, -100.0
*NODE FILE
U
*EL FILE
S
*END STEP
"""
    _run(tmp_path, mesh, body)
    assert "*ELEMENT, TYPE=CPS4, ELSET=EALL" in (tmp_path / "mesh.inp").read_text()
    results = _frd(tmp_path / "job.frd")
    material = Material(E=E, nu=NU, plane="stress", thickness=0.05)
    ours = solve(mesh, material, [Symmetry("left"), Symmetry("top")],
                 [Pressure("right", -REMOTE)])
    u_ccx = np.linalg.norm(results["DISP"][:, :2], axis=1).max()
    assert abs(u_ccx / np.linalg.norm(ours.displacement, axis=1).max() - 1) < 1e-3
    peak = _von_mises_of_rows(results["STRESS"]).max()
    averaged = nodal_stresses(mesh, material, ours.displacement, "average")
    assert abs(peak / von_mises(averaged).max() - 1) < 0.02


TRANSLATION = """*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL
{thickness}*STEP
*STATIC
*BOUNDARY
NALL, 1, {dim}, 0.001
*NODE PRINT, NSET=NALL
U
*END STEP
"""


@pytest.mark.parametrize("example", sorted((ROOT / "examples").glob("*.toml")),
                         ids=lambda p: p.stem)
def test_ccx_runs_every_example_model(tmp_path, example):
    """Every example as written by stitchmesh, moved rigidly by ccx (read, assembled, solved)."""
    mesh = build_model(load_model(example)).mesh
    dat = _run(tmp_path, mesh, TRANSLATION.format(thickness="1.0\n" if mesh.dim == 2 else "",
                                                  dim=mesh.dim))
    u = _dat_blocks(dat)["displacements"]
    assert len(u) == mesh.n
    np.testing.assert_allclose(u[:, 1:1 + mesh.dim], 0.001)


SECTIONS = {"solid": "*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL\n",
            "plane": "*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL\n1.0\n",
            "shell": "*SHELL SECTION, ELSET=EALL, MATERIAL=STEEL\n0.1\n",
            "truss": "*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL\n0.01\n"}
MOVED = """*STEP
*STATIC
*BOUNDARY
NALL, 1, {dim}, 0.001
*NODE PRINT, NSET=NALL
U
*END STEP
"""


def _tilted_quads(order: int, serendipity: bool):
    flat = sm.quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (3, 2), order=order,
                            serendipity=serendipity)
    return sm.Mesh(np.column_stack([flat.points, 0.3 * flat.points[:, 0]]), flat.cells,
                   flat.cell_type, name="shell")


@pytest.mark.parametrize(("make", "plane", "element", "section"), [
    (lambda: sm.quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (3, 2)), None, "CPS4", "plane"),
    (lambda: sm.quadrilateral([[0, 0], [2, 0], [2, 1], [0, 1]], (3, 2)), "strain", "CPE4",
     "plane"),
    (lambda: sm.notched_rectangle((2.0, 1.0), (0.3, 0.2), (4, 3, 3), order=2,
                                  serendipity=True), None, "CPS8", "plane"),
    (lambda: sm.notched_rectangle((2.0, 1.0), (0.3, 0.2), (4, 3, 3), order=2,
                                  serendipity=True), "strain", "CPE8", "plane"),
    (lambda: sm.box(divisions=(2, 2, 2)), None, "C3D8", "solid"),
    (lambda: sm.box(divisions=(2, 2, 1), order=2, serendipity=True), None, "C3D20", "solid"),
    (lambda: _tilted_quads(1, False), None, "S4", "shell"),
    (lambda: _tilted_quads(2, True), None, "S8R", "shell"),
    (lambda: sm.line([0.0, 0.0], [1.0, 0.5], 4), None, "T2D2", "truss"),
    (lambda: sm.line([0.0, 0.0, 0.0], [1.0, 0.5, 0.2], 4), None, "T3D2", "truss"),
    (lambda: sm.line([0.0, 0.0, 0.0], [1.0, 0.5, 0.2], 4, order=2), None, "T3D3", "truss"),
], ids=["CPS4", "CPE4", "CPS8", "CPE8", "C3D8", "C3D20", "S4", "S8R", "T2D2", "T3D2", "T3D3"])
def test_ccx_runs_each_default_element_the_writer_picks(tmp_path, make, plane, element,
                                                        section):
    """Each element the writer (and so ``build``/``stitch`` with ``--plane``) picks by
    default, read, assembled and solved by ccx."""
    mesh = make()
    sm.write(mesh, tmp_path / "mesh.inp", **({"plane": plane} if plane else {}))
    assert f"*ELEMENT, TYPE={element}, ELSET=EALL" in (tmp_path / "mesh.inp").read_text()
    (tmp_path / "job.inp").write_text(
        f"*INCLUDE, INPUT=mesh.inp\n*MATERIAL, NAME=STEEL\n*ELASTIC\n{E}, {NU}\n"
        + SECTIONS[section] + MOVED.format(dim=mesh.dim))
    done = subprocess.run([CCX, "-i", "job"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0 and "*ERROR" not in done.stdout, done.stdout[-3000:]
    u = _dat_blocks(tmp_path / "job.dat")["displacements"]
    assert len(u) == mesh.n
    np.testing.assert_allclose(u[:, 1:1 + mesh.dim], 0.001)


def test_build_plane_strain_of_a_quad8_model_is_cpe8_and_quad9_is_refused(tmp_path):
    from cli_promise import assert_clean_error, run_main

    text = (ROOT / "examples" / "plate_hole_tension.toml").read_text()
    model = tmp_path / "m.toml"
    model.write_text(text.replace("grading = 1.3", "grading = 1.3\norder = 2\nserendipity = true"))
    status, _, err = run_main("build", model, "-o", tmp_path / "m.inp", "--plane", "strain",
                              "--quiet")
    assert status == 0, err
    assert "*ELEMENT, TYPE=CPE8, ELSET=EALL" in (tmp_path / "m.inp").read_text()
    model.write_text(text.replace("grading = 1.3", "grading = 1.3\norder = 2"))
    status, _, err = run_main("build", model, "-o", tmp_path / "q9.inp")
    assert_clean_error(status, err, match="serendipity=True (quad8: CPS8, or CPE8")
    assert not (tmp_path / "q9.inp").exists()
