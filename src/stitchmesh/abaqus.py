"""Abaqus / CalculiX input files: :mod:`stitchmesh.formats.abaqus` under its former name."""

from .formats.abaqus import (
    ALL_ELEMENTS,
    ALL_NODES,
    DEFAULT_ELEMENTS,
    ELEMENTS,
    abaqus_face_of_facet,
    check_names,
    element_name,
    read_inp,
    write_inp,
)

__all__ = ["ALL_ELEMENTS", "ALL_NODES", "DEFAULT_ELEMENTS", "ELEMENTS", "abaqus_face_of_facet",
           "check_names", "element_name", "read_inp", "write_inp"]
