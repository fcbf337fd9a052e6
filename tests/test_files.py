"""Atomic file output, output transactions and the checks of output paths."""

import os
import stat

import pytest

from stitchmesh import files
from stitchmesh.errors import InputError, OutputPathError
from stitchmesh.files import (
    atomic_output,
    check_outputs,
    output_transaction,
    remove_temporaries,
    write_text,
)


def names(directory):
    return sorted(p.name for p in directory.iterdir())


def test_success_replaces_and_keeps_the_permission_bits(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    os.chmod(target, 0o640)
    write_text(target, "new")
    assert target.read_text() == "new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert names(tmp_path) == ["out.txt"]


def test_failure_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_output(target) as output:
        output.temp.write_text("half")
        output.new_temp().write_text("other half")
        raise RuntimeError("disk full")
    assert target.read_text() == "old"
    assert names(tmp_path) == ["out.txt"]


def test_a_later_temporary_can_be_the_final_file(tmp_path):
    target = tmp_path / "out.txt"
    with atomic_output(target) as output:
        output.temp.write_text("draft")
        output.final = output.new_temp()
        output.final.write_text("final")
    assert target.read_text() == "final"
    assert names(tmp_path) == ["out.txt"]


def test_missing_directory_is_reported_before_anything_is_written(tmp_path):
    with pytest.raises(OutputPathError, match="does not exist") as caught:
        write_text(tmp_path / "missing" / "out.txt", "x")
    assert caught.value.file == str(tmp_path / "missing" / "out.txt")
    assert isinstance(caught.value, InputError)


def test_a_directory_as_the_target_is_refused_before_writing(tmp_path):
    (tmp_path / "out.txt").mkdir()
    with pytest.raises(OutputPathError, match="is a directory"):
        write_text(tmp_path / "out.txt", "x")
    assert names(tmp_path) == ["out.txt"]


def test_a_failed_replace_leaves_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "out.txt"
    target.write_text("old")

    def refuse(source, destination):
        raise PermissionError(1, "Operation not permitted", str(destination))

    monkeypatch.setattr(files.os, "replace", refuse)
    with pytest.raises(OutputPathError, match="cannot replace it") as caught:
        write_text(target, "new")
    assert caught.value.file == str(target) and ".tmp" not in str(caught.value)
    assert names(tmp_path) == ["out.txt"]
    assert target.read_text() == "old"
    assert not files._live


def test_a_name_at_the_file_system_limit_gets_a_temporary_that_fits(tmp_path):
    limit = files.name_max(tmp_path)
    target = tmp_path / ("a" * (limit - 4) + ".vtu")
    assert len(target.name) == limit
    write_text(target, "x")
    assert names(tmp_path) == [target.name]
    long = tmp_path / ("é" * (limit // 2) + ".txt")  # > limit bytes in UTF-8
    with pytest.raises(OutputPathError, match="file name is"):
        check_outputs({"-o": long})


def test_temporary_names_fit_for_multibyte_names(tmp_path):
    limit = files.name_max(tmp_path)
    target = tmp_path / ("é" * ((limit - 4) // 2) + ".vtu")
    write_text(target, "x")
    assert target.read_text() == "x"
    assert names(tmp_path) == [target.name]


def test_remove_temporaries_removes_what_an_interrupted_write_left(tmp_path):
    output = atomic_output(tmp_path / "out.txt")
    output.temp.write_text("half")
    assert len(names(tmp_path)) == 1
    remove_temporaries()
    assert names(tmp_path) == []


def test_a_transaction_writes_every_file_at_its_end(tmp_path):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    with output_transaction():
        write_text(a, "A")
        write_text(b, "B")
        assert not a.exists() and not b.exists()
    assert (a.read_text(), b.read_text()) == ("A", "B")
    assert names(tmp_path) == ["a.txt", "b.txt"]


def test_a_failed_transaction_writes_nothing(tmp_path):
    a = tmp_path / "a.txt"
    a.write_text("old")
    with pytest.raises(RuntimeError), output_transaction():
        write_text(a, "new")
        raise RuntimeError("the report cannot be made")
    assert a.read_text() == "old"
    assert names(tmp_path) == ["a.txt"]


def test_a_transaction_whose_second_replace_fails_restores_the_first(tmp_path, monkeypatch):
    a, b, c = tmp_path / "a.txt", tmp_path / "b.txt", tmp_path / "c.txt"
    a.write_text("old a")
    real_replace = os.replace

    def replace(source, destination):
        if os.fspath(destination) == os.fspath(c):
            raise PermissionError(1, "Operation not permitted", str(destination))
        real_replace(source, destination)

    monkeypatch.setattr(files.os, "replace", replace)
    with pytest.raises(PermissionError), output_transaction():
        write_text(a, "new a")
        write_text(b, "new b")
        write_text(c, "new c")
    assert a.read_text() == "old a"
    assert names(tmp_path) == ["a.txt"]
    assert not files._live


def test_check_outputs_refuses_inputs_and_duplicates(tmp_path):
    model = tmp_path / "model.toml"
    model.write_text("")
    out = tmp_path / "out.vtu"
    with pytest.raises(OutputPathError, match="is an input") as caught:
        check_outputs({"-o": out, "--report": model}, inputs=[model])
    assert caught.value.field == "--report"
    assert caught.value.file == str(model)
    with pytest.raises(OutputPathError, match="is also the output -o"):
        check_outputs({"-o": out, "--report": tmp_path / "." / "out.vtu"})
    link = tmp_path / "link.toml"
    link.symlink_to(model)
    with pytest.raises(OutputPathError, match="is an input"):
        check_outputs({"-o": link}, inputs=[model])
    assert check_outputs({"-o": out, "--report": None}) == {"-o": out}


@pytest.mark.parametrize("name, message", [
    ("missing/out.vtu", "does not exist"),
    (".", "is a directory"),
    ("sub", "is a directory"),
])
def test_check_outputs_refuses_paths_that_cannot_be_written(tmp_path, name, message):
    (tmp_path / "sub").mkdir()
    with pytest.raises(OutputPathError, match=message):
        check_outputs({"-o": tmp_path / name})


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into any directory")
def test_check_outputs_refuses_an_unwritable_directory(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    os.chmod(locked, 0o500)
    try:
        with pytest.raises(OutputPathError, match="not writable"):
            check_outputs({"-o": locked / "out.vtu"})
    finally:
        os.chmod(locked, 0o700)


def test_check_outputs_refuses_a_device(tmp_path):
    with pytest.raises(OutputPathError, match="not a regular file"):
        check_outputs({"-o": os.devnull})
