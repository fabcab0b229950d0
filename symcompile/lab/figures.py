"""The laboratory's figures: one place for matplotlib, so every experiment's figure reads the same way.

Every figure has a title and a caption; images sit in docs/scene.md §1's image-plane coordinates at their true
aspect; maps carry a colour bar, category images a key.  Figures are drawn on matplotlib's
object-oriented `Figure` with the Agg canvas (no pyplot: no global backend, no figures left open in a
notebook or a long run) and written atomically.  matplotlib is the optional `[lab]` extra: without it
the lab stops before it renders anything, with one error that names the extra.
"""

from __future__ import annotations

import io
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from symcompile.images import to_rgb8
from symcompile.scene import Scene, unmagnified_half, write_atomic

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

EXTRA = "lab"
DPI = 100
PANEL_INCHES = 3.0
KEY_LINE_INCHES = 0.18
CAPTION_CHAR_INCHES, CAPTION_LINE_INCHES = 0.062, 0.16  # 8-point text, generously
LOG_FLOOR = 1e-16  # log maps span 1e-16 … 1: float64 rounding up to a whole colour unit
ANNOTATED_BARS = 12
SURFACE_COLOURS = {"void": "0.85", "A": "tab:red", "B": "tab:blue", "floor": "tab:olive"}


class MissingExtraError(ImportError, ValueError):
    """An optional dependency is missing.

    An ImportError for Python callers; also a ValueError, so that the CLI reports it on its one
    `symcompile: error: …` line like any other refused request.
    """


def require() -> None:
    """Raise `MissingExtraError` naming the `[lab]` extra unless matplotlib can be imported."""
    try:
        import matplotlib.figure  # noqa: F401
    except ImportError as err:
        raise MissingExtraError(
            f"lab: the laboratory's figures need matplotlib ({err}); install the extra: "
            f"pip install 'symcompile[{EXTRA}]'") from None


def figure(title: str, caption: str, nrows: int = 1, ncols: int = 1,
           panel: tuple[float, float] = (PANEL_INCHES, PANEL_INCHES), keys: int = 0,
           legend_rows: int = 0) -> tuple[Figure, np.ndarray]:
    """A titled, captioned figure of nrows × ncols panels; the axes come back as a 2-D array.

    `keys`: the most legend lines under any panel (see `show_categories`); the figure grows by them,
    or the constrained layout runs out of room and panels overlap the title.  `legend_rows`: lines
    of a figure-wide legend (see `figure_legend`), kept in a strip of its own above the caption.
    """
    require()
    from matplotlib.figure import Figure

    width = panel[0] * ncols
    caption = textwrap.fill(caption, width=int((width - 0.4) / CAPTION_CHAR_INCHES))
    caption_strip = 0.1 + (caption.count("\n") + 1) * CAPTION_LINE_INCHES
    strip = caption_strip + KEY_LINE_INCHES * legend_rows  # kept out of the constrained layout
    height = panel[1] * nrows + 0.4 + KEY_LINE_INCHES * keys + strip
    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    fig.get_layout_engine().set(rect=(0.0, strip / height, 1.0, 1.0 - strip / height))
    fig.text(0.5, 0.05 / height, caption, ha="center", va="bottom", fontsize=8)
    fig.legend_strip = (caption_strip / height, strip / height)  # where `figure_legend` goes
    axes = np.atleast_2d(fig.subplots(nrows, ncols, squeeze=False))
    fig.suptitle(title, fontsize=11, fontweight="bold")
    return fig, axes


def figure_legend(fig: Figure, ax: Axes, ncols: int) -> None:
    """One legend for the whole figure (the lines of `ax`), in the strip `figure(legend_rows=…)` kept."""
    bottom, top = fig.legend_strip
    legend = fig.legend(*ax.get_legend_handles_labels(), loc="center", bbox_to_anchor=(0.5, (bottom + top) / 2),
                        ncols=ncols, fontsize=7, frameon=False)
    legend.set_in_layout(False)


