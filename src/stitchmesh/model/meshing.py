"""Meshing one subarea: its shape with its parameters, its transforms, its node set changes.

:func:`subarea_parts` gives the meshes a subarea adds to the composition (its
mesh, a composite shape's parts, a pattern's copies); both the build
(:mod:`.build`) and the trial meshes of matched divisions (:mod:`.divisions`)
use it. Library errors of a shape or a transform become
:class:`~stitchmesh.errors.ModelError` naming the subarea's field
(:func:`field_error`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from ..errors import InputError, ModelError, ParameterError
from ..mesh import Mesh
from ..stitch import default_eps
from .parse import Model, Subarea, Transform
from .patterns import PATTERN_KEYS, pattern_copies
from .refine import refined_params
from .spec import SHAPES, TRANSFORM_PARAMETERS

__all__ = ["field_error", "subarea_parts"]


def field_error(model: Model, subarea: Subarea, error: InputError,
                 fields: Mapping[str, str], prefix: str) -> ModelError:
    """A library error of a subarea as a ModelError naming the field it is about.

    When the error's ``field`` (the parameter at fault) is a key of the file
    (`fields` maps parameter names to keys) that key becomes the field;
    otherwise the message is kept whole under `prefix`.
    """
    key = fields.get(error.field) if error.field is not None else None
    if key is not None:
        return model.error(f"{prefix}.{key}", f"{error.detail} (subarea {subarea.name!r})")
    return model.error(prefix, str(error),
                       subject=f"{prefix} ({subarea.name!r}, shape {subarea.shape!r})")


def subarea_parts(model: Model, subarea: Subarea, refine: int = 1, *,
                  node_sets: bool = True) -> tuple[Mesh, ...]:
    """The meshes one subarea adds to the composition, in the order of stitching: its
    mesh, the elementary parts of a composite shape, or the copies of its pattern
    (:mod:`.patterns`), each placed and with its node sets (with ``node_sets=False``
    the shapes' own, without the subarea's changes). The divisions must be given:
    :func:`build_model` first chooses those left to an element size."""
    pattern = subarea.pattern
    if pattern is None:
        return tuple(_placed_meshes(model, subarea, refine, subarea.params,
                                    node_sets=node_sets))
    if not node_sets:  # the shapes' own sets: those named_sets asks for may be renamed ones
        pattern = dataclasses.replace(pattern, numbered_sets=())
    try:
        if not pattern.vary:
            return tuple(pattern_copies(_placed_meshes(model, subarea, refine,
                                                       subarea.params, node_sets=node_sets),
                                        pattern, subarea.name))
        # the copies with equal parameters are meshed once and placed together
        alike: dict[str, list[int]] = {}
        for k in range(1, pattern.count + 1):
            alike.setdefault(repr([v[k - 1] for v in pattern.vary.values()]), []).append(k)
        placed: dict[int, list[Mesh]] = {}
        for numbers in alike.values():
            params = {**subarea.params,
                      **{key: v[numbers[0] - 1] for key, v in pattern.vary.items()}}
            meshes = pattern_copies(_placed_meshes(model, subarea, refine, params, pattern,
                                                   node_sets=node_sets),
                                    pattern, subarea.name, copies=numbers)
            size = len(meshes) // len(numbers)
            placed.update({k: meshes[i * size:(i + 1) * size] for i, k in enumerate(numbers)})
        return tuple(mesh for k in range(1, pattern.count + 1) for mesh in placed[k])
    except InputError as error:
        if isinstance(error, ModelError):
            raise
        raise field_error(model, subarea, error, {k: k for k in PATTERN_KEYS},
                           f"{subarea.path}.pattern") from None


def _placed_meshes(model: Model, subarea: Subarea, refine: int, params,
                   pattern=None, node_sets: bool = True) -> list[Mesh]:
    """The subarea's meshes with `params`: shaped, transformed, with their node sets."""
    spec = SHAPES[subarea.shape]
    kwargs = refined_params(spec, params, refine)
    sections = [None]
    if subarea.section is not None:
        sections = subarea_parts(model, subarea.section, refine, node_sets=node_sets)
    fields = {k: k for k in spec.params}
    if pattern is not None:
        fields.update({k: f"pattern.vary.{k}" for k in pattern.vary})
    meshes = []
    for section in sections:
        if section is not None:
            kwargs["section"] = section
        name = subarea.name if len(sections) == 1 else section.name
        try:
            made = spec.function(**kwargs, name=name)
        except InputError as error:
            raise field_error(model, subarea, error, fields, subarea.path) from None
        meshes.extend(made if spec.composite else (made,))
    for j, transform in enumerate(subarea.transforms, start=1):
        meshes = [_transformed(model, subarea, mesh, transform,
                               f"{subarea.path}.transforms[{j}]") for mesh in meshes]
    return _with_node_sets(model, subarea, meshes) if node_sets else meshes


