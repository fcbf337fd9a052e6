"""Where a build's time and memory go: seconds and peak memory per stage.

:class:`StageClock` times named stages (``with clock.stage("compose"): ...``);
:func:`~stitchmesh.model.build_model` records ``divisions``, ``shapes``,
``compose``, ``check`` and ``renumber`` on the clock it is given (or its own),
and ``stitchmesh build`` adds ``load`` and ``write``. The library only records:
the command line shows the record (one line of text, or a dict in ``--json``).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

__all__ = ["Stage", "StageClock", "peak_memory"]


def peak_memory() -> int | None:
    """The peak resident memory of this process so far, in bytes (None where unknown)."""
    try:
        import resource
    except ImportError:  # pragma: no cover - not POSIX
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(peak) if sys.platform == "darwin" else int(peak) * 1024  # Linux: kB


@dataclass(frozen=True)
class Stage:
    """One timed stage.

    Attributes
    ----------
    name : str
    seconds : float
        Wall time of the stage.
    peak_memory : int or None
        The process's peak resident memory at the end of the stage, in bytes
        (a running maximum: the stage that raised it is the first with the
        higher value).
    """

    name: str
    seconds: float
    peak_memory: int | None


class StageClock:
    """Records :class:`Stage` s in the order they run."""

    def __init__(self):
        self.stages: list[Stage] = []

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        """Time the body of the ``with`` block as stage `name` (a repeated name adds up)."""
        start = time.perf_counter()
        try:
            yield
        finally:
            self.stages.append(Stage(name, time.perf_counter() - start, peak_memory()))

    def totals(self) -> dict[str, Stage]:
        """Each stage's name and its seconds summed over its runs, the last peak memory."""
        out: dict[str, Stage] = {}
        for stage in self.stages:
            before = out.get(stage.name)
            seconds = stage.seconds + (before.seconds if before is not None else 0.0)
            out[stage.name] = Stage(stage.name, seconds, stage.peak_memory)
        return out

    def to_dict(self) -> dict[str, dict]:
        """``{stage: {"seconds": s, "peak_memory_mb": MB}}`` in the order they ran."""
        return {name: {"seconds": round(stage.seconds, 6),
                       "peak_memory_mb": None if stage.peak_memory is None
                       else round(stage.peak_memory / 1e6, 1)}
                for name, stage in self.totals().items()}

    def line(self) -> str:
        """The stages in one line: ``time: load 0.01 s, ..., write 0.2 s; peak memory 95 MB``."""
        totals = self.totals()
        parts = ", ".join(f"{name} {stage.seconds:.2f} s" for name, stage in totals.items())
        peaks = [s.peak_memory for s in totals.values() if s.peak_memory is not None]
        memory = f"; peak memory {max(peaks) / 1e6:.0f} MB" if peaks else ""
        return f"time: {parts}{memory}"
