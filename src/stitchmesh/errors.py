"""The exceptions and warnings stitchmesh raises, each carrying its fields as attributes.

Every error raised on purpose is a :class:`StitchmeshError`. Bad input of any
kind (a model file, a mesh file, an argument, an output path, a size beyond
what the machine can hold) is an :class:`InputError`, which is also a
``ValueError``; the command line exits with status 2 on an ``InputError`` and
with status 1 on anything else (a bug). Code that needs a field reads the
attribute (``error.field``, ``warning.step``); nobody parses message text.

=============================== ================================================
class                           raised for
=============================== ================================================
:class:`InputError`             base of every bad-input error
:class:`ParameterError`         an argument of a library function with a bad value
:class:`ParameterTypeError`     an argument of the wrong type (also a ``TypeError``)
:class:`ModelError`             a model file that cannot be read or built
:class:`DivisionConflictError`  glued sides whose divisions cannot be matched
:class:`MeshError`              arrays or sets that do not make a valid ``Mesh``
:class:`MeshFileError`          a mesh or matrix file that cannot be read
:class:`OutputPathError`        an output path that cannot be written
:class:`ResourceError`          a job refused for its size (memory, time)
:class:`ModelSizeError`         a model whose build would not fit (also a ResourceError)
:class:`SingularSystemError`    a finite element system with no unique solution
:class:`NonConformingInterfaceError` parts whose boundary grids differ where they touch
:class:`OverlappingPartsError`  parts that overlap
:class:`CompositionError`       a step of ``compose`` that failed
:class:`BodyLayoutError`        holes of a body that overlap, cross it or come too close
:class:`FormatWarning`          (a warning) something a file format cannot hold, left out
:class:`FieldError`             a bad support, load or material of a FE problem
:class:`ConflictingSupportsError` two supports prescribing different values for a DOF
:class:`RigidBodyModeError`     supports that leave a rigid-body motion free
:class:`NotConvergedError`      an iterative solver that missed its tolerance
:class:`SolverUnavailableError` a solver whose optional package is missing
=============================== ================================================
"""

from __future__ import annotations

from pathlib import Path

__all__ = [
    "BodyLayoutError",
    "CompositionError",
    "ConflictingSupportsError",
    "DisconnectedWarning",
    "DivisionConflictError",
    "ExpressionError",
    "ExpressionLimitError",
    "ExpressionMathError",
    "ExpressionSyntaxError",
    "FieldError",
    "FormatWarning",
    "HingeWarning",
    "InputError",
    "MeshError",
    "MeshFileError",
    "MissingPackageError",
    "ModelError",
    "ModelSizeError",
    "NonConformingInterfaceError",
    "NotConvergedError",
    "OutputPathError",
    "OverlappingPartsError",
    "ParameterCycleError",
    "ParameterError",
    "ParameterTypeError",
    "ResourceError",
    "RigidBodyModeError",
    "SingularSystemError",
    "SolverUnavailableError",
    "StitchWarning",
    "StitchmeshError",
    "UnknownNameError",
    "UnsafePathError",
]


def _restore(cls, args, state):
    error = cls.__new__(cls, *args)
    error.args = args
    error.__dict__.update(state)
    return error


class StitchmeshError(Exception):
    """Base of every exception stitchmesh raises on purpose."""

    def __reduce__(self):  # keyword attributes survive pickling (multiprocessing)
        return _restore, (type(self), self.args, self.__dict__)