def _transformed(model: Model, subarea: Subarea, mesh: Mesh, transform: Transform,
                 where: str) -> Mesh:
    options = transform.options
    try:
        if transform.op == "translate":
            return mesh.translated(transform.value)
        if transform.op == "rotate":
            axis = options.get("axis", "z")
            if mesh.dim == 2 and axis not in ("z", "Z"):
                raise ParameterError(f"a {mesh.dim}D subarea turns in its plane; omit axis or "
                                     f"give 'z', got {axis!r}", field="axis")
            return mesh.rotated(transform.value, axis=axis, center=options.get("center"))
        if transform.op == "mirror":
            return mesh.mirrored(transform.value, point=options.get("point"))
        return mesh.scaled(transform.value, center=options.get("center"))
    except InputError as error:
        raise field_error(model, subarea, error, TRANSFORM_PARAMETERS[transform.op],
                           where) from None


def _with_node_sets(model: Model, subarea: Subarea, meshes: list[Mesh]) -> list[Mesh]:
    """The subarea's rename_sets, add_sets and drop_sets applied to each of its meshes
    (one, or a composite's parts: a set must be in one of them at least)."""
    if not (subarea.rename_sets or subarea.add_sets or subarea.drop_sets):
        return meshes
    all_sets = [dict(mesh.node_sets) for mesh in meshes]

    def missing(where, name):
        have = ", ".join(sorted(set().union(*all_sets))) or "none"
        return model.error(where, f"no node set {name!r} in subarea {subarea.name!r} "
                                  f"(it has: {have})")

    for old in subarea.rename_sets:
        if not any(old in sets for sets in all_sets):
            raise missing(f"{subarea.path}.rename_sets.{old}", old)
    for k, sets in enumerate(all_sets):
        renamed: dict[str, np.ndarray] = {}
        for name, members in sets.items():
            target = subarea.rename_sets.get(name, name)
            renamed[target] = (np.union1d(renamed[target], members) if target in renamed
                               else members)
        all_sets[k] = renamed
    for set_name, definition in subarea.add_sets.items():
        where = f"{subarea.path}.add_sets.{set_name}"
        if any(set_name in sets for sets in all_sets):
            raise model.error(where, f"subarea {subarea.name!r} already has a node set "
                                     f"{set_name!r}; choose another name or rename it first")
        (kind, value), = definition.items()
        if kind == "union":
            for member in value:
                if not any(member in sets for sets in all_sets):
                    raise missing(f"{where}.union", member)
            for sets in all_sets:
                found = [sets[m] for m in value if m in sets]
                if found:
                    sets[set_name] = np.unique(np.concatenate(found))
            continue
        dim = meshes[0].dim
        lower, upper = (np.asarray(v, dtype=float) for v in value)
        if lower.shape != (dim,) or upper.shape != (dim,):
            raise model.error(f"{where}.box", f"expected two corners of {dim} "
                                              f"coordinates, got {value!r}")
        for mesh, sets in zip(meshes, all_sets, strict=True):
            tolerance = default_eps(mesh, mesh)
            inside = ((mesh.points >= lower - tolerance) &
                      (mesh.points <= upper + tolerance)).all(axis=1)
            if inside.any():
                sets[set_name] = np.flatnonzero(inside)
        if not any(set_name in sets for sets in all_sets):
            low = np.min([m.bounding_box[0] for m in meshes], axis=0)
            high = np.max([m.bounding_box[1] for m in meshes], axis=0)
            raise model.error(f"{where}.box", f"selects no node of subarea "
                                              f"{subarea.name!r} (its bounding box is "
                                              f"{low.tolist()} to {high.tolist()})")
    named = [set(sets) for sets in all_sets]
    for name in subarea.drop_sets:
        if not any(name in sets for sets in all_sets):
            raise missing(f"{subarea.path}.drop_sets", name)
        for sets in all_sets:
            sets.pop(name, None)
    return [mesh.with_sets(sets, facet_sets=_renamed_facet_sets(subarea, mesh, names),
                           replace=True)
            for mesh, sets, names in zip(meshes, all_sets, named, strict=True)]


def _renamed_facet_sets(subarea: Subarea, mesh: Mesh, named) -> dict[str, np.ndarray]:
    """The facet sets after the subarea's rename_sets, add_sets (unions of facet sets,
    of the members in `named`, the mesh's node sets before the drops; a box selects
    nodes only) and drop_sets."""
    facets: dict[str, np.ndarray] = {}
    for name, rows in mesh.facet_sets.items():
        target = subarea.rename_sets.get(name, name)
        facets[target] = np.concatenate([facets[target], rows]) if target in facets else rows
    for set_name, definition in subarea.add_sets.items():
        (kind, value), = definition.items()
        if kind != "union":
            continue
        present = [m for m in value if m in named]
        if present and all(member in facets for member in present):
            facets[set_name] = np.concatenate([facets[member] for member in present])
    for name in subarea.drop_sets:
        facets.pop(name, None)
    return facets
