"""results/paper/comparison.csv (and its report table): our fits and measured numbers against
the paper's Tables I-IV and the numbers its text states.

Two kinds of rows, one table (:data:`COLUMNS`; every cell a number or text, never NaN):

* ``parameter``: every parameter of every law of Tables I-IV and Fig. 3a for each e_n of the
  config, ours (``fit.yaml`` of ``python -m analysis fit``; a fit to several sources adds the
  fit of each source alone, ``mk.mu_s [rheometer]``) with its 1-sigma beside the
  paper's, the difference in sigmas and a verdict (:func:`parameter_verdict`): ``agrees
  within 1 sigma`` / ``agrees within 2 sigma`` / ``off by x % (n sigma)``, or ``not fitted:
  <reason>`` (the fit's ``fit_info.<law>.skipped``).
* ``reported``: every number of ``reported:`` in chuteflow/data/paper_values.yaml, ours as
  measured from the cases' steady.csv (:mod:`reproduce.reported`, which says how in each row),
  or ``not measured: <why>``.
"""

from __future__ import annotations

import html

import numpy as np
import pandas as pd

from analysis.fit_files import FitFile
from chuteflow.paper import paper_values
from continuum.laws import LAWS

from .against_paper_rows import COLUMNS, NOT_FITTED_KEYS, parameter_verdict, row
from .reported import reported_rows


def _paper_law(law: str, e_n: str) -> dict[str, float]:
    table = paper_values()["rheology"].get(law) or {}
    for key, value in table.items():
        if key != "I_star" and float(key) == float(e_n):
            return {k: float(v) for k, v in value.items()}
    return {}


def _paper_e_ns() -> list[str]:
    keys = set()
    for law in LAWS:
        keys |= {f"{float(k):g}" for k in (paper_values()["rheology"].get(law) or {})
                 if k != "I_star"}
    return sorted(keys, key=float)


def law_rows(law: str, e_n: str, fit: FitFile | None, source: str = ""
             ) -> list[dict[str, str]]:
    """The rows of one law at one e_n: one per parameter (or one ``not fitted``/``not
    measured`` row); ``source``: the fit of one source alone (``by_source:`` of a fit to
    several), named after each quantity."""
    entry = LAWS[law]
    paper = _paper_law(law, e_n)
    title = entry.title + (f" [{source}]" if source else "")
    if fit is None:
        return [row("parameter", f"{title}", e_n, "not measured: no fit file of this e_n (no "
                    "DEM case of it in the config)", "no fit file", paper=", ".join(f"{k} = {v:g}"
                                                                 for k, v in paper.items()))]
    rheology = (fit.data.get("rheology") or {}).get(law) or {}
    ours = next((v for k, v in rheology.items() if k != "I_star" and float(k) == float(e_n)),
                None)
    info = (fit.data.get("fit_info") or {}).get(law) or {}
    where = f"by_source.{source}." if source else ""
    how = (f"{fit.path}: {where}rheology.{law}, {where}uncertainty.{law} (python -m analysis "
           "fit)")
    cases = info.get("cases_used") or str(
        (fit.data.get("fit_info") or {}).get("cases_used", "")).split(";")[0]
    if cases:
        how += f"; {cases}"
    if ours is None:
        reason = info.get("skipped", "the fit file has no entry for this law")
        return [row("parameter", title, e_n, f"not fitted: {reason}", how,
                    paper=", ".join(f"{k} = {v:g}" for k, v in paper.items()))]
    errors = next((v for k, v in ((fit.data.get("uncertainty") or {}).get(law) or {}).items()
                   if k != "I_star" and float(k) == float(e_n)), {})
    poor = set(info.get("poorly_determined", []))
    rows = []
    for key in entry.parameters:
        if key in NOT_FITTED_KEYS or key not in ours:
            continue
        value, sigma = float(ours[key]), float(errors.get(key, 0.0))
        loose = key in poor or sigma >= abs(value) > 0
        note = " (not determined: 1-sigma >= |value|)" if loose else ""
        name = f"{law}.{key}" + (f" [{source}]" if source else "")
        if key not in paper:
            rows.append(row("parameter", name, e_n, "no paper value" + note, how, value, sigma))
            continue
        z, verdict = parameter_verdict(value, sigma, paper[key])
        if loose:  # any value lies within such a sigma: no agreement to claim
            away = "no 1-sigma" if z is None else f"{z:.2g} sigma from the paper"
            verdict = f"not determined: 1-sigma >= |value| ({away})"
        rows.append(row("parameter", name, e_n, verdict, how, value, sigma, paper[key],
                        "1-sigma of our fit", z))
    return rows


