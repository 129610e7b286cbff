"""Fig. 2(b)-(m): the strategy gallery, from stored training trajectories.

Each panel shows one episode chosen by :mod:`hydrotheory.analysis.gallery_picker`
(strategy recognition, not by eye): pursuer red, evader blue, time running
from lighter to darker colour, run/phase/episode written on the panel and a
bar of unit length (R0 = 1) at the bottom right, as in the caption of Fig. 2.  A panel that no
training run fills may show a recorded game of a targeted best response against its frozen target
(captioned "best response to <target>, game k"), and else a game of designed controllers
(:mod:`hydrotheory.analysis.designed_games`), its caption in brown starting "designed:".
(b)-(g) are games the pursuer wins, (h)-(m) games the evader wins.  Captions are wrapped at
words to the panel's width once the layout is fixed (in a very narrow panel, set smaller), so a
long source stays inside its panel; so are the titles.  Captions and titles are kept out of the
layout: a long line in the layout makes it narrow its panel until the line fits the column; a
caption sits on a pale box, so a track under it does not run through its words.  Each panel's
scale bar is a 1-2-5 length of at most a quarter of its view, its length written under it (a fixed
``unit`` instead keeps the view at least 1.6 bars wide).  A twirling panel zooms on the longest
recognised twirling of its game (and says so in its caption), where the loops of the trap show.
"""
from __future__ import annotations

import textwrap

import numpy as np
from matplotlib.text import Text

from hydrotheory.figures import style
from hydrotheory.figures.tracks import bar_length, draw_game, unit_bar

__all__ = ["fig2_gallery", "panel_title", "title_room"]


def _panel(ax, rule, pick, unit, layout):
    ax.set_gid(f"panel:{rule.letter}")
    ax.set_xticks([])
    ax.set_yticks([])
    for side in ("top", "right"):
        ax.spines[side].set_visible(True)
    title = ax.set_title(f"({rule.letter}) {rule.title}", loc="left", fontsize=6, pad=2, gid="title")
    title.set_in_layout(False)          # wrapped to the panel after the layout, not the panel shrunk to it
    if pick is None:
        ax.text(0.5, 0.5, "no episode\nrecognised", transform=ax.transAxes, ha="center", va="center",
                fontsize=6, color="0.5", gid="empty")
        return
    summary, traj = pick
    draw_game(ax, traj, lw=0.7)
    caption = summary.caption()
    designed = caption.startswith(layout["designed_prefix"])
    if designed:      # a designed-controller game, not a learned one: said on the panel, in colour
        caption = caption.replace(": ", ":\n", 1).replace(" vs ", "\nvs ")
    zoom = _zoom_rows(rule, summary, len(traj) - 1, layout["zoom_label"])
    if zoom is not None:
        _zoom(ax, traj, *zoom)
        caption += f"\n(zoom: decisions {zoom[0]}-{zoom[1]})"
    ax.text(0.03, 0.97, caption, transform=ax.transAxes, ha="left", va="top", fontsize=5,
            color="tab:brown" if designed else "black", gid="caption designed" if designed else "caption",
            bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.75}, zorder=5
            ).set_in_layout(False)           # wrapped to the panel after the layout, as the title
    if zoom is None:
        ax.margins(0.08)
        if unit is not None:
            _at_least(ax, _MIN_SPAN * unit)
    length = unit if unit is not None else bar_length(_view_span(ax))
    unit_bar(ax, length, f"{length:g}")


#: Smallest view, in units of the scale bar, each way: the bar and its label fit inside the panel.
_MIN_SPAN = 1.6
#: Decisions shown either side of the recognised trap in a zoomed panel.
_ZOOM_PAD = 5


def _zoom_rows(rule, summary, last_row: int, trap: str):
    """(first, last) decision of the longest recognised segment of the panel's trap (twirling), padded
    and within the game's rows 0..``last_row``; None where there is none or it spans the whole game."""
    if trap not in rule.requires or trap not in getattr(summary, "spans", {}):
        return None
    a, b = summary.spans[trap]
    first, last = max(0, a - _ZOOM_PAD), min(b + _ZOOM_PAD, last_row)
    return None if (first, last) == (0, last_row) else (first, last)


def _zoom(ax, traj, first, last):
    """View both swimmers over decisions ``first``..``last`` (the rest of the tracks is clipped)."""
    rows = traj[first:last + 1]
    x = np.concatenate([rows[:, 1], rows[:, 4]])
    y = np.concatenate([rows[:, 2], rows[:, 5]])
    half = 0.6 * max(x.max() - x.min(), y.max() - y.min(), 1e-3)
    cx, cy = 0.5 * (x.max() + x.min()), 0.5 * (y.max() + y.min())
    # The data limits, not fixed view limits: the equal aspect may still widen one side to the panel.
    ax.dataLim.set_points(np.array([[cx - half, cy - half], [cx + half, cy + half]]))
    ax.margins(0.0)
    ax.autoscale_view()


