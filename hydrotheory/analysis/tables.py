r"""Table I (Appendix B): the 13 features of the softmax-linear policy, as Markdown and LaTeX.

The rows are generated from :data:`hydrotheory.physics.sensing.FEATURE_NAMES` -- the
definitions the code uses -- and the memory ``mu`` from the parameters, so the
table cannot drift from the implementation.  Unlike the paper, which folds
F_7..F_12 into one row "for i = 7, 12", every feature gets its own row, and
each row also lists the feature evaluated by
:func:`hydrotheory.physics.sensing.update_features` on a reference observation (a
column a reader can recompute by hand from the formula next to it).  With
``feature_set="extended"`` the rows F14..F31 of Appendix B's extra features follow
(:data:`hydrotheory.physics.sensing.EXTENDED_FEATURES`).
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.core.params import FEATURE_SETS
from hydrotheory.physics.sensing import feature_names, new_features, update_features
from hydrotheory.core.errors import ParameterError

__all__ = ["feature_rows", "table1_markdown", "table1_latex", "REFERENCE_OBSERVATIONS"]

#: Successive observations (omega, Rhat, gamma) used for the value column:
#: the features after seeing them in this order.
REFERENCE_OBSERVATIONS = ((0.02, 0.03, 0.5), (-0.01, 0.05, 2.0), (0.04, 0.08, -1.0))


def feature_rows(mu: float = 0.3, feature_set: str = "table1") -> list[dict]:
    """One dict per feature of the vector of ``feature_set`` (Table I's 13, or 31 for
    ``extended``): index i (1-based), LaTeX definition, value on the reference."""
    mu = _check_mu(mu)
    if feature_set not in FEATURE_SETS:
        raise ParameterError(f"features.set must be one of {', '.join(FEATURE_SETS)}, got {feature_set!r}")
    F = new_features(feature_set)
    for k, (omega, rhat, gamma) in enumerate(REFERENCE_OBSERVATIONS):
        update_features(F, omega, rhat, gamma, mu, k == 0)
    names = feature_names(feature_set)
    return [{"i": i + 1, "latex": names[i], "value": float(F[i])} for i in range(len(names))]


def _caption(mu: float, feature_set: str = "table1") -> str:
    obs = ", ".join(str(o) for o in REFERENCE_OBSERVATIONS)
    extra = (" F_14..F_31: the extra features of Appendix B (features.set = extended), without memory."
             if len(feature_names(feature_set)) > len(feature_names()) else "")
    return (f"Features of the softmax-linear policy (Table I), memory mu = {mu:g}. "
            f"F_7..F_12 keep an exponential memory of F_1..F_6 "
            f"(about 1/mu = {1 / mu:.1f} past observations)." if mu > 0 else
            "Features of the softmax-linear policy (Table I), memory switched off (mu = 0).") + \
        f" Values: the features after the observations (omega, Rhat, gamma) = {obs}, in this order." + extra


def table1_markdown(mu: float = 0.3, feature_set: str = "table1") -> str:
    """Table I as a Markdown table (LaTeX math between dollars, as GitHub renders it)."""
    lines = ["# Table I: implemented features", "", _caption(mu, feature_set), "",
             "| i | definition | value |", "|---:|:---|---:|"]
    for row in feature_rows(mu, feature_set):
        lines.append(f"| {row['i']} | $\\mathcal{{F}}_{{{row['i']}}}(o_t) = {row['latex']}$ | "
                     f"{row['value']:.6g} |")
    return "\n".join(lines) + "\n"


def table1_latex(mu: float = 0.3, feature_set: str = "table1") -> str:
    """Table I as a LaTeX ``table`` environment (revtex-compatible)."""
    body = "\n".join(
        f"{row['i']} & $\\mathcal{{F}}_{{{row['i']}}}(o_t) = {row['latex']}$ & {row['value']:.6g} \\\\"
        for row in feature_rows(mu, feature_set))
    caption = _caption(mu, feature_set).replace("mu", r"$\mu$").replace("omega", r"$\omega$") \
        .replace("Rhat", r"$\hat R$").replace("gamma", r"$\gamma$")
    caption = caption.replace("F_7..F_12", r"$\mathcal{F}_{7\ldots12}$") \
        .replace("F_1..F_6", r"$\mathcal{F}_{1\ldots6}$").replace("F_14..F_31", r"$\mathcal{F}_{14\ldots31}$")
    return ("\\begin{table}[h!]\n\\centering\n\\begin{tabular}{|r|l|r|}\n\\hline\n"
            "$i$ & definition & value \\\\\n\\hline\n" + body + "\n\\hline\n\\end{tabular}\n"
            f"\\caption{{\\label{{tab:features}} {caption}}}\n\\end{{table}}\n")


def _check_mu(mu: float) -> float:
    if not (isinstance(mu, (int, float)) and math.isfinite(mu) and 0.0 <= mu <= 1.0):

        raise ParameterError(f"features.mu = {mu!r} is out of range; allowed [0, 1]")
    return float(np.float64(mu))
