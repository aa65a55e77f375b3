"""<results>/report/front_page.html: the run's answers on one page, the first thing the
workflow report shows (workflow/report/workflow.rst embeds it above the rule graph).

From the two tables every verdict of the run is in:

* ``summary.csv`` (:mod:`reproduce.summary_table`): each DEM case (e_n, angle), its flow
  verdict (``steady`` / ``not steady`` / ``at rest``), its headline numbers and why;
* ``comparison.csv`` (:mod:`reproduce.against_paper`): each law's parameters against the
  paper's Tables I-IV, which :func:`law_verdicts` sums up per law and e_n
  (:data:`STATUSES`), and the numbers the paper's text states (:func:`reported_counts`).

Numbers are shown as the comparison page shows them (:func:`reproduce.against_paper.cell_text`:
4 significant digits, scientific notation when large or small). The page is ASCII (other
characters as HTML entities) and its style applies inside its own ``<div>`` only, so it reads
the same on its own and embedded in the report's description.
"""

from __future__ import annotations

import html
import math
import re
from collections import Counter
from dataclasses import dataclass
from pathlib import PurePosixPath

import pandas as pd

from continuum.laws import LAWS

from .against_paper import cell_text

#: a law's verdict over all its parameters, best first
STATUSES = ("agrees", "off", "no paper value", "not determined", "not fitted")
#: the statuses of a law whose every parameter is determined (1-sigma < |value|)
DETERMINED = ("agrees", "off", "no paper value")
#: the page's own class: its style applies inside it only
PAGE_CLASS = "chuteflow-front"

_SOURCE = re.compile(r"^(?P<name>.*?)(?: \[(?P<source>[^\[\]]+)\])?$")
_BY = re.compile(r"^off by (?P<how>.+)$")


@dataclass(frozen=True)
class LawVerdict:
    """One law at one e_n: ``source`` '' for the fit to every source, else the source alone."""

    law: str
    e_n: str
    source: str
    status: str
    detail: str


def _clauses(text: str) -> list[str]:
    """``text`` split at its top-level '; ' (not inside parentheses)."""
    parts, depth, start = [], 0, 0
    for k, char in enumerate(text):
        depth += {"(": 1, ")": -1}.get(char, 0)
        if depth == 0 and text.startswith("; ", k):
            parts.append(text[start:k])
            start = k + 2
    return [*parts, text[start:]]


def _brief(text: str) -> str:
    """``text`` without its parentheses and mappings: the gist of a reason."""
    while True:
        shorter = re.sub(r"\s*(\([^()]*\)|\{[^{}]*\})", "", text)
        if shorter == text:
            return " ".join(text.split())
        text = shorter


def law_of(quantity: str) -> tuple[str, str, str | None]:
    """(law, source, parameter) of a parameter row's quantity: ``mk.mu_s``, ``mk.mu_s
    [rheometer]`` or a law's title (a row of a law not fitted: parameter None)."""
    match = _SOURCE.match(quantity.strip())
    name, source = match["name"], match["source"] or ""
    titles = {law.title: key for key, law in LAWS.items()}
    if name in titles:
        return titles[name], source, None
    law, _, key = name.partition(".")
    if law in LAWS and key:
        return law, source, key
    raise ValueError(f"comparison table: quantity {quantity!r} names no law of continuum.laws "
                     f"({', '.join(LAWS)})")


def _e_n(value: object) -> str:
    return f"{float(value):g}"