class InputError(StitchmeshError, ValueError):
    """Bad input: the message names the bad value and what was expected.

    Parameters
    ----------
    detail : str, optional
        What is wrong. Without it, the message is built from `expected` and
        `value`: ``"expected {expected}, got {value!r}"``.
    file, line, field, value, expected, step
        Stored as the attributes of the same names.
    subject : str, optional
        What the message names before `detail` (default `field`).

    Attributes
    ----------
    file : str or None
        The file at fault (a model file, a mesh file, an output path).
    line : int or None
        1-based line in `file`, when known.
    field : str or None
        The parameter or field at fault, e.g. ``"divisions"``,
        ``"subarea[3].divisions"``, ``"eps"``, ``"-o"``.
    value : object
        The bad value, when there is one (else None).
    expected : str or None
        What was expected, in words.
    step : int or None
        0-based index of the step (subarea, part) at fault, when there is one.
    detail : str
        The message without its ``file:line: field:`` prefix.

    Notes
    -----
    The message is ``"{file}:{line}: {field}: {detail}"``, leaving out the
    parts that are None. A subclass may set the attributes before calling
    this constructor; those it does not pass are kept.
    """

    def __init__(self, detail: str | None = None, *, file=None, line: int | None = None,
                 field: str | None = None, value=None, expected: str | None = None,
                 step: int | None = None, subject: str | None = None):
        given = {"file": None if file is None else str(file), "line": line, "field": field,
                 "value": value, "expected": expected, "step": step}
        for name, given_value in given.items():  # a subclass may have set them already
            if given_value is not None or not hasattr(self, name):
                setattr(self, name, given_value)
        if detail is None:
            detail = (f"expected {self.expected}, got {self.value!r}"
                      if self.expected is not None else f"bad value {self.value!r}")
        self.detail = detail
        where = self.file if self.line is None or self.file is None else f"{self.file}:{self.line}"
        subject = field if subject is None else subject
        super().__init__(": ".join(str(p) for p in (where, subject, detail) if p))


class ParameterError(InputError):
    """An argument of a library function (a shape, a transform, an option) has a bad value."""


class ParameterTypeError(ParameterError, TypeError):
    """An argument of a library function has the wrong type (also a ``TypeError``)."""


class ModelError(InputError):
    """A model file that cannot be read or built.

    Attributes
    ----------
    file : str
        The model file (or ``"<string>"``).
    line : int or None
        1-based line of the field, when it could be found in the text.
    field : str or None
        The field at fault, e.g. ``"subarea[3].divisions"`` or ``"model.eps"``.
    detail : str
        What is wrong, naming the value found and what was expected.
    step : int or None
        0-based index of the subarea at fault, for errors of stitching.
    """

    def __init__(self, file: str, line: int | None, field: str | None, detail: str,
                 subject: str | None = None, step: int | None = None):
        super().__init__(detail, file=file, line=line, field=field, subject=subject,
                         step=step)


class DivisionConflictError(ModelError):
    """Sides of a model that must have the same number of elements and cannot.

    Raised by matched divisions (:mod:`stitchmesh.model.divisions`): given
    divisions that differ on glued sides, or a sum of counts no counts of at
    least 1 meet.

    Attributes
    ----------
    sides : tuple of (str, str, str)
        The two glued sides: (subarea path, subarea name, side), e.g.
        ``("subarea[2]", "web", "bottom")``.
    """

    def __init__(self, file: str, line: int | None, field: str | None, detail: str,
                 sides: tuple = ()):
        self.sides = tuple(sides)
        super().__init__(file, line, field, detail)


class MeshError(InputError):
    """Arrays or sets that do not make a valid :class:`~stitchmesh.Mesh`.

    Attributes
    ----------
    field : str
        ``"points"``, ``"cells"``, ``"node_sets"`` or ``"cell_sets"`` (with the
        set's name, e.g. ``"node_sets['bottom']"``).
    """


class MeshFileError(InputError):
    """A mesh file (or a matrix file) that cannot be read as one.

    Attributes
    ----------
    file : str
        The path of the file.
    """


class OutputPathError(InputError):
    """An output path that cannot be written (missing directory, a directory,
    an unknown extension).

    Attributes
    ----------
    file : str
        The path.
    field : str or None
        The option that named it, e.g. ``"-o"`` or ``"--report"``.
    """


class MissingPackageError(InputError, ImportError):
    """A feature whose optional package is not installed (the CLI: exit status 2).

    Attributes
    ----------
    package : str
        The package to install, e.g. ``"pymetis"``.
    extra : str
        The stitchmesh extra that installs it, e.g. ``"partition"``.
    """

    def __init__(self, what: str, package: str, extra: str):
        super().__init__(f"{what} needs {package}: pip install 'stitchmesh[{extra}]'")
        self.package = package
        self.extra = extra


