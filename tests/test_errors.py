"""The exception hierarchy: fields as attributes, messages built from them, CLI exit codes."""

import pickle
import warnings

import numpy as np
import pytest

import stitchmesh as sm
from stitchmesh import errors
from stitchmesh.cli import main


def test_every_error_is_a_stitchmesh_error_and_bad_input_a_value_error():
    for name in errors.__all__:
        cls = getattr(errors, name)
        if issubclass(cls, Warning):
            assert issubclass(cls, UserWarning)
            continue
        assert issubclass(cls, errors.StitchmeshError), name
        if cls is not errors.StitchmeshError:  # every other error so far is bad input
            assert issubclass(cls, errors.InputError), name
        assert getattr(sm, name) is cls  # and exported by the package
    assert issubclass(errors.InputError, ValueError)  # old `except ValueError` still works
    assert issubclass(errors.ParameterTypeError, TypeError)


def test_message_is_built_from_the_fields():
    error = errors.InputError(file="a.toml", line=7, field="subarea[1].divisions",
                              value=[4, 0], expected="2 positive integers")
    assert str(error) == "a.toml:7: subarea[1].divisions: expected 2 positive integers, got [4, 0]"
    assert (error.file, error.line, error.value) == ("a.toml", 7, [4, 0])
    assert error.field == "subarea[1].divisions"
    assert error.detail == "expected 2 positive integers, got [4, 0]"
    assert str(errors.ParameterError("too large", field="eps")) == "eps: too large"
    assert str(errors.MeshFileError("no cells", file="m.vtu")) == "m.vtu: no cells"


def test_errors_keep_their_fields_through_pickling():
    error = errors.ModelError("m.toml", 3, "model.eps", "expected a positive number", step=2)
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is errors.ModelError and str(copy) == str(error)
    assert (copy.file, copy.line, copy.field, copy.step) == ("m.toml", 3, "model.eps", 2)
    mismatch = errors.NonConformingInterfaceError("gap", 3, 0.5, np.arange(2), np.arange(1), 1e-6)
    assert pickle.loads(pickle.dumps(mismatch)).unmatched == 3


def test_shape_and_stitch_errors_name_their_field():
    with pytest.raises(errors.ParameterError) as info:
        sm.box(size=(1, 1, 1), divisions=(1, 0, 1))
    assert str(info.value).startswith("divisions: ")
    a = sm.box(size=(1, 1, 1), divisions=(1, 1, 1))
    with pytest.raises(errors.ParameterError) as info:
        sm.stitch(a, a.translated((1, 0, 0)), eps=-1.0)
    assert info.value.field == "eps" and info.value.value == -1.0
    with pytest.raises(errors.ParameterTypeError):
        sm.stitch(a, "b")


def test_stitch_warnings_carry_the_parts_and_the_step():
    a = sm.box(size=(1, 1, 1), divisions=(1, 1, 1)).with_name("a")
    far = a.translated((5, 0, 0)).with_name("far")
    edge = a.translated((1, 1, 0)).with_name("edge")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sm.compose([a, far, edge])
    found = {type(w.message): w.message for w in caught}
    assert found[sm.DisconnectedWarning].step == 1
    assert found[sm.DisconnectedWarning].parts == ("far",)
    assert found[sm.HingeWarning].step == 2 and found[sm.HingeWarning].nodes == 2


def test_cli_exit_status_2_for_bad_input_and_1_for_bugs(monkeypatch, tmp_path, capsys):
    import stitchmesh.cli as cli

    bad = tmp_path / "bad.vtu"
    bad.write_text("not a mesh")
    assert main(["info", str(bad)]) == 2
    assert "error:" in capsys.readouterr().err

    def broken(args):
        raise ValueError("a bug")  # a plain ValueError is not bad input

    original = cli.build_parser

    def patched(*args):
        parser = original(*args)
        parser._subparsers._group_actions[0].choices["info"].set_defaults(func=broken)
        return parser

    monkeypatch.setattr(cli, "build_parser", patched)
    assert main(["info", str(bad)]) == 1
    assert "internal error: ValueError: a bug" in capsys.readouterr().err


def test_a_subclass_may_set_its_fields_before_the_base_constructor():
    class Custom(errors.InputError):
        def __init__(self, field, value):
            self.field, self.value = field, value
            super().__init__(f"{field}: {value!r} is refused")

    error = Custom("model.output", "/etc/x")
    assert (error.field, error.value, str(error)) == ("model.output", "/etc/x",
                                                      "model.output: '/etc/x' is refused")


def test_a_missing_package_is_bad_input_and_an_import_error():
    from stitchmesh.errors import InputError, MissingPackageError

    error = MissingPackageError("partitioning", "pymetis", "partition")
    assert isinstance(error, InputError) and isinstance(error, ImportError)
    assert (error.package, error.extra) == ("pymetis", "partition")
    assert str(error) == "partitioning needs pymetis: pip install 'stitchmesh[partition]'"