def _one_law(law: str, e_n: str, source: str, rows: list[tuple[str | None, str]]
             ) -> LawVerdict:
    """The verdict of one law from its rows' (parameter, verdict)."""
    def verdict(status: str, detail: str) -> LawVerdict:
        return LawVerdict(law, e_n, source, status, detail)

    for key, text in rows:
        if key is None:  # the law's one row: not fitted, or no fit file of this e_n
            reason = text.split(": ", 1)[1] if ": " in text else text
            return verdict("not fitted", _brief(reason))
    loose = [key for key, text in rows if "not determined" in text]
    if loose:
        return verdict("not determined", f"{', '.join(loose)}: 1-sigma >= |value|")
    compared = [(key, text) for key, text in rows if text.startswith(("agrees", "off"))]
    if not compared:
        return verdict("no paper value", f"{len(rows)} parameters determined")
    off = [(key, _BY.match(text)) for key, text in compared if text.startswith("off")]
    if off:
        return verdict("off", ", ".join(f"{key} {m['how'] if m else 'off'}" for key, m in off)
                       + f" ({len(compared) - len(off)} of {len(compared)} within 2 sigma)")
    widest = "2" if any("2 sigma" in text for _, text in compared) else "1"
    return verdict("agrees", f"{len(compared)} of {len(compared)} within {widest} sigma")


def law_verdicts(comparison: pd.DataFrame) -> list[LawVerdict]:
    """Per law, e_n and source (the parameter rows of ``comparison``, a comparison.csv): the
    law's status (:data:`STATUSES`) and why. A law is determined when every parameter's
    1-sigma is below its value, and agrees with the paper when every parameter the paper
    gives lies within 2 sigma of ours."""
    grouped: dict[tuple[str, str, str], list[tuple[str | None, str]]] = {}
    for _, row in comparison[comparison["kind"] == "parameter"].iterrows():
        law, source, key = law_of(str(row["quantity"]))
        grouped.setdefault((law, _e_n(row["e_n"]), source), []).append(
            (key, str(row["verdict"])))
    order = list(LAWS)
    return [_one_law(law, e_n, source, rows) for (law, e_n, source), rows in sorted(
        grouped.items(), key=lambda item: (item[0][2], float(item[0][1]),
                                           order.index(item[0][0])))]


def law_counts(verdicts: list[LawVerdict]) -> dict[str, int]:
    """``laws``, ``fitted``, ``determined`` and each status, over ``verdicts``."""
    status = Counter(v.status for v in verdicts)
    return {"laws": len(verdicts), "fitted": len(verdicts) - status["not fitted"],
            "determined": sum(status[s] for s in DETERMINED),
            **{s: status[s] for s in STATUSES}}


def reported_counts(comparison: pd.DataFrame) -> dict[str, int]:
    """The reported rows (numbers the paper's text states) by their verdict's last clause:
    ``agrees``, ``off``, ``not measured``, ``other``; ``unsteady``: measured ones taken
    from flows that are not steady."""
    counts = dict.fromkeys(("rows", "agrees", "off", "not measured", "other", "unsteady"), 0)
    for text in comparison.loc[comparison["kind"] == "reported", "verdict"].astype(str):
        counts["rows"] += 1
        last = _clauses(text)[-1]
        kind = next((k for k in ("agrees", "off", "not measured") if last.startswith(k)),
                    "other")
        counts[kind] += 1
        if kind in ("agrees", "off") and "not steady" in text:
            counts["unsteady"] += 1
    return counts


def _number(value: object) -> str:
    """A cell's number as the comparison page writes it; empty or NaN -> ''."""
    if value is None or value == "" or (isinstance(value, float) and math.isnan(value)):
        return ""
    return cell_text(float(value))


def case_rows(summary: pd.DataFrame) -> list[dict[str, str]]:
    """One row per case of ``summary`` (a summary.csv): the cells the page shows, text."""
    def with_error(case: pd.Series, column: str) -> str:
        value, error = _number(case[column]), _number(case.get(f"{column}_err"))
        return f"{value} \u00b1 {error}" if value and error else value

    rows = []
    for _, case in summary.sort_values(["e_n", "theta_deg"]).iterrows():
        note = "" if pd.isna(case["note"]) else str(case["note"])
        rows.append({
            "e_n": _e_n(case["e_n"]), "theta_deg": _e_n(case["theta_deg"]),
            "flow": str(case["flow"]), "v_avg": with_error(case, "v_avg"),
            "h_max": _number(case["h_max"]), "I_bulk": with_error(case, "I_bulk"),
            "mu_bulk": with_error(case, "mu_bulk"), "phi_bulk": with_error(case, "phi_bulk"),
            "slip_fit": str(case["slip_fit"]),
            "why": _brief(_clauses(note)[0]) if note else "", "note": note})
    return rows


