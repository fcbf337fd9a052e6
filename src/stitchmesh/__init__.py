"""stitchmesh: finite element meshes of multiply-connected bodies by stitching subareas.

The public names below are resolved on first use (module ``__getattr__``), so that
``import stitchmesh`` and ``stitchmesh --help`` do not load numpy and scipy before
they are needed; ``from stitchmesh import box`` works as usual.
"""

from __future__ import annotations

import importlib
import sys
import types

__version__ = "0.1.0"

_HOMES = {
    ".bodies": ("block_with_cavities", "plate_with_holes"),
    ".composition": ("CompositionReport", "compose"),
    ".errors": (
        "BodyLayoutError", "CompositionError", "DisconnectedWarning", "DivisionConflictError",
        "HingeWarning", "InputError", "MeshError", "MeshFileError", "MissingPackageError",
        "ModelError", "ModelSizeError", "NonConformingInterfaceError", "OutputPathError",
        "OverlappingPartsError",
        "ParameterError", "ParameterTypeError", "ResourceError", "SingularSystemError",
        "StitchmeshError", "StitchWarning", "ConflictingSupportsError", "FieldError",
        "NotConvergedError", "RigidBodyModeError", "SolverUnavailableError",
        "ExpressionError", "ExpressionLimitError", "ExpressionMathError",
        "ExpressionSyntaxError", "ParameterCycleError", "UnknownNameError", "UnsafePathError",
    ),
    ".io": ("read", "write"),
    ".mesh": ("Mesh",),
    ".metrics": ("bandwidth", "half_bandwidth", "profile"),
    ".model": ("build_model", "load_model"),
    ".renumber": ("PatternRenumberResult", "RenumberOptions", "RenumberResult", "renumber",
                  "renumber_pattern"),
    ".shapes": (
        "box", "box_with_cylindrical_hole", "box_with_cylindrical_recess",
        "box_with_spherical_cavity", "box_with_spherical_notch", "extrude", "hexahedron",
        "line", "notched_rectangle", "polyline", "quadrilateral", "quarter_annulus",
        "quarter_ellipse", "rectangle_with_hole", "revolve", "spacing",
    ),
    ".stitch": ("stitch",),
}
_MODULE_OF = {name: module for module, names in _HOMES.items() for name in names}

__all__ = sorted([*_MODULE_OF, "__version__"])


class _Package(types.ModuleType):
    """The package's module type: a public function named as its module stays the attribute.

    Importing a submodule sets it as an attribute of its package; ``stitch`` and
    ``renumber`` are functions of the modules ``stitch`` and ``renumber``, so the function
    is stored instead, as an eager ``from .stitch import stitch`` would have left it.
    """

    def __setattr__(self, name, value):
        if (isinstance(value, types.ModuleType) and name in _MODULE_OF
                and value.__name__ == f"{self.__name__}.{name}"):
            value = getattr(value, name)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


def __getattr__(name: str):
    """A public name (imported from its module on first use) or a submodule."""
    module = _MODULE_OF.get(name)
    if module is not None:
        value = getattr(importlib.import_module(module, __name__), name)
    else:
        try:
            value = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as error:
            if error.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