def _view_span(ax) -> float:
    """The longer side of the view (the equal aspect widens the shorter one to about it when drawn)."""
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    return max(abs(x1 - x0), abs(y1 - y0))


def _at_least(ax, span: float) -> None:
    """Grow the data limits about their centre to at least ``span`` data units in x and in y (the
    equal aspect then only widens one of them further; the view stays autoscaled)."""
    box = ax.dataLim
    cx, cy = 0.5 * (box.x0 + box.x1), 0.5 * (box.y0 + box.y1)
    ax.update_datalim([(cx - 0.5 * span, cy - 0.5 * span), (cx + 0.5 * span, cy + 0.5 * span)])
    ax.autoscale_view()


def _is_caption(text) -> bool:
    return (text.get_gid() or "").startswith("caption")


def panel_title(ax) -> Text:
    """The panel's title (a left title: not ``ax.title``, which is the centred one)."""
    return next(c for c in ax.get_children() if isinstance(c, Text) and c.get_gid() == "title")


def _fit_title(ax, right: float, renderer) -> None:
    """Wrap the panel's title at words until it ends left of ``right`` (display units)."""
    title = panel_title(ax)
    words = title.get_text()
    for width in range(len(words), 9, -1):
        title.set_text(textwrap.fill(words, width, break_long_words=False))
        if title.get_window_extent(renderer).x1 <= right:
            return


def title_room(ax, fig, renderer) -> float:
    """Right end allowed to a panel's title: short of the next panel of its row, or of the figure."""
    box = ax.get_window_extent(renderer)
    starts = [o.get_window_extent(renderer).x0 for o in fig.axes
              if o is not ax and o.get_visible() and abs(o.get_window_extent(renderer).y0 - box.y0) < 1
              and o.get_window_extent(renderer).x0 > box.x0]
    gap = (min(starts) - box.x1) if starts else fig.bbox.x1 - box.x1
    return box.x1 + 0.7 * gap


def _fit_caption(text, ax, renderer, narrowest: int = 10, smallest: float = 3.0) -> None:
    """Re-wrap ``text`` at words, narrower until it ends inside the panel; a panel narrower than
    ``narrowest`` characters shrinks the font instead (down to ``smallest`` points)."""
    box = ax.get_window_extent(renderer)
    # a margin wider than the caption's inset on the left: text extents measured at the figure's dpi
    # grow by a few per cent when the PNG is rendered at another
    right = box.x1 - 0.08 * box.width
    lines = text.get_text().split("\n")

    def fits(width):
        text.set_text("\n".join(textwrap.fill(line, width, break_long_words=False) for line in lines))
        return text.get_window_extent(renderer).x1 <= right

    if any(fits(width) for width in range(max(map(len, lines)), narrowest - 1, -1)):
        return
    while text.get_window_extent(renderer).x1 > right and text.get_fontsize() > smallest:
        text.set_fontsize(text.get_fontsize() - 0.25)


def _fit_captions(fig) -> None:
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        if ax.get_visible():
            _fit_title(ax, title_room(ax, fig, renderer), renderer)
        for text in ax.texts:
            if _is_caption(text):
                _fit_caption(text, ax, renderer)


def fig2_gallery(picks, layout, unit=None):
    """Fig. 2(b)-(m) from ``picks``: panel letter -> ``(EpisodeSummary, trajectory)`` or ``None``.

    ``layout``: ``{"panels": the panel rules, "zoom_label": the trap a panel zooms on, "designed_prefix":
    how a designed game's caption begins}``, as :data:`hydrotheory.analysis.designed_games.GALLERY_LAYOUT`.

    ``unit`` is the length of the scale bar (R0 in the paper's units); by default each panel's bar is
    sized to its view (:func:`hydrotheory.figures.tracks.bar_length`), its length written beside it.
    """
    panels = layout["panels"]
    n = len(panels)
    cols = (n + 1) // 2
    fig = style.figure("two", aspect=0.42)
    axes = fig.subplots(2, cols, squeeze=False)
    for ax, rule in zip(axes.flat, panels):
        _panel(ax, rule, picks.get(rule.letter), unit, layout)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    # room above each row for a title of two lines (titles are left out of the layout)
    top = 1.0 - 2.6 * 6 / 72 / fig.get_figheight()
    fig.tight_layout(pad=0.3, w_pad=0.8, h_pad=2.2, rect=(0.0, 0.0, 1.0, top))
    _fit_captions(fig)
    return fig