#: (case_rows key, column heading) of the cases' table
CASE_COLUMNS = (("e_n", "e_n"), ("theta_deg", "&theta; (deg)"), ("flow", "flow"),
                ("v_avg", "v_avg"), ("h_max", "h_max"), ("I_bulk", "I bulk"),
                ("mu_bulk", "&mu; bulk"), ("phi_bulk", "&phi; bulk"),
                ("slip_fit", "slip fit"), ("why", "why (steady test; hover: all)"))

_STYLE = (
    f".{PAGE_CLASS}{{font-family:sans-serif;font-size:13px;line-height:1.35;color:#222}}"
    f".{PAGE_CLASS} h2{{font-size:20px;font-weight:bold;margin:0 0 6px}}"
    f".{PAGE_CLASS} h3{{font-size:15px;font-weight:bold;margin:14px 0 4px}}"
    f".{PAGE_CLASS} p{{margin:4px 0}}"
    f".{PAGE_CLASS} .headline{{font-size:15px;margin:6px 0 10px}}"
    f".{PAGE_CLASS} table{{border-collapse:collapse;margin:4px 0}}"
    f".{PAGE_CLASS} th,.{PAGE_CLASS} td{{border:1px solid #bbb;padding:2px 6px;"
    "text-align:left;vertical-align:top}"
    f".{PAGE_CLASS} th{{background:#eee}}"
    f".{PAGE_CLASS} td.num{{text-align:right;white-space:nowrap}}"
    f".{PAGE_CLASS} .steady,.{PAGE_CLASS} .agrees{{background:#e3f4e3}}"
    f".{PAGE_CLASS} .not-steady,.{PAGE_CLASS} .off{{background:#fbe6e6}}"
    f".{PAGE_CLASS} .at-rest,.{PAGE_CLASS} .no-paper-value{{background:#eef0f6}}"
    f".{PAGE_CLASS} .not-determined,.{PAGE_CLASS} .not-fitted{{background:#fff4d6}}"
    f".{PAGE_CLASS} .detail{{color:#555;font-size:12px}}"
    f".{PAGE_CLASS} code{{font-size:12px}}")


def _css(word: str) -> str:
    return word.replace(" ", "-")


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def _cases_html(rows: list[dict[str, str]]) -> str:
    head = "".join(f"<th>{title}</th>" for _, title in CASE_COLUMNS)
    body = []
    for row in rows:
        cells = []
        for key, _ in CASE_COLUMNS:
            text = html.escape(row[key])
            if key == "flow":
                cells.append(f'<td class="{_css(row[key])}"><b>{text}</b></td>')
            elif key == "why":
                cells.append(f'<td class="detail" title="{html.escape(row["note"])}">'
                             f"{text}</td>")
            elif key in ("e_n", "theta_deg", "slip_fit"):
                cells.append(f"<td>{text}</td>")
            else:
                cells.append(f'<td class="num">{text}</td>')
        body.append(f"<tr>{''.join(cells)}</tr>")
    return f"<table><tr>{head}</tr>\n" + "\n".join(body) + "</table>"


def _laws_html(verdicts: list[LawVerdict]) -> str:
    e_ns = sorted({v.e_n for v in verdicts}, key=float)
    by = {(v.law, v.e_n): v for v in verdicts}
    head = "<th>law</th>" + "".join(f"<th>e_n = {e}</th>" for e in e_ns)
    body = []
    for law in (k for k in LAWS if any((k, e) in by for e in e_ns)):
        cells = [f"<td>{html.escape(LAWS[law].title)}</td>"]
        for e_n in e_ns:
            v = by.get((law, e_n))
            cells.append("<td></td>" if v is None else
                         f'<td class="{_css(v.status)}"><b>{html.escape(v.status)}</b> '
                         f'<span class="detail">{html.escape(v.detail)}</span></td>')
        body.append(f"<tr>{''.join(cells)}</tr>")
    return f"<table><tr>{head}</tr>\n" + "\n".join(body) + "</table>"


