"""Seconds and peak memory of the stages of a command (what ``build --json`` and
``solve --json`` report).

:class:`Stages` times named stages, ``with stages("assemble"): ...``, and
records the peak resident memory of the process during each: on Linux the
kernel's high-water mark (``VmHWM`` of ``/proc/self/status``) is reset at the
start of every stage (``/proc/self/clear_refs``), so each stage's peak is its
own. Where it cannot be reset, the peak is the process's peak so far
(``resource.getrusage``), and :attr:`Stages.own_peaks` is False. Stages may
nest: a parent's seconds leave out its children's, its peak is the largest it
reached outside them.
"""

from __future__ import annotations

import time
from contextlib import contextmanager

try:
    import resource
except ImportError:  # not a Unix system: no peak memory there
    resource = None

__all__ = ["Stages", "peak_memory", "resident_memory"]

_STATUS = "/proc/self/status"
_CLEAR_REFS = "/proc/self/clear_refs"


def _status(field: str) -> int | None:
    try:
        with open(_STATUS, encoding="ascii") as status:
            for line in status:
                if line.startswith(field):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def resident_memory() -> int:
    """Bytes: the resident memory of this process now (0 where unknown)."""
    return _status("VmRSS:") or 0


def peak_memory() -> int:
    """Bytes: the peak resident memory of this process (since the last reset)."""
    peak = _status("VmHWM:")
    if peak is not None:
        return peak
    if resource is None:
        return 0
    return int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024


def _reset_peak() -> bool:
    """Reset the kernel's high-water mark of resident memory; whether it could be."""
    try:
        with open(_CLEAR_REFS, "w", encoding="ascii") as clear:
            clear.write("5")
        return True
    except OSError:
        return False


class Stages:
    """A recorder of stages: ``with stages(name):`` adds the name's seconds and peak.

    Attributes
    ----------
    rows : dict
        ``{name: {"seconds": float, "peak_bytes": int, "added_bytes": int}}`` in
        the order the stages began: the peak resident memory during the stage,
        and how far above the memory at its start that peak was. A stage entered
        twice adds its seconds and keeps its larger peaks.
    own_peaks : bool
        Whether each peak is the stage's own (the high-water mark could be reset).
    """

    def __init__(self):
        self.rows: dict[str, dict] = {}
        self.own_peaks = True
        self._open: list[list] = []  # [name, began, children's seconds, peak so far]

    def _add(self, name: str, seconds: float, peak: int, start: int) -> None:
        row = self.rows[name]
        row["seconds"] += seconds
        row["peak_bytes"] = max(row["peak_bytes"], peak)
        row["added_bytes"] = max(row["added_bytes"], peak - start if start else 0)

    @contextmanager
    def __call__(self, name: str):
        """Time the block as stage `name` (its peak memory too)."""
        if self._open:  # the parent's peak so far, before this stage resets it
            self._open[-1][3] = max(self._open[-1][3], peak_memory())
        self.rows.setdefault(name, {"seconds": 0.0, "peak_bytes": 0, "added_bytes": 0})
        self.own_peaks &= _reset_peak()
        start = resident_memory()
        began = time.perf_counter()
        frame = [name, began, 0.0, 0]
        self._open.append(frame)
        try:
            yield self
        finally:
            self._open.pop()
            elapsed = time.perf_counter() - began
            self._add(name, elapsed - frame[2], max(frame[3], peak_memory()), start)
            if self._open:
                self._open[-1][2] += elapsed
                self.own_peaks &= _reset_peak()

    def progress(self, progress, names):
        """A progress callable like `progress` that also times the bars named in `names`
        (``{bar description: stage name}``) as stages."""
        @contextmanager
        def timed(desc: str, *args, **kwargs):
            stage = names.get(desc)
            with progress(desc, *args, **kwargs) as bar:
                if stage is None:
                    yield bar
                else:
                    with self(stage):
                        yield bar
        return timed

    def to_dict(self) -> dict:
        """``{name: {"seconds": ..., "peak_bytes": ..., "added_bytes": ...}}``, plain values."""
        return {name: dict(row) for name, row in self.rows.items()}

    def line(self) -> str:
        """The stages in one line: ``time: load 0.01 s, ..., write 0.20 s; peak memory 95 MB``."""
        parts = ", ".join(f"{name} {row['seconds']:.2f} s" for name, row in self.rows.items())
        peak = max((row["peak_bytes"] for row in self.rows.values()), default=0)
        return f"time: {parts}" + (f"; peak memory {peak / 1e6:.0f} MB" if peak else "")
