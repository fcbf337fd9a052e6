"""The picture of a sweep: each quantity against each varied parameter."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..optional import require

if TYPE_CHECKING:
    from .run import SweepResult


def sweep_figure(result: SweepResult, title: str | None = None):
    """Each quantity against each varied parameter: a matplotlib Figure (imported here).

    One row of panels per quantity, one column per varied parameter; with
    several parameters, one line per combination of the others (a legend up to
    eight lines). Failed variants leave gaps, and a red cross on the parameter's
    axis marks each value at which one failed.
    """
    FigureCanvasAgg = require("matplotlib.backends.backend_agg", "plotting a sweep").FigureCanvasAgg
    Figure = require("matplotlib.figure", "plotting a sweep").Figure

    plan = result.plan
    names, quantities = plan.names, plan.settings.quantities
    figure = Figure(figsize=(4.0 * len(names) + 0.6, 2.8 * len(quantities) + 0.6),
                    layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(len(quantities), len(names), squeeze=False)
    for j, name in enumerate(names):
        others = [n for n in names if n != name]
        groups: dict[tuple, list[dict]] = {}
        for row in result.rows:
            groups.setdefault(tuple(row[n] for n in others), []).append(row)
        for i, quantity in enumerate(quantities):
            ax = axes[i][j]
            shown = {k: rows for k, rows in groups.items()
                     if any(r[quantity] is not None for r in rows)}
            for label, rows in shown.items():
                rows = sorted(rows, key=lambda r: r[name])
                x = [r[name] for r in rows]
                y = [np.nan if r[quantity] is None else r[quantity] for r in rows]
                text = ", ".join(f"{n} = {v:g}" for n, v in zip(others, label, strict=True))
                ax.plot(x, y, "o-", ms=3.5, lw=1.2, label=text or None)
            failed_at = sorted({r[name] for r in result.rows if r["status"] != "ok"})
            if failed_at:  # where variants failed: crosses on the parameter's axis
                ax.plot(failed_at, [0.0] * len(failed_at), "x", color="C3", ms=6,
                        transform=ax.get_xaxis_transform(), clip_on=False,
                        label="failed" if i == 0 else None)
            if i == 0 and (failed_at or (others and 1 < len(shown) <= 8)):
                ax.legend(fontsize=7)
            ax.set_xlabel(name)
            ax.set_ylabel(quantity)
            ax.grid(alpha=0.3)
    failed = len(result.rows) - result.count("ok")
    heading = title or Path(plan.source).stem
    figure.suptitle(f"{heading}: {len(result.rows)} variants"
                    + (f", {failed} failed" if failed else ""), fontsize=10)
    return figure