class ResourceError(InputError):
    """A job refused for its size: it would need more memory (or time) than allowed.

    Attributes
    ----------
    estimate : int or float or None
        What the job would need (e.g. bytes of memory, node numbers to draw).
    limit : int or float or None
        The most that is allowed, in the same unit.
    value : int or float or None
        The estimate, too.
    expected : str or None
        The limit, in words.
    """

    def __init__(self, detail: str | None = None, *, estimate=None, limit=None, **fields):
        fields.setdefault("value", estimate)
        if limit is not None:
            fields.setdefault("expected", f"at most {limit}")
        super().__init__(detail, **fields)
        self.estimate = estimate
        self.limit = limit


class ModelSizeError(ModelError, ResourceError):
    """A model whose whole build would need more memory than allowed
    (:func:`stitchmesh.model.estimate.check_build`), refused before anything is meshed.

    Attributes
    ----------
    file, line, field
        As :class:`ModelError` (the field sets the size: ``"model.refine"`` or a
        subarea's ``divisions``).
    estimate, limit : int
        Bytes the build would need and the most allowed, as :class:`ResourceError`.
    """

    def __init__(self, file: str, line: int | None, field: str | None, detail: str, *,
                 estimate: int, limit: int):
        self.value, self.expected = estimate, f"at most {limit}"
        ModelError.__init__(self, file, line, field, detail)
        self.estimate, self.limit = estimate, limit  # after ResourceError's None


class SingularSystemError(InputError):
    """A finite element system with no unique solution (too few supports)."""


class RigidBodyModeError(SingularSystemError):
    """Supports that leave a rigid-body motion of the body (or of a part of it) free.

    Attributes
    ----------
    modes : tuple of str
        The free motions, e.g. ``("translation in y", "rotation about (0, 0.5)")``,
        prefixed with the part (``"part 2 of 3: ..."``) when the mesh has
        several connected parts.
    """

    def __init__(self, modes, *, file=None):
        self.modes = tuple(modes)
        count = len(self.modes)
        super().__init__(
            f"singular system: {count} rigid-body motion{' is' if count == 1 else 's are'} "
            "left free: "
            f"{'; '.join(self.modes)} (add supports or symmetry planes that hold "
            f"{'it' if count == 1 else 'them'})", file=file, field="supports", value=self.modes)


class NotConvergedError(SingularSystemError):
    """An iterative solver that stopped before reaching its tolerance.

    On the symmetric positive definite systems of stitchmesh it means a
    (nearly) singular matrix.

    Attributes
    ----------
    solver : str
    iterations : int
    relative_residual : float
        ``||b - A x|| / ||b||`` when it stopped.
    tolerance : float
    """

    def __init__(self, solver: str, iterations: int, relative_residual: float,
                 tolerance: float):
        self.solver, self.iterations = solver, iterations
        self.relative_residual, self.tolerance = relative_residual, tolerance
        super().__init__(f"{solver!r}: relative residual {relative_residual:.3g} after "
                         f"{iterations} iterations, expected at most {tolerance:.3g} (the "
                         "supports may leave a rigid-body motion; a direct solver says so)",
                         field="solver", value=solver)


class SolverUnavailableError(MissingPackageError):
    """A linear solver whose optional package is not installed.

    A :class:`MissingPackageError` (exit status 2).

    Attributes
    ----------
    solver : str
    package, extra : str
    """

    def __init__(self, solver: str, package: str, extra: str = "solvers"):
        self.solver = solver
        super().__init__(f"the solver {solver!r}", package, extra)
        self.field, self.value = "solver", solver


class FieldError(ParameterError):
    """A bad support, load or material of a finite element problem.

    The message is ``"<item>.<field>: <detail>"``.

    Attributes
    ----------
    item : str
        E.g. ``"supports[0]"`` (Python lists count from 0) or ``"support[1]"``
        (model files count from 1).
    field : str
        The attribute or key at fault, e.g. ``"set"``, ``"components"``.
    detail : str
    """

    def __init__(self, item: str, field: str, detail: str):
        super().__init__(detail, field=field, subject=f"{item}.{field}" if item else field)
        self.item = item