def source_fits(fit: FitFile) -> dict[str, FitFile]:
    """The fits of each source alone that a fit to several keeps (``by_source:``), each as a
    fit file of its own."""
    return {source: FitFile(fit.path, {**entry, "fit_info": {**entry.get("fit_info", {}),
                                                              "e_n": fit.e_n}})
            for source, entry in (fit.data.get("by_source") or {}).items()}


def parameter_rows(fits: list[FitFile]) -> list[dict[str, str]]:
    """Every law's parameters for every e_n of the fits and of the paper's tables."""
    by_e_n = {f"{float(f.e_n):g}": f for f in fits}
    rows = []
    for e_n in sorted(set(by_e_n) | set(_paper_e_ns()), key=float):
        for law in LAWS:
            if _paper_law(law, e_n) or e_n in by_e_n:
                rows.extend(law_rows(law, e_n, by_e_n.get(e_n)))
                if e_n in by_e_n:
                    for source, alone in source_fits(by_e_n[e_n]).items():
                        rows.extend(law_rows(law, e_n, alone, source))
    return rows


def comparison_table(fits: list[FitFile], steady: pd.DataFrame) -> pd.DataFrame:
    """The whole table: parameter rows, then the reported numbers."""
    rows = parameter_rows(fits) + reported_rows(steady, fits)
    return pd.DataFrame(rows, columns=list(COLUMNS))


def cell_text(value: object) -> str:
    """A table cell as a reader takes it in: numbers to 4 significant digits (scientific
    notation beyond 1e5 or below 1e-4, as ``%.4g`` does), text as it is."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        return str(value)
    return f"{float(value):.4g}"


#: the columns of a word or a number each, never broken across lines on the HTML page
SHORT_COLUMNS = ("kind", "e_n", "ours", "ours_sigma", "diff_sigma")


def table_html(frame: pd.DataFrame, source: str) -> str:
    """The comparison table as one HTML page for the workflow report (verdicts coloured)."""
    def css(verdict: str) -> str:
        if verdict.startswith("agrees"):
            return "ok"
        return "bad" if verdict.startswith("off") else "na"

    head = "".join(f"<th>{html.escape(c)}</th>" for c in COLUMNS)
    body = "".join(
        f"<tr class=\"{css(str(r['verdict']))}\">"
        + "".join(f"<td class=\"{c}\">{html.escape(cell_text(r[c]))}</td>" for c in COLUMNS)
        + "</tr>\n"
        for _, r in frame.iterrows())
    counts = frame["verdict"].map(css).value_counts()
    summary = (f"{counts.get('ok', 0)} agree, {counts.get('bad', 0)} off, "
               f"{counts.get('na', 0)} not fitted / not measured / no paper value")
    short = ",".join(f"td.{c}" for c in SHORT_COLUMNS)
    style = ("body{font-family:sans-serif;font-size:13px;margin:1em}table{border-collapse:"
             "collapse}th,td{border:1px solid #bbb;padding:2px 6px;text-align:left;"
             f"max-width:24em;overflow-wrap:break-word}}th,{short}{{white-space:nowrap}}"
             "td.how_measured{overflow-wrap:anywhere;min-width:14em}th{"
             "background:#eee}tr.ok td{background:#eef8ee}tr.bad td{background:#fbeaea}"
             "tr.na td{color:#777}")
    return (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Comparison with the "
            f"paper</title><style>{style}</style></head>\n<body><h2>Comparison with the paper"
            f"</h2>\n<p>{html.escape(summary)}; source: <code>{html.escape(source)}</code></p>\n"
            f"<table><tr>{head}</tr>\n{body}</table></body></html>\n")
