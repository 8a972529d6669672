"""Drawing of :class:`~vibstab.paper.figures.FigureData` with matplotlib.

Only this module (and :mod:`vibstab.plot`) imports matplotlib; the figures' data are
computed elsewhere. Every figure carries its parameters and assumptions as a caption.
"""

from __future__ import annotations

import io
import textwrap
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .figures import FigureData, Panel

DPI = 200
"""Resolution of the PNG files (print resolution; the SVG files are vector)."""

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def _curves(panel: Panel, ax: Axes) -> None:
    for c in panel.curves:
        kw: dict[str, Any] = {"label": c.label, "lw": c.width}
        if c.color is not None:
            kw["color"] = c.color
        if panel.kind == "semilogx":
            ax.semilogx(c.x, c.y, c.style, **kw)
        elif panel.kind == "loglog":
            ax.loglog(c.x, c.y, c.style, **kw)
        elif panel.kind == "semilogy":
            ax.semilogy(c.x, c.y, c.style, **kw)
        else:
            ax.plot(c.x, c.y, c.style, **kw)


def _critical_point(panel: Panel, ax: Axes) -> None:
    ax.plot([panel.marker.real], [panel.marker.imag], "k+", ms=10, mew=1.5, zorder=5)
    ax.axhline(0.0, color="0.75", lw=0.6)
    ax.axvline(0.0, color="0.75", lw=0.6)


def draw_inset(panel: Panel, ax: Axes) -> Axes | None:
    """Draw ``panel.inset`` (a box around the critical point) enlarged in a corner of ``ax``.

    Returns the inset Axes, or None when the panel has no inset.

    Parameters
    ----------
    panel : Panel
        A panel of a :class:`~vibstab.paper.figures.FigureData`.
    ax : matplotlib.axes.Axes
        The panel's axes.
    """
    if panel.inset is None:
        return None
    x0, x1, y0, y1 = panel.inset
    sub = ax.inset_axes((0.62, 0.62, 0.36, 0.36))
    for c in panel.curves:
        kw: dict[str, Any] = {"lw": c.width}
        if c.color is not None:
            kw["color"] = c.color
        sub.plot(c.x, c.y, c.style, **kw)
    _critical_point(panel, sub)
    sub.set_xlim(x0, x1)
    sub.set_ylim(y0, y1)
    sub.tick_params(labelsize=6)
    sub.set_title(f"near {panel.marker.real:.3g}", fontsize=7)
    ax.indicate_inset_zoom(sub, edgecolor="0.4")
    return sub


def draw_panel(panel: Panel, ax: Axes) -> Axes:
    """Draw one panel into ``ax`` (with its inset, if any) and return it.

    Parameters
    ----------
    panel : Panel
        A panel of a :class:`~vibstab.paper.figures.FigureData`: its curves, axis
        labels and kind (Nyquist, mobility, ...).
    ax : matplotlib.axes.Axes
        Where to draw.
    """
    _curves(panel, ax)
    if panel.kind == "nyquist":
        _critical_point(panel, ax)
    ax.set_xlabel(panel.xlabel)
    ax.set_ylabel(panel.ylabel)
    if panel.title:
        ax.set_title(panel.title, fontsize=9)
    if panel.xlim is not None:
        ax.set_xlim(*panel.xlim)
    if panel.ylim is not None:
        ax.set_ylim(*panel.ylim)
    ax.grid(True, which="major", color="0.9", lw=0.5)
    ax.legend(fontsize=7, loc="lower left" if panel.inset is not None else "best")
    draw_inset(panel, ax)
    return ax


def draw(fig_data: FigureData) -> Figure:
    """A matplotlib Figure of ``fig_data``, its parameters written below the axes.

    Parameters
    ----------
    fig_data : FigureData
        A figure from :mod:`vibstab.paper.figures` (one or more panels).
    """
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


def save(fig_data: FigureData, out_dir: Path, dpi: int = DPI) -> tuple[list[Path], bytes, str]:
    """Write ``<id>.png`` and ``<id>.svg`` into ``out_dir``.

    Parameters
    ----------
    fig_data : FigureData
        A figure from :mod:`vibstab.paper.figures`.
    out_dir : pathlib.Path
        An existing directory; files of the same names are overwritten.
    dpi : int, default 200
        Resolution of the PNG.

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


def build_and_save(name: str, out_dir: str) -> tuple[FigureData, list[str], bytes]:
    """Compute figure ``name`` (:data:`~vibstab.paper.figures.FIGURES`) and :func:`save` it.

    For a worker process: returns the figure's data, the file names and the PNG bytes.

    Parameters
    ----------
    name : str
        A figure id, a key of :data:`~vibstab.paper.figures.FIGURES` (``"fig4b"``).
    out_dir : str
        An existing directory to write ``<name>.png`` and ``<name>.svg`` into.
    """
    from .figures import FIGURES

    fig_data = FIGURES[name]()
    paths, png, _ = save(fig_data, Path(out_dir))
    return fig_data, [p.name for p in paths], png
