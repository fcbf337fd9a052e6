"""Building a model: mesh each subarea, place it, stitch them all, check and renumber."""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from ..composition import CompositionReport, compose
from ..composition_checks import describe_mismatch
from ..conformity import Conformity, check_conformity
from ..errors import (
    CompositionError,
    DisconnectedWarning,
    HingeWarning,
    InputError,
    NonConformingInterfaceError,
    ParameterError,
)
from ..mesh import Mesh
from ..progress import silent
from ..renumbering.metrics import mesh_metrics
from ..stages import Stages
from .divisions import match_divisions, needs_matching
from .estimate import check_build
from .meshing import subarea_parts
from .parse import Model, Subarea
from .refine import check_refine, with_element_order
from .scales import check_scales

__all__ = ["BuildResult", "build_model", "mesh_subarea"]


def mesh_subarea(model: Model, subarea: Subarea, refine: int = 1) -> Mesh:
    """The mesh of one subarea: the shape (its divisions times `refine`,
    :func:`~stitchmesh.model.refine.refined_params`), its transforms, its node sets;
    the parts of a composite shape or the copies of a pattern stitched into one."""
    parts = subarea_parts(model, subarea, refine)
    if len(parts) == 1:
        return parts[0]
    return compose(parts, model.eps, name=subarea.name)[0]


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
    stages : Stages or None
        Seconds and peak memory of each stage (:class:`stitchmesh.stages.Stages`).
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
    stages: Stages | None = None

    def to_dict(self) -> dict:
        """The JSON report of ``stitchmesh build``.

        Keys: ``model``, ``steps`` (``subarea``, ``elements``, ``nodes``,
        ``stitched``, ``new_nodes``, ``total_nodes``, ``total_elements``), ``n``,
        ``m``, ``cell_type``, ``dofs_per_node``, ``renumbered``, ``method``,
        ``bandwidth_before``, ``bandwidth_after``, ``half_bandwidth_before``,
        ``half_bandwidth_after``, ``profile_before``, ``profile_after``,
        ``conformity``, ``warnings``, ``parameters`` (name: value used),
        ``divisions`` (those chosen from element sizes: ``subarea``, ``field``,
        ``division``, ``target``, ``count``, ``element_size``), ``stages``
        (``{stage: {"seconds", "peak_bytes", "added_bytes"}}``, :meth:`Stages.to_dict`).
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
            "stages": {} if self.stages is None else self.stages.to_dict(),
        }


def build_model(model: Model, *, renumber: bool | None = None, refine: int | None = None,
                progress=None, order: int | None = None, serendipity: bool | None = None,
                clock: Stages | None = None) -> BuildResult:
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
    order, serendipity : int and bool, optional
        Override ``model.order`` and ``model.serendipity``: every subarea
        linear (1) or quadratic (2, serendipity cells without centre nodes)
        (:func:`~stitchmesh.model.refine.with_element_order`).
    clock : Stages, optional
        Records the seconds and peak memory of the stages ``divisions``,
        ``shapes``, ``compose``, ``check`` and ``renumber`` (a caller adds its
        own, e.g. ``load`` and ``write``); default a new one. It is
        :attr:`BuildResult.stages`.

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
    progress = progress or silent
    clock = Stages() if clock is None else clock
    do_renumber = model.renumber if renumber is None else bool(renumber)
    factor = check_refine(model.refine if refine is None else refine)
    with clock("divisions"):
        if needs_matching(model):
            with progress("matching divisions", None):
                model, chosen = match_divisions(model)
        else:
            model, chosen = match_divisions(model)  # only checks the element sizes
    try:
        model = with_element_order(model, order, serendipity)
    except ParameterError as error:
        raise model.error(f"model.{error.field}", error.detail) from None
    check_build(model, factor)
    messages: list[str] = []
    parts, owners = [], []
    with clock("shapes"), progress("meshing", len(model.subareas)) as bar:
        for subarea in model.subareas:
            made = subarea_parts(model, subarea, factor)
            parts.extend(made)
            owners.extend([subarea] * len(made))
            bar.update(1)
    if model.body is not None:  # [body]: decomposed by stitchmesh.bodies
        with clock("shapes"):
            made = model.body.parts(model.error, factor)
        parts.extend(made)
        owners.extend([model.body] * len(made))
    with clock("shapes"):
        check_scales(model, parts, owners)
    with clock("compose"), progress("stitching", len(parts)) as bar:
        composed, report = _compose(model, parts, owners, bar, messages)
    with clock("check"):
        conformity = check_conformity(composed, model.eps)
        if not conformity.ok:
            messages.append(f"the stitched mesh is {conformity.summary()}")
        before = mesh_metrics(composed, model.dofs_per_node)
    renumbered, final, after = None, composed, before
    if do_renumber:
        from ..renumbering import renumber as renumber_mesh

        kwargs = {} if model.method is None else {"method": model.method}
        with clock("renumber"), progress("renumbering", None):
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
                       tuple(row.refined(factor) for row in chosen), clock)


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
            step, other = warning.message.step, warning.message.other
            messages.append(f"{subareas[step].path} ({parts[step].name!r}) touches "
                            f"{subareas[other].path} ({parts[other].name!r}) only at "
                            f"{warning.message.nodes} node(s), sharing no side with it, nor do "
                            "the subareas joined to either by sides: a hinge")
        else:
            warnings.warn(warning.message, warning.category, stacklevel=3)
    return composed, report