def save(fig: Figure, path: Path) -> str:
    """Write the figure as PNG (atomically) through the Agg canvas; returns the file's name."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    write_atomic(path, buf.getvalue())
    return path.name


Box = tuple[slice, slice]  # (rows, columns) of a crop


def extent(scene: Scene, width: int, height: int, box: Box | None = None) -> tuple[float, float, float, float]:
    """(left, right, bottom, top) of the pixel grid, or a crop of it, in image-plane coordinates (docs/scene.md §1)."""
    s = 2.0 * unmagnified_half(scene.R, scene.e) * scene.magnify / min(width, height)
    left, top = scene.center[0] - width / 2 * s, scene.center[1] + height / 2 * s
    rows, cols = box if box is not None else (slice(0, height), slice(0, width))
    return left + cols.start * s, left + cols.stop * s, top - rows.stop * s, top - rows.start * s


def bounding_box(mask: np.ndarray, pad: int = 6) -> Box:
    """The rows and columns holding every True pixel of `mask`, widened by `pad`, made square."""
    rows, cols = np.nonzero(mask)
    if rows.size == 0:
        return slice(0, mask.shape[0]), slice(0, mask.shape[1])
    side = max(np.ptp(rows), np.ptp(cols)) + 1 + 2 * pad
    box = []
    for idx, n in ((rows, mask.shape[0]), (cols, mask.shape[1])):
        start = int(min(max((idx.min() + idx.max() + 1 - side) // 2, 0), max(n - side, 0)))
        box.append(slice(start, min(start + side, n)))
    return box[0], box[1]


def _frame(ax: Axes, scene: Scene | None, title: str, shape: tuple[int, ...], box: Box | None) -> dict[str, Any]:
    ax.set_title(title, fontsize=9)
    if scene is None:  # pixel axes
        ax.set_xlabel("column i (px)", fontsize=8)
        ax.set_ylabel("row j (px)", fontsize=8)
        rows, cols = box if box is not None else (slice(0, shape[0]), slice(0, shape[1]))
        placement = {"extent": (cols.start - 0.5, cols.stop - 0.5, rows.stop - 0.5, rows.start - 0.5)}
    else:
        ax.set_xlabel("x (image plane)", fontsize=8)
        ax.set_ylabel("y (image plane)", fontsize=8)
        placement = {"extent": extent(scene, shape[1], shape[0], box)}
    ax.tick_params(labelsize=7)
    ax.set_anchor("N")  # an equal-aspect image sits at the top of its cell; a key below it follows it
    return {"origin": "upper", "aspect": "equal", "interpolation": "nearest", **placement}


def _crop(values: np.ndarray, box: Box | None) -> np.ndarray:
    return values if box is None else values[box[0], box[1]]


def show_image(ax: Axes, image: np.ndarray, scene: Scene | None, title: str, box: Box | None = None) -> None:
    """An RGB image (NaNs painted magenta, as in every PNG of the package) at its true aspect."""
    ax.imshow(to_rgb8(_crop(image, box)), **_frame(ax, scene, title, image.shape, box))


def show_map(fig: Figure, ax: Axes, values: np.ndarray, scene: Scene | None, title: str, label: str,
             log: bool = False, vmin: float | None = None, vmax: float | None = None,
             cmap: str = "magma", mask: np.ndarray | None = None, box: Box | None = None) -> None:
    """A scalar map with its colour bar.

    `log` maps span [vmin, vmax] logarithmically (default: 1e-16 up to the decade above the largest
    value); values at or below vmin (exact zeros included) take the bar's lowest colour, shown by the
    bar's pointed end.  Pixels outside `mask` and NaNs are drawn grey and named in the bar's label.
    """
    from matplotlib import colormaps
    from matplotlib.colors import LogNorm, Normalize

    colours = colormaps[cmap].with_extremes(bad="0.75")
    shown = np.ma.masked_invalid(np.asarray(values, dtype=np.float64))
    if mask is not None:
        shown = np.ma.masked_where(~mask, shown)
    if log:
        low = LOG_FLOOR if vmin is None else vmin
        if vmax is None:
            largest = float(shown.max()) if shown.count() else low
            vmax = 10.0 ** np.ceil(np.log10(max(largest, 10 * low)))
        norm = LogNorm(low, vmax, clip=False)
        colours = colours.with_extremes(under=colours(0.0))
        shown = np.ma.where(shown <= low, low / 2, shown)  # below the bar: its lowest colour
        extend = "min"
    else:
        norm, extend = Normalize(vmin, vmax), "neither"
    im = ax.imshow(_crop(shown, box), cmap=colours, norm=norm, **_frame(ax, scene, title, values.shape, box))
    grey = " (grey: not measured)" if mask is not None else ""
    # the bar as an inset: exactly as tall as the image (an equal-aspect axes box), whatever the cell
    bar = fig.colorbar(im, cax=ax.inset_axes((1.04, 0.0, 0.05, 1.0)), extend=extend)
    bar.set_label(label + grey, fontsize=8)
    bar.ax.tick_params(labelsize=7)


def show_categories(ax: Axes, labels: np.ndarray, key: dict[int, tuple[str, Any]], scene: Scene | None,
                    title: str, under: np.ndarray | None = None, box: Box | None = None) -> None:
    """An integer category image with a key (legend, under the panel) naming every category and its
    pixel count (over the whole image).  `under` (an RGB image) shows through, dimmed, where a
    category's colour is None.
    """
    from matplotlib.colors import to_rgb
    from matplotlib.patches import Patch

    h, w = labels.shape
    rgb = np.zeros((h, w, 3)) if under is None else 0.35 * to_rgb8(under) / 255
    handles = []
    for value, (name, colour) in key.items():
        where = labels == value
        if colour is not None:
            rgb[where] = to_rgb(colour)
        handles.append(Patch(facecolor=to_rgb(colour) if colour is not None else "0.3",
                             edgecolor="k", label=f"{name} ({int(where.sum())} px)"))
    ax.imshow(_crop(rgb, box), **_frame(ax, scene, title, labels.shape, box))
    ax.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False)


def log_axes(ax: Axes, title: str, xlabel: str, ylabel: str, x: bool = True, y: bool = True) -> None:
    """A plot panel with labelled (log) axes and a grid."""
    ax.set_title(title, fontsize=9)
    ax.set_xlabel(xlabel, fontsize=8)
    ax.set_ylabel(ylabel, fontsize=8)
    if x:
        ax.set_xscale("log")
    if y:
        ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.tick_params(which="both", labelsize=7)


def bars(ax: Axes, names: Sequence[str], values: Sequence[float], title: str, ylabel: str,
         log: bool = True, colours: Sequence[Any] | None = None, bottom: float = 1.0) -> None:
    """A labelled bar chart, each bar annotated with its value (up to `ANNOTATED_BARS` bars: more would
    overprint); log bars rise from `bottom`."""
    xs = np.arange(len(names))
    drawn = ax.bar(xs, values, color=colours)
    if len(names) <= ANNOTATED_BARS:
        ax.bar_label(drawn, labels=[f"{v:.3g}" for v in values], fontsize=6)
    ax.set_xticks(xs, names, rotation=30, ha="right", fontsize=7)
    ax.set_title(title, fontsize=9)
    ax.set_ylabel(ylabel, fontsize=8)
    if log:
        ax.set_yscale("log")
        ax.set_ylim(bottom=bottom)  # a fixed floor, so that bar lengths compare as ratios
    ax.tick_params(axis="y", labelsize=7)