class ConflictingSupportsError(FieldError):
    """Two supports that prescribe different values for the same degree of freedom.

    Attributes
    ----------
    items : tuple of (str, str)
        The two supports, e.g. ``("support[1]", "support[2]")``; `item` is the second.
    node : int
        A node where they disagree (0-based).
    point : tuple of float
        Its coordinates.
    component : str
        Its component (``"x"``, ``"y"``, ``"z"``, or ``"temperature"``).
    values : tuple of (float, float)
        What each prescribes there.
    count : int
        How many DOFs they disagree on.
    """

    def __init__(self, items, node: int, point, component: str, values, count: int):
        self.items = tuple(items)
        self.node, self.component = int(node), component
        self.point = tuple(float(c) for c in point)
        self.values = tuple(float(v) for v in values)
        self.count = int(count)
        first, second = self.items
        where = ", ".join(f"{c:.6g}" for c in self.point)
        at = f"{component} of node {self.node} at ({where})"
        dofs = f"{count} DOFs (the first: {at})" if count > 1 else at
        super().__init__(second, "value",
                         f"{self.values[1]:.6g} conflicts with {first}'s {self.values[0]:.6g} "
                         f"at {dofs}; give each DOF one value")


class NonConformingInterfaceError(InputError):
    """Two parts touch, but their boundary node grids differ there.

    Attributes
    ----------
    unmatched : int
        Boundary nodes of either part that lie on the other part's boundary
        but have no partner within ``eps``.
    max_gap : float
        The largest distance from such a node to the nearest boundary node of
        the other part.
    cells_a, cells_b : (k,) int ndarray
        Cells of each part whose boundary facets carry those nodes.
    eps : float
        The coincidence radius that was used.
    """

    def __init__(self, message, unmatched, max_gap, cells_a, cells_b, eps):
        super().__init__(message)
        self.unmatched = unmatched
        self.max_gap = max_gap
        self.cells_a = cells_a
        self.cells_b = cells_b
        self.eps = eps


class OverlappingPartsError(InputError):
    """Two parts overlap: they share boundary facets that face the same way, a facet
    of one coincides with a facet between two cells of the other, or a boundary node
    or a cell of one lies inside the other.

    Attributes
    ----------
    cells : (k,) int ndarray
        Cells of the union (the first part's numbers first) that own those facets.
    parts : tuple of str
        The two parts, as the message names them (the union of the parts before
        a step, then the part being added).
    facets : int
        Boundary facets of the added part that coincide with facets of the
        other (0 when `nodes` lie inside it).
    nodes : int
        Boundary nodes of one part that lie inside the other (0 for facets).
    cells_inside : int
        Cells of one part whose centroids lie inside the other (found when no
        facet or node says so: a block on another's cells with other divisions).
    """

    def __init__(self, message, cells, parts=(), facets=0, nodes=0, cells_inside=0):
        super().__init__(message)
        self.cells = cells
        self.parts = tuple(parts)
        self.facets = int(facets)
        self.nodes = int(nodes)
        self.cells_inside = int(cells_inside)


class CompositionError(InputError):
    """A step of :func:`~stitchmesh.compose` failed.

    Attributes
    ----------
    step : int
        0-based index of the part being added.
    touched : tuple of int
        Indices of the earlier parts involved (for a non-conforming interface:
        those whose boundary it fails to match), possibly empty.
    cause : ValueError
        The error of the step (e.g. a :class:`NonConformingInterfaceError`).
    """

    def __init__(self, message, step, touched, cause):
        super().__init__(message, step=step)
        self.touched = touched
        self.cause = cause


class BodyLayoutError(ParameterError):
    """Holes (cavities) of a body that overlap, cross its outline or come closer than
    the clearance (:data:`stitchmesh.bodies.layout.CLEARANCE`).

    Attributes
    ----------
    holes : tuple of int
        The holes at fault, numbered from 1 in the order given (one for the
        outline, two for a pair).
    gap : float
        Their gap: to the outline, or between their extents along the axis that
        separates them best (negative when they cross or overlap).
    required : float
        The smallest gap allowed there.
    kind : str
        ``"overlap"``, ``"clearance"`` (two holes), ``"crossing"`` or ``"outline"``
        (a hole and the outline).
    """

    def __init__(self, detail: str, *, holes: tuple, gap: float, required: float,
                 kind: str, field: str = "holes"):
        self.holes, self.gap, self.required, self.kind = tuple(holes), gap, required, kind
        super().__init__(detail, field=field, value=self.holes)


