"""Building a model: mesh each subarea, place it, stitch them all, check and renumber."""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping
from contextlib import nullcontext
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..composition import CompositionReport, compose
from ..composition_checks import describe_mismatch
from ..conformity import Conformity, check_conformity
from ..errors import (
    CompositionError,
    DisconnectedWarning,
    HingeWarning,
    InputError,
    ModelError,
    NonConformingInterfaceError,
    ParameterError,
)
from ..mesh import Mesh
from ..metrics import mesh_metrics
from ..stitch import default_eps
from .divisions import match_divisions, needs_matching
from .parse import Model, Subarea, Transform
from .patterns import PATTERN_KEYS, pattern_copies
from .refine import check_refine, refined_params
from .spec import SHAPES, TRANSFORM_PARAMETERS

__all__ = ["BuildResult", "build_model", "mesh_subarea", "subarea_parts"]


def _field_error(model: Model, subarea: Subarea, error: InputError,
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


def mesh_subarea(model: Model, subarea: Subarea, refine: int = 1) -> Mesh:
    """The mesh of one subarea: the shape (its divisions times `refine`,
    :func:`~stitchmesh.model.refine.refined_params`), its transforms, its node sets;
    the parts of a composite shape or the copies of a pattern stitched into one."""
    parts = subarea_parts(model, subarea, refine)
    if len(parts) == 1:
        return parts[0]
    return compose(parts, model.eps, name=subarea.name)[0]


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
        copies = []
        for k in range(1, pattern.count + 1):
            params = {**subarea.params, **{key: v[k - 1] for key, v in pattern.vary.items()}}
            copies += pattern_copies(_placed_meshes(model, subarea, refine, params, pattern,
                                                    node_sets=node_sets),
                                     pattern, subarea.name, copy=k)
        return tuple(copies)
    except InputError as error:
        if isinstance(error, ModelError):
            raise
        raise _field_error(model, subarea, error, {k: k for k in PATTERN_KEYS},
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
            raise _field_error(model, subarea, error, fields, subarea.path) from None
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
        raise _field_error(model, subarea, error, TRANSFORM_PARAMETERS[transform.op],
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



@dataclass(frozen=True)
class BuildResult:
    """What :func:`build_model` made.

    Attributes
    ----------
    model : Model
    mesh : Mesh
        The result: stitched, and renumbered unless renumbering was off.
    composed : Mesh
        The stitched mesh in the numbering of Theorem 2 (before renumbering).
    report : CompositionReport
        One row per subarea (the paper's Table 1).
    renumbered : object or None
        The :class:`stitchmesh.renumber.RenumberResult`, or ``None``.
    conformity : Conformity
        The check of the composed mesh.
    before, after : dict
        :func:`mesh_metrics` of `composed` and `mesh`.
    warnings : tuple of str
        One line each: subareas that share no node with those before them, a
        failed conformity check.
    divisions : tuple of ChosenDivision
        The divisions chosen from element sizes
        (:func:`~stitchmesh.model.divisions.match_divisions`), times the
        refinement factor; empty when the model gives them all.
    """

    model: Model
    mesh: Mesh
    composed: Mesh
    report: CompositionReport
    renumbered: object | None
    conformity: Conformity
    before: Mapping[str, int]
    after: Mapping[str, int]
    warnings: tuple[str, ...] = ()
    divisions: tuple = ()

    def to_dict(self) -> dict:
        """The JSON report of ``stitchmesh build``.

        Keys: ``model``, ``steps`` (``subarea``, ``elements``, ``nodes``,
        ``stitched``, ``new_nodes``, ``total_nodes``, ``total_elements``), ``n``,
        ``m``, ``cell_type``, ``dofs_per_node``, ``renumbered``, ``method``,
        ``bandwidth_before``, ``bandwidth_after``, ``half_bandwidth_before``,
        ``half_bandwidth_after``, ``profile_before``, ``profile_after``,
        ``conformity``, ``warnings``, ``parameters`` (name: value used),
        ``divisions`` (those chosen from element sizes: ``subarea``, ``field``,
        ``division``, ``target``, ``count``, ``element_size``).
        """
        report = self.report.to_dict()
        renumbered = self.renumbered
        return {
            "model": self.model.name,
            "steps": report["steps"],
            "n": self.mesh.n,
            "m": self.mesh.m,
            "cell_type": self.mesh.cell_type,
            "dofs_per_node": self.before["dofs_per_node"],
            "renumbered": renumbered is not None,
            "method": None if renumbered is None else renumbered.method,
            "bandwidth_before": self.before["bandwidth"],
            "bandwidth_after": self.after["bandwidth"],
            "half_bandwidth_before": self.before["half_bandwidth"],
            "half_bandwidth_after": self.after["half_bandwidth"],
            "profile_before": self.before["profile"],
            "profile_after": self.after["profile"],
            "conformity": self.conformity.to_dict(),
            "warnings": list(self.warnings),
            "parameters": dict(self.model.parameters),
            "divisions": [row.to_dict() for row in self.divisions],
        }


def _no_progress(desc: str, total: int | None = None):
    return nullcontext(_Ticker())


class _Ticker:
    def update(self, n: int = 1) -> None:
        pass


def build_model(model: Model, *, renumber: bool | None = None, refine: int | None = None,
                progress=None) -> BuildResult:
    """Build, stitch, check and renumber the subareas of `model`.

    Parameters
    ----------
    model : Model
    renumber : bool, optional
        Override ``model.renumber``.
    refine : int, optional
        Override ``model.refine``: every subarea's divisions (and layers)
        multiplied by this factor (:mod:`stitchmesh.model.refine`).
    progress : callable, optional
        ``progress(desc, total)`` returning a context manager whose value has
        ``update(n=1)`` (e.g. ``tqdm``); called for the stages "meshing",
        "stitching" (``total`` the number of subareas) and "renumbering"
        (``total`` None), first "matching divisions" (``total`` None) when
        the model leaves divisions to an element size. Default: silent.

    Returns
    -------
    BuildResult

    Raises
    ------
    ModelError
        Naming the subarea (and the field) at fault: a bad parameter value, a
        transform or set that does not apply, a non-conforming interface, an
        `eps` so large that it would merge nodes of one part.
    """
    progress = progress or _no_progress
    do_renumber = model.renumber if renumber is None else bool(renumber)
    factor = check_refine(model.refine if refine is None else refine)
    if needs_matching(model):
        with progress("matching divisions", None):
            model, chosen = match_divisions(model)
    else:
        model, chosen = match_divisions(model)  # only checks the element sizes
    messages: list[str] = []
    parts, owners = [], []
    with progress("meshing", len(model.subareas)) as bar:
        for subarea in model.subareas:
            made = subarea_parts(model, subarea, factor)
            parts.extend(made)
            owners.extend([subarea] * len(made))
            bar.update(1)
    if model.body is not None:  # [body]: decomposed by stitchmesh.bodies
        made = model.body.parts(model.error, factor)
        parts.extend(made)
        owners.extend([model.body] * len(made))
    with progress("stitching", len(parts)) as bar:
        composed, report = _compose(model, parts, owners, bar, messages)
    conformity = check_conformity(composed, model.eps)
    if not conformity.ok:
        messages.append(f"the stitched mesh is {conformity.summary()}")
    before = mesh_metrics(composed, model.dofs_per_node)
    renumbered, final, after = None, composed, before
    if do_renumber:
        from ..renumber import renumber as renumber_mesh

        kwargs = {} if model.method is None else {"method": model.method}
        with progress("renumbering", None):
            try:
                renumbered = renumber_mesh(composed, dofs_per_node=before["dofs_per_node"],
                                           **kwargs)
            except InputError as error:
                field_path = "model.method" if model.method is not None else "model"
                raise model.error(field_path, f"renumbering failed: {error}") from None
        final = renumbered.mesh
        after = mesh_metrics(final, before["dofs_per_node"])
    return BuildResult(model, final, composed, report, renumbered, conformity,
                       MappingProxyType(before), MappingProxyType(after), tuple(messages),
                       tuple(row.refined(factor) for row in chosen))


def _compose(model: Model, parts: list[Mesh], owners: list[Subarea], bar,
             messages: list[str]):
    """:func:`~stitchmesh.composition.compose`, its errors and warnings naming the model's
    subareas (`owners[k]` is the subarea of part k; a part of a composite or a pattern copy is
    named by its own name)."""
    subareas = owners
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", DisconnectedWarning)
            warnings.simplefilter("always", HingeWarning)
            composed, report = compose(parts, model.eps, name=model.name, progress=bar)
    except CompositionError as error:
        subarea = subareas[error.step]
        subject = f"{subarea.path} ({parts[error.step].name!r})"
        cause = error.cause
        if isinstance(cause, NonConformingInterfaceError):
            touched = ", ".join(f"{subareas[i].path} ({parts[i].name!r})"
                                for i in error.touched) or "the subareas before it"
            detail = describe_mismatch(touched, cause)
            raise model.error(subarea.path, subject=subject, detail=detail) from None
        if getattr(cause, "field", None) == "eps" and model.eps is not None:
            raise model.error("model.eps", f"{cause.detail} (stitching {subject})") from None
        raise model.error(subarea.path, str(cause), subject=subject) from None
    for warning in caught:
        if issubclass(warning.category, DisconnectedWarning):
            step = warning.message.step
            messages.append(f"{subareas[step].path} ({parts[step].name!r}) shares no node "
                            "with the subareas before it: the mesh is disconnected")
        elif issubclass(warning.category, HingeWarning):
            step = warning.message.step
            messages.append(f"{subareas[step].path} ({parts[step].name!r}) touches the "
                            "subareas before it only at nodes, sharing no side: a hinge")
        else:
            warnings.warn(warning.message, warning.category, stacklevel=3)
    return composed, report