def front_page_html(summary: pd.DataFrame, comparison: pd.DataFrame,
                    summary_source: str = "summary.csv",
                    comparison_source: str = "comparison.csv") -> str:
    """The page: a headline (cases steady, laws determined and agreeing), the cases with
    their verdicts, the laws per e_n, the paper's stated numbers, and where to read on."""
    rows = case_rows(summary)
    flows = Counter(r["flow"] for r in rows)
    verdicts = law_verdicts(comparison)
    combined = [v for v in verdicts if not v.source]
    alone = [v for v in verdicts if v.source]
    laws, reported = law_counts(combined), reported_counts(comparison)
    e_ns = Counter(r["e_n"] for r in rows)
    per_e_n = ", ".join(f"{n} at e_n {e}"
                        for e, n in sorted(e_ns.items(), key=lambda item: float(item[0])))
    headline = (
        f"<b>{flows['steady']} of {len(rows)}</b> DEM cases steady"
        f" ({flows['not steady']} not steady, {flows['at rest']} at rest)"
        f" &middot; <b>{laws['determined']} of {laws['laws']}</b> rheology laws determined,"
        f" <b>{laws['agrees']}</b> agreeing with the paper"
        f" ({laws['off']} off, {laws['no paper value']} without a paper value)")
    sources = sorted({v.source for v in alone})
    alone_counts = law_counts(alone)
    alone_text = (
        f"<p>Fits of one source alone ({html.escape(', '.join(sources))}):"
        f" {alone_counts['determined']} of {alone_counts['laws']} determined,"
        f" {alone_counts['agrees']} agreeing with the paper; each parameter in the comparison"
        " table.</p>" if alone else "")
    other = f", {reported['other']} other" if reported["other"] else ""
    measured = reported["agrees"] + reported["off"]
    unsteady = (f"; {reported['unsteady']} of the {measured} measured come from flows that"
                " are not steady" if reported["unsteady"] else "")
    reported_text = (
        f"<p>{_plural(reported['rows'], 'number')} the paper's text states:"
        f" <b>{reported['agrees']}</b> agree, <b>{reported['off']}</b> off,"
        f" {reported['not measured']} not measured{other}{unsteady}.</p>")
    figures = str(PurePosixPath(comparison_source).parent / "figNN_*.png")
    note = ("" if flows["not steady"] == 0 else
            "<p class=\"detail\">A flow that is not steady shows its last window's values:"
            " read its verdict first.</p>")
    body = (
        f'<div class="{PAGE_CLASS} not-prose">\n'
        "<h2>This run at a glance</h2>\n"
        f'<p class="headline">{headline}.</p>\n'
        f"<h3>DEM cases: {_plural(len(rows), 'case')} ({per_e_n})</h3>\n"
        f"{_cases_html(rows)}\n{note}\n"
        "<h3>Rheology laws: the fit to every source, per e_n, against the paper's"
        " Tables I-IV</h3>\n"
        f"{_laws_html(combined)}\n"
        "<p class=\"detail\">determined: every parameter's 1-sigma below its value; agrees:"
        " every parameter the paper gives within 2 sigma of ours.</p>\n"
        f"{alone_text}\n<h3>The paper's text</h3>\n{reported_text}\n"
        f"<p class=\"detail\">From <code>{html.escape(summary_source)}</code> and"
        f" <code>{html.escape(comparison_source)}</code> (every parameter and stated number"
        f" beside the paper's); the paper's figures: <code>{html.escape(figures)}</code>.</p>"
        "\n</div>")
    page = (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>This run at a glance"
            f"</title><style>{_STYLE}</style></head>\n<body>\n{body}\n</body></html>\n")
    return page.encode("ascii", "xmlcharrefreplace").decode("ascii")
