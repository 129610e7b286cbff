"""Fig. 2(b)-(m): the strategy gallery, from stored training trajectories.

Each panel shows one episode chosen by :mod:`hydrotheory.analysis.gallery_picker`
(strategy recognition, not by eye): pursuer red, evader blue, time running
from lighter to darker colour, run/phase/episode written on the panel and a
bar of unit length (R0 = 1) at the bottom right, as in the caption of Fig. 2.  A panel that no
learned game fills shows a game of designed controllers
(:mod:`hydrotheory.analysis.designed_games`), its caption in brown starting "designed:".
(b)-(g) are games the pursuer wins, (h)-(m) games the evader wins.
"""
from __future__ import annotations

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
    return fig
