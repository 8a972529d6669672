"""Drawing of :class:`~vibstab.paper.figures.FigureData` with matplotlib.

Only this module (and :mod:`vibstab.plot`) imports matplotlib; the figures' data are
computed elsewhere. Every figure carries its parameters and assumptions as a caption.
"""

from __future__ import annotations

import io
import textwrap
from pathlib import Path
from typing import TYPE_CHECKING

from .figures import FigureData, Panel

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def draw_panel(panel: Panel, ax: Axes) -> Axes:
    """Draw one panel into ``ax`` and return it."""
    for c in panel.curves:
        if panel.kind == "semilogx":
            ax.semilogx(c.x, c.y, c.style, label=c.label, lw=1.2)
        else:
            ax.plot(c.x, c.y, c.style, label=c.label, lw=1.2)
    if panel.kind == "nyquist":
        ax.plot([-1.0], [0.0], "k+", ms=10, mew=1.5)
        ax.axhline(0.0, color="0.75", lw=0.6)
        ax.axvline(0.0, color="0.75", lw=0.6)
    ax.set_xlabel(panel.xlabel)
    ax.set_ylabel(panel.ylabel)
    if panel.title:
        ax.set_title(panel.title, fontsize=9)
    if panel.xlim is not None:
        ax.set_xlim(*panel.xlim)
    if panel.ylim is not None:
        ax.set_ylim(*panel.ylim)
    ax.grid(True, which="major", color="0.9", lw=0.5)
    ax.legend(fontsize=7, loc="best")
    return ax


def draw(fig_data: FigureData) -> Figure:
    """A matplotlib Figure of ``fig_data``, its parameters written below the axes."""
    from matplotlib.figure import Figure

    n = len(fig_data.panels)
    fig = Figure(figsize=(6.4 * n if n > 1 else 6.4, 5.0), layout="constrained")
    axes = fig.subplots(1, n, squeeze=False)[0]
    for panel, ax in zip(fig_data.panels, axes, strict=True):
        draw_panel(panel, ax)
    fig.suptitle(fig_data.title, fontsize=11)
    width = 95 * n if n > 1 else 95
    fig.supxlabel("\n".join(textwrap.wrap(fig_data.caption(), width)), fontsize=7, color="0.3")
    return fig


def save(fig_data: FigureData, out_dir: Path, dpi: int = 110) -> tuple[list[Path], bytes, str]:
    """Write ``<id>.png`` and ``<id>.svg`` into ``out_dir``.

    Returns
    -------
    (list of Path, bytes, str)
        The files written, the PNG bytes and the SVG text (for embedding).
    """
    fig = draw(fig_data)
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=dpi)
    svg = io.StringIO()
    fig.savefig(svg, format="svg")
    p_png = out_dir / f"{fig_data.id}.png"
    p_svg = out_dir / f"{fig_data.id}.svg"
    p_png.write_bytes(png.getvalue())
    p_svg.write_text(svg.getvalue(), encoding="utf-8")
    return [p_png, p_svg], png.getvalue(), svg.getvalue()


def save_named(fig_data: FigureData, out_dir: str) -> tuple[list[str], bytes]:
    """:func:`save` for a worker process: file names and the PNG bytes."""
    paths, png, _ = save(fig_data, Path(out_dir))
    return [p.name for p in paths], png