class StitchWarning(UserWarning):
    """Two stitched parts are joined in a way that is valid but probably unintended.

    Attributes
    ----------
    parts : tuple of str
        The labels of the two parts (names, or "first part" / "second part").
    nodes : int
        The number of nodes they share.
    step : int or None
        0-based index of the part being added, when :func:`~stitchmesh.compose`
        warns.
    """

    def __init__(self, message: str, parts: tuple[str, ...] = (), nodes: int = 0,
                 step: int | None = None):
        super().__init__(message)
        self.parts = tuple(parts)
        self.nodes = int(nodes)
        self.step = step


class HingeWarning(StitchWarning):
    """Two parts share nodes but no facet: they touch only at points or along a line.

    Attributes
    ----------
    other : int or None
        When :func:`~stitchmesh.compose` warns: the 0-based index of the earlier part
        that the part at `step` meets (the two, and the parts glued to either by facets,
        share `nodes` nodes and no facet).
    """

    def __init__(self, message: str, parts: tuple[str, ...] = (), nodes: int = 0,
                 step: int | None = None, other: int | None = None):
        super().__init__(message, parts, nodes, step)
        self.other = other


class DisconnectedWarning(StitchWarning):
    """Two stitched parts share no node: the result has several components."""


class FormatWarning(UserWarning):
    """Something of the mesh or file cannot be represented and was left out."""


# -- model files: expressions and paths --------------------------------------------------
class ExpressionError(InputError):
    """An expression that cannot be read or evaluated.

    Attributes
    ----------
    expression : str
        The text as given (also `value`).
    position : int
        0-based index in `expression` of the fault (its length: at the end).
    field : str or None
        The parameter or field the expression belongs to (also `name`).
    problem : str
        What is wrong, without the location.
    detail : str
        `problem` with the column and (at most 60 characters of) the
        expression: the message without the ``field:`` prefix.
    """

    def __init__(self, problem: str, expression: str, position: int, name: str | None = None):
        self.expression = expression
        self.position = position
        self.problem = problem
        super().__init__(self._located(), field=name, value=expression)

    @property
    def name(self) -> str | None:
        """The parameter or field (`field`)."""
        return self.field

    def _located(self) -> str:
        text = self.expression
        if len(text) > 60:
            start = max(0, min(self.position - 30, len(text) - 60))
            text = ("..." if start else "") + text[start:start + 60] + \
                ("..." if start + 60 < len(text) else "")
        return f"{self.problem} at column {self.position + 1} of {text!r}"

    def named(self, name: str) -> ExpressionError:
        """This error, naming `name` (a parameter or field) from now on."""
        self.field = name
        self.args = (f"{name}: {self.detail}",)
        return self


class ExpressionSyntaxError(ExpressionError):
    """Text outside the grammar: an unexpected character, token or end."""


class ExpressionLimitError(ExpressionError):
    """An expression longer or more deeply nested than the limits allow."""


class UnknownNameError(ExpressionError):
    """A name that is neither a function, a constant nor a known parameter."""


class ExpressionMathError(ExpressionError):
    """Division by zero, a value outside a function's domain, or a result too large."""


class ParameterCycleError(ExpressionError):
    """Parameters whose expressions refer to each other in a circle.

    Attributes
    ----------
    cycle : tuple of str
        The parameters in the circle, the first repeated at the end.
    """

    def __init__(self, cycle: tuple[str, ...], expression: str, position: int):
        self.cycle = tuple(cycle)
        super().__init__("parameters refer to each other in a cycle: "
                         + " -> ".join(cycle), expression, position, cycle[0])


class UnsafePathError(InputError):
    """A path from a model file that leads outside the model file's folder.

    Attributes
    ----------
    field : str
        The field that names it, e.g. ``"model.output"``.
    value : str
        The path as the file gives it.
    directory : pathlib.Path
        The model file's folder (resolved).
    reason : str
        Why it is refused: absolute, climbs out with ``..``, a symbolic link
        leads out, holds a NUL character.
    target : pathlib.Path or None
        Where a symbolic link leads.
    """

    def __init__(self, field: str, value: str, directory: Path, reason: str,
                 target: Path | None = None):
        self.directory = directory
        self.reason = reason
        self.target = target
        super().__init__(f"{value!r} {reason}: a model file may name only files inside its "
                         "own folder (a path given on the command line is not limited)",
                         field=field, value=value)
