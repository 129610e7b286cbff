"""Shared figure style, sized for Phys. Rev. Fluids' one- and two-column widths.

Figure functions call :func:`figure` instead of ``plt.figure`` so that every
panel shares fonts and widths; the module selects the non-interactive ``Agg``
backend unless a backend was already chosen (e.g. inside JupyterLab).
"""
from __future__ import annotations

import matplotlib

# Notebook backends report themselves as "inline" (matplotlib >= 3.9) or by module path.
if not any(k in matplotlib.get_backend().lower() for k in ("inline", "nbagg", "widget", "ipympl")):
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import io
from pathlib import Path
from hydrotheory.core.io import atomic_write_bytes

ONE_COLUMN = 3.4   # inches, APS single column
TWO_COLUMN = 7.0   # inches, APS double column
PURSUER = "tab:red"
EVADER = "tab:blue"
#: Resolution of every saved raster (PNG).  :func:`save` passes it explicitly: the rc value below only
#: holds inside :func:`apply_style`, and a Figure saved outside it would fall back to its 100 dpi.
DPI = 200
RC_PARAMS = {
    "font.size": 8, "axes.labelsize": 8, "axes.titlesize": 8, "legend.fontsize": 7,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "lines.linewidth": 1.0, "savefig.dpi": DPI,
    "figure.dpi": 100, "axes.spines.top": False, "axes.spines.right": False,
}


def figure(width: str | float = "one", aspect: float = 0.75, **kwargs):
    """A Figure of the journal width ``"one"`` / ``"two"`` (or inches) and height = aspect * width."""
    w = {"one": ONE_COLUMN, "two": TWO_COLUMN}.get(width, width)
    with plt.rc_context(RC_PARAMS):
        fig = plt.figure(figsize=(w, w * aspect), **kwargs)
    return fig


def apply_style():
    """Use the shared rc parameters for subsequent drawing (returns a context manager)."""
    return plt.rc_context(RC_PARAMS)


def save(fig, stem) -> list[str]:
    """Write ``stem.pdf`` and ``stem.png`` (at :data:`DPI`) atomically; returns the paths."""
    paths = []
    for ext in ("pdf", "png"):
        buf = io.BytesIO()
        meta = {"CreationDate": None} if ext == "pdf" else {"Software": None}
        fig.savefig(buf, format=ext, dpi=DPI, bbox_inches="tight", metadata=meta)
        path = Path(f"{stem}.{ext}")
        atomic_write_bytes(path, buf.getvalue())
        paths.append(str(path))
    return paths


def state_size(fig, text: str):
    """Write ``text`` (the size a figure was computed at, e.g. "size: 2 runs x 2 phases x 40 episodes")
    in small grey type under the figure's bottom-left corner, so a small-size figure says so itself."""
    fig.text(0.0, -0.01, text, ha="left", va="top", fontsize=6, color="0.35", wrap=True)
    return fig


def vorticity_colorbar(ax, mesh, label: str = r"vorticity $\omega$"):
    """A colour bar for the vorticity ``mesh`` of the flow panel ``ax``, in a narrow inset along the
    panel's right edge (a child of ``ax``: the figure's grid of panels is unchanged); its axes' gid
    is ``"colorbar:vorticity"``."""
    cax = ax.inset_axes([1.02, 0.12, 0.035, 0.76])
    bar = ax.figure.colorbar(mesh, cax=cax)
    bar.set_label(label, fontsize=6, labelpad=1)
    cax.tick_params(labelsize=5, length=2, pad=1)
    cax.set_gid("colorbar:vorticity")
    return bar
