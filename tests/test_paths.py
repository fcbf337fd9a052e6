"""Tests of stitchmesh.model.paths: model-file paths stay inside the model's folder."""

import os

import pytest

from stitchmesh.model.paths import UnsafePathError, resolve_inside


@pytest.mark.parametrize("value", ["out.vtu", "./out.vtu", "sub/out.vtu", "sub/../out.vtu",
                                   "sub/./deeper/../out.vtu"])
def test_inside(tmp_path, value):
    (tmp_path / "sub" / "deeper").mkdir(parents=True)
    assert resolve_inside(tmp_path, value, "model.output") == tmp_path / value


@pytest.mark.parametrize("value, reason", [
    ("/tmp/stitchmesh-escaped.vtu", "absolute"),
    ("//server/share/x.vtu", "absolute"),
    ("C:/Users/x.vtu", "absolute"),
    ("C:x.vtu", "absolute"),
    ("../out.vtu", "climbs out"),
    ("../../../../../../tmp/stitchmesh-escaped.vtu", "climbs out"),
    ("sub/../../out.vtu", "climbs out"),
    ("..\\out.vtu", "climbs out"),
    ("a\0b.vtu", "NUL"),
])
def test_refused(tmp_path, value, reason):
    with pytest.raises(UnsafePathError, match=reason) as caught:
        resolve_inside(tmp_path, value, "model.output")
    error = caught.value
    assert isinstance(error, ValueError)
    assert (error.field, error.value, error.directory) == ("model.output", value,
                                                          tmp_path.resolve())
    assert str(error).startswith("model.output: ") and "\n" not in str(error)


def test_symbolic_links_that_lead_out(tmp_path):
    inside, outside = tmp_path / "models", tmp_path / "elsewhere"
    inside.mkdir()
    outside.mkdir()
    (outside / "precious.vtu").write_text("keep")
    os.symlink(outside, inside / "linked_folder")
    os.symlink(outside / "precious.vtu", inside / "linked.vtu")
    os.symlink(outside / "missing.vtu", inside / "dangling.vtu")
    for value in ("linked_folder/new.vtu", "linked.vtu", "dangling.vtu"):
        with pytest.raises(UnsafePathError, match="symbolic link"):
            resolve_inside(inside, value, "model.output")
    # a link that stays inside is fine, and so is a model folder reached through a link
    (inside / "real").mkdir()
    os.symlink(inside / "real", inside / "alias")
    assert resolve_inside(inside, "alias/x.vtu", "f") == inside / "alias" / "x.vtu"
    os.symlink(inside, tmp_path / "models_link")
    assert resolve_inside(tmp_path / "models_link", "x.vtu", "f") == \
        tmp_path / "models_link" / "x.vtu"
    assert (outside / "precious.vtu").read_text() == "keep"
