"""stitchmesh: finite element meshes of multiply-connected bodies by stitching subareas."""

from .composition import CompositionReport, compose
from .errors import (
    CompositionError,
    DisconnectedWarning,
    HingeWarning,
    InputError,
    MeshError,
    MeshFileError,
    ModelError,
    NonConformingInterfaceError,
    OutputPathError,
    OverlappingPartsError,
    ParameterError,
    ParameterTypeError,
    ResourceError,
    SingularSystemError,
    StitchmeshError,
    StitchWarning,
)
from .io import read, write
from .mesh import Mesh
from .metrics import bandwidth, half_bandwidth, profile
from .renumber import PatternRenumberResult, RenumberResult, renumber, renumber_pattern
from .shapes import (
    box,
    box_with_cylindrical_recess,
    box_with_spherical_notch,
    extrude,
    line,
    notched_rectangle,
    polyline,
    quadrilateral,
    quarter_annulus,
    quarter_ellipse,
    revolve,
    spacing,
)
from .stitch import stitch

__version__ = "0.1.0"

__all__ = [
    "CompositionError",
    "CompositionReport",
    "DisconnectedWarning",
    "HingeWarning",
    "InputError",
    "Mesh",
    "MeshError",
    "MeshFileError",
    "ModelError",
    "NonConformingInterfaceError",
    "OutputPathError",
    "OverlappingPartsError",
    "ParameterError",
    "ParameterTypeError",
    "PatternRenumberResult",
    "RenumberResult",
    "ResourceError",
    "SingularSystemError",
    "StitchWarning",
    "StitchmeshError",
    "__version__",
    "bandwidth",
    "box",
    "box_with_cylindrical_recess",
    "box_with_spherical_notch",
    "compose",
    "extrude",
    "half_bandwidth",
    "line",
    "notched_rectangle",
    "polyline",
    "profile",
    "quadrilateral",
    "quarter_annulus",
    "quarter_ellipse",
    "read",
    "renumber",
    "renumber_pattern",
    "revolve",
    "spacing",
    "stitch",
    "write",
]
