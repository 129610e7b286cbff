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
long source stays inside its panel.
"""
from __future__ import annotations

import textwrap

from hydrotheory.figures import style
from hydrotheory.analysis.designed_games import DESIGNED
from hydrotheory.analysis.gallery_picker import PANELS
from hydrotheory.figures.tracks import draw_game, unit_bar

__all__ = ["fig2_gallery"]


def _panel(ax, rule, pick, unit):
    ax.set_gid(f"panel:{rule.letter}")
    ax.set_xticks([])
    ax.set_yticks([])
    for side in ("top", "right"):
        ax.spines[side].set_visible(True)
    ax.set_title(f"({rule.letter}) {rule.title}", loc="left", fontsize=6, pad=2)
    if pick is None:
        ax.text(0.5, 0.5, "no episode\nrecognised", transform=ax.transAxes, ha="center", va="center",
                fontsize=6, color="0.5", gid="empty")
        return
    summary, traj = pick
    draw_game(ax, traj, lw=0.7)
    caption = summary.caption()
    designed = caption.startswith(DESIGNED)
    if designed:      # a designed-controller game, not a learned one: said on the panel, in colour
        caption = caption.replace(": ", ":\n", 1).replace(" vs ", "\nvs ")
    ax.text(0.03, 0.97, caption, transform=ax.transAxes, ha="left", va="top", fontsize=5,
            color="tab:brown" if designed else "black", gid="caption designed" if designed else "caption")
    ax.margins(0.08)
    unit_bar(ax, unit, f"{unit:g}")


def _is_caption(text) -> bool:
    return (text.get_gid() or "").startswith("caption")


def _fit_caption(text, ax, renderer, narrowest: int = 10, smallest: float = 3.0) -> None:
    """Re-wrap ``text`` at words, narrower until it ends inside the panel; a panel narrower than
    ``narrowest`` characters shrinks the font instead (down to ``smallest`` points)."""
    box = ax.get_window_extent(renderer)
    right = box.x1 - 0.03 * box.width          # a margin as wide as the caption's inset on the left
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
        for text in ax.texts:
            if _is_caption(text):
                _fit_caption(text, ax, renderer)


def fig2_gallery(picks, unit=1.0, panels=PANELS):
    """Fig. 2(b)-(m) from ``picks``: panel letter -> ``(EpisodeSummary, trajectory)`` or ``None``.

    ``unit`` is the length of the scale bar (R0 in the paper's units).
    """
    n = len(panels)
    cols = (n + 1) // 2
    fig = style.figure("two", aspect=0.42)
    axes = fig.subplots(2, cols, squeeze=False)
    for ax, rule in zip(axes.flat, panels):
        _panel(ax, rule, picks.get(rule.letter), unit)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.tight_layout(pad=0.3, w_pad=0.4, h_pad=0.6)
    _fit_captions(fig)
    return fig
