"""The rows of results/paper/comparison.csv, ours against the paper (:mod:`against_paper`
writes the parameter rows and the table, :mod:`reported` the rows of the numbers the paper's
text states): the columns, a row with every cell text, and the verdict of a parameter."""

from __future__ import annotations

import math

#: the table's columns, in order
COLUMNS = ("kind", "quantity", "e_n", "ours", "ours_sigma", "paper", "tolerance",
           "diff_sigma", "verdict", "how_measured")
#: the fit's parameters that are settings, not fitted (the N1 law's switch I*)
NOT_FITTED_KEYS = ("I_star",)


def number_text(value: float | None, digits: int = 4) -> str:
    """A number as table text (``%.<digits>g``); None -> '' (an undefined cell)."""
    if value is None:
        return ""
    if not math.isfinite(float(value)):
        raise ValueError(f"non-finite number {value!r} in the comparison table")
    return f"{float(value):.{digits}g}"


def row(kind: str, quantity: str, e_n: str, verdict: str, how: str, ours: float | str | None = None,
        sigma: float | None = None, paper: float | str | None = None, tolerance: str = "",
        diff_sigma: float | None = None) -> dict[str, str]:
    """One row of the table, every cell text."""
    def cell(value):
        return value if isinstance(value, str) else number_text(value)

    return {"kind": kind, "quantity": quantity, "e_n": e_n, "ours": cell(ours),
            "ours_sigma": cell(sigma), "paper": cell(paper), "tolerance": tolerance,
            "diff_sigma": number_text(diff_sigma, 3), "verdict": verdict, "how_measured": how}


def parameter_verdict(ours: float, sigma: float, paper: float) -> tuple[float | None, str]:
    """(|ours - paper| / sigma, verdict): within 1 or 2 sigma, else off by x % (n sigma);
    a zero sigma (a parameter the fit sets, e.g. K with no point below I*) has no sigma
    count."""
    diff = ours - paper
    off = f"{100.0 * diff / abs(paper):+.0f} %" if paper != 0 else f"{diff:+.3g}"
    if not sigma > 0:
        return None, ("agrees exactly (no 1-sigma)" if diff == 0
                      else f"off by {off} (no 1-sigma)")
    z = abs(diff) / sigma
    if z <= 1.0:
        return z, "agrees within 1 sigma"
    if z <= 2.0:
        return z, "agrees within 2 sigma"
    return z, f"off by {off} ({z:.1f} sigma)"
