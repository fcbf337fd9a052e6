"""How a long job reports its progress: one protocol for every stage of every command.

A function that works in stages takes ``progress``: a callable
``progress(desc, total=None, unit=...)`` returning a context manager for one
stage, whose value has ``update(n=1)``, called as the stage advances
(``total`` items counted in ``unit``; ``total`` None for one opaque step).
The command line passes bars on stderr
(:func:`stitchmesh.cli.common.progress_factory`, tqdm); without one a stage
reports nothing (:func:`silent`). A bar that can show a line of status
(tqdm's ``set_postfix_str``) is given one by :func:`show_status`.
"""

from __future__ import annotations

from contextlib import nullcontext

__all__ = ["SilentBar", "show_status", "silent"]


class SilentBar:
    """The value of a :func:`silent` stage: a bar that shows nothing."""

    def update(self, n: int = 1) -> None:
        """Advance by `n` (nothing to show)."""


def silent(desc: str, total: int | None = None, unit: str = ""):
    """The progress callable that reports nothing (a stage whose bar is a SilentBar)."""
    return nullcontext(SilentBar())


def show_status(bar, text: str) -> None:
    """Show `text` beside `bar` where the bar can (tqdm's ``set_postfix_str``)."""
    show = getattr(bar, "set_postfix_str", None)
    if show is not None:
        show(text)
