"""Parameter sweeps: every combination of a model's parameters built (and solved) as one task.

A sweep varies parameters of a model file's ``[parameters]`` table over
ranges (:class:`Range`, ``NAME=START:STOP:COUNT``); every combination of the
ranges' values is one *variant*. :func:`plan_sweep` reads the model once,
checks the names, and resolves each variant's model (the parameters
substituted into every field) on the calling side; :func:`run_sweep` runs the
variants as independent tasks (:func:`run_variant`: build, renumber unless
switched off, solve when a quantity needs it, collect the quantities) on
Dask distributed — a local cluster of worker processes, or an existing
cluster by its scheduler's address — or one after another in this process
(``workers=0``, no Dask needed).

What a variant collects (:data:`QUANTITIES`; ``stress:SET[:C]`` and
``reaction:SET[:C]`` as in :mod:`stitchmesh.fem.convergence`):

==================== =================================================================
``nodes``            nodes of the built mesh (``n``)
``elements``         elements (``m``)
``bandwidth``        max(n_max - n_min) after renumbering (before, with renumbering off)
``half_bandwidth``   (bandwidth + 1) · V
``profile``          the profile of the final numbering
``dofs``             degrees of freedom of the solve
``max_displacement`` largest nodal displacement magnitude (elasticity)
``max_von_mises``    largest nodal von Mises stress (elasticity)
``max_temperature``  largest temperature (heat conduction)
``max_flux``         largest heat flux magnitude (heat conduction)
``error_estimate``   the Zienkiewicz-Zhu estimate of the relative error, energy norm
``solve_seconds``    factorization plus substitution
==================== =================================================================

Only the first five need no solve; a sweep of those builds only.

A variant that fails with an :class:`~stitchmesh.errors.InputError` (a notch
that no longer fits the plate at some radius, an integer field given 6.5) is
recorded with the error's class, message and fields, and the others go on.
Any other exception in a variant (a bug, a worker that died) is recorded the
same way with status ``"error"`` instead of ``"failed"``.

Results are cached per variant in a directory, one JSON file named by the
SHA-256 of the resolved model (its subareas, options and problem tables, not
its file name or unused parameters), the collected quantities, the solve
options and the stitchmesh version: a sweep that stops (Ctrl-C, a lost
cluster) resumes where it stopped, and computes no variant twice. Failures
of bad input are cached too; errors are not (they run again next time).
Cache files are written atomically (:mod:`stitchmesh.files`) by the calling
side, so workers need no shared file system.

The worker processes of a local cluster ignore SIGINT: Ctrl-C stops the
caller, which then closes the cluster. Workers of an existing cluster need
stitchmesh (of the same version) installed.

The modules, by job: :mod:`~stitchmesh.sweep.variant` (the quantities, one
variant's task), :mod:`~stitchmesh.sweep.plan` (ranges, the variants),
:mod:`~stitchmesh.sweep.cache`, :mod:`~stitchmesh.sweep.cluster` (Dask),
:mod:`~stitchmesh.sweep.run`, :mod:`~stitchmesh.sweep.table` and
:mod:`~stitchmesh.sweep.figure`; this package exports what they offer.
"""

from .cache import (
    CACHE_FORMAT,
    check_cache,
    variant_key,
)
from .cluster import (
    MAX_WORKERS_PER_CORE,
    SCHEDULER_TIMEOUT,
    check_scheduler,
    check_workers,
    local_cluster,
    max_local_workers,
    require_distributed,
)
from .figure import (
    sweep_figure,
)
from .plan import (
    MAX_VARIANTS,
    Range,
    SweepPlan,
    SweepRequest,
    Variant,
    plan_sweep,
    prepare_sweep,
)
from .run import (
    Counts,
    SweepResult,
    run_sweep,
)
from .table import (
    TABLE_FORMATS,
    require_pyarrow,
    table_columns,
    write_table,
)
from .variant import (
    BUILD_QUANTITIES,
    QUANTITIES,
    SOLVE_QUANTITIES,
    VariantSettings,
    default_quantities,
    error_record,
    parse_quantities,
    run_variant,
)

__all__ = [
    "BUILD_QUANTITIES",
    "CACHE_FORMAT",
    "MAX_VARIANTS",
    "MAX_WORKERS_PER_CORE",
    "QUANTITIES",
    "SCHEDULER_TIMEOUT",
    "SOLVE_QUANTITIES",
    "TABLE_FORMATS",
    "Counts",
    "Range",
    "SweepPlan",
    "SweepRequest",
    "SweepResult",
    "Variant",
    "VariantSettings",
    "check_cache",
    "check_scheduler",
    "check_workers",
    "default_quantities",
    "error_record",
    "local_cluster",
    "max_local_workers",
    "parse_quantities",
    "plan_sweep",
    "prepare_sweep",
    "require_distributed",
    "require_pyarrow",
    "run_sweep",
    "run_variant",
    "sweep_figure",
    "table_columns",
    "variant_key",
    "write_table",
]
