"""Figures written to PNG, SVG or PDF files atomically (:func:`save_figure`): the
resolution checked, 3D Axes trimmed to what they show, PNGs optionally as palette images."""

from __future__ import annotations

import math
from numbers import Real
from pathlib import Path

import numpy as np

from ..errors import ParameterError, ResourceError
from ..files import atomic_output
from ..limits import MAX_PIXEL_SIDE, MAX_PIXELS
from .common import DPI, is_3d, projected_points, require_matplotlib, root_figure

FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
"""The picture formats by file extension."""


def _palette_png(figure, stream, colors: int, dpi: float, savefig_kwargs) -> None:
    """Write `figure` as a PNG of at most `colors` colours (a palette image) to `stream`."""
    import io

    from PIL import Image  # a dependency of matplotlib

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi, **savefig_kwargs)
    buffer.seek(0)
    with Image.open(buffer) as image:
        image.load()
        if image.mode == "RGBA" and image.getextrema()[3][0] == 255:  # opaque
            image = image.convert("RGB")
        method = Image.Quantize.MEDIANCUT if image.mode == "RGB" else Image.Quantize.FASTOCTREE
        image.quantize(colors=colors, method=method).save(stream, format="png", optimize=True)


def _content_bbox_3d(ax, renderer):
    """Window extent of what a 3D Axes shows (scene, axis labels, title, legend), or None.

    A 3D Axes occupies a square, most of which is empty for a wide or tall
    body; ``bbox_inches="tight"`` keeps the whole square.
    """
    from matplotlib.transforms import Bbox
    from mpl_toolkits.mplot3d import proj3d

    boxes = [axis.get_tightbbox(renderer) for axis in (ax.xaxis, ax.yaxis, ax.zaxis)]
    if ax.title.get_text():
        boxes.append(ax.title.get_window_extent(renderer))
    legend = ax.get_legend()
    if legend is not None and legend.get_visible():
        boxes.append(legend.get_window_extent(renderer))
    corners = projected_points(ax)
    if len(corners):
        pixels = ax.transData.transform(corners)
        boxes.append(Bbox([pixels.min(axis=0), pixels.max(axis=0)]))
    for text in ax.texts:  # a 3D text's own position is not where the draw put it
        box = text.get_window_extent(renderer)
        if hasattr(text, "get_position_3d"):
            x, y, _ = proj3d.proj_transform(*text.get_position_3d(), ax.get_proj())
            x, y = ax.transData.transform((x, y))
            box = Bbox.from_bounds(x, y - 0.5 * box.height, box.width, box.height)
        boxes.append(box)
    boxes = [box for box in boxes if box is not None and box.width > 0 and np.isfinite(box.x0)]
    return Bbox.union(boxes) if boxes else None


def _tight_bbox(figure, pad: float):
    """The picture's extent in inches, trimming the empty parts of 3D Axes; None if no 3D."""
    from matplotlib.transforms import Bbox

    if not any(is_3d(ax) for ax in figure.axes):
        return None
    figure.draw_without_rendering()
    renderer = figure.canvas.get_renderer()
    boxes = []
    for ax in figure.axes:
        box = _content_bbox_3d(ax, renderer) if is_3d(ax) else ax.get_tightbbox(renderer)
        if box is not None:
            boxes.append(box)
    boxes += [text.get_window_extent(renderer) for text in figure.texts if text.get_text()]
    box = Bbox.union(boxes).transformed(figure.dpi_scale_trans.inverted())
    return box.padded(pad)


def _check_resolution(figure, dpi, file_format: str) -> None:
    """Refuse a `dpi` that is not a positive number, or that makes a raster too large."""
    if isinstance(dpi, bool) or not isinstance(dpi, Real) or not (
            math.isfinite(dpi) and dpi > 0):
        raise ParameterError(field="dpi", value=dpi, expected="a positive number")
    if file_format != "png":
        return
    width, height = (float(v) * dpi for v in figure.get_size_inches())
    pixels = width * height
    if max(width, height) > MAX_PIXEL_SIDE or pixels > MAX_PIXELS:
        raise ResourceError(
            f"{dpi:g} dots per inch make a picture of {width:.0f} x {height:.0f} pixels; "
            f"expected at most {MAX_PIXEL_SIDE} along a side and {MAX_PIXELS:,} in all "
            f"(at most about {_largest_dpi(figure):.0f} dpi for this figure)",
            field="dpi", value=dpi, estimate=pixels, limit=MAX_PIXELS)


def _largest_dpi(figure) -> float:
    width, height = (float(v) for v in figure.get_size_inches())
    return min(MAX_PIXEL_SIDE / max(width, height), math.sqrt(MAX_PIXELS / (width * height)))


def save_figure(figure, path, *, dpi: float = DPI, colors: int | None = None,
                **savefig_kwargs) -> Path:
    """Write a figure to a PNG, SVG or PDF file atomically.

    The picture is written to a temporary file in the same directory and moved
    over `path` with :func:`os.replace`, so `path` is either the old file or
    the complete new one; the temporary file is removed if writing fails.

    Parameters
    ----------
    figure : matplotlib Figure or Axes
        The picture (an Axes stands for its figure).
    path : str or os.PathLike
        ``.png``, ``.svg`` or ``.pdf``; the directory must exist.
    dpi : float
        Resolution of a PNG.
    colors : int, optional
        Write a PNG as a palette image of at most this many colours (2 to 256),
        typically 3 to 4 times smaller; 256 is indistinguishable for these
        pictures. Default: full colour.
    **savefig_kwargs
        Passed to :meth:`matplotlib.figure.Figure.savefig` (default
        ``bbox_inches="tight"``, so that no label is cut).

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    ParameterError
        If the extension is not one of ``.png``, ``.svg``, ``.pdf``, or `dpi`
        is not a positive number.
    ResourceError
        If `dpi` makes a PNG larger than :data:`stitchmesh.limits.MAX_PIXELS`
        pixels (or :data:`~stitchmesh.limits.MAX_PIXEL_SIDE` along a side).
    OutputPathError
        If the directory does not exist.
    """
    require_matplotlib()
    path = Path(path)
    file_format = FORMATS.get(path.suffix.lower())
    if file_format is None:
        raise ParameterError(f"{str(path)!r}: expected a .png, .svg or .pdf file, "
                             f"got the extension {path.suffix or '(none)'!r}")
    figure = root_figure(figure)
    if colors is not None and (file_format != "png" or not 2 <= int(colors) <= 256
                               or int(colors) != colors):
        raise ParameterError(f"colors: expected an integer in [2, 256] for a .png file, got "
                             f"{colors!r} for {str(path)!r}")
    _check_resolution(figure, dpi, file_format)
    savefig_kwargs.setdefault("pad_inches", 0.08)
    with atomic_output(path) as output:
        if "bbox_inches" not in savefig_kwargs:
            box = _tight_bbox(figure, savefig_kwargs["pad_inches"])
            savefig_kwargs["bbox_inches"] = "tight" if box is None else box
        with open(output.temp, "wb") as stream:
            if colors is None:
                figure.savefig(stream, format=file_format, dpi=dpi, **savefig_kwargs)
            else:
                _palette_png(figure, stream, int(colors), dpi, savefig_kwargs)
    return path
