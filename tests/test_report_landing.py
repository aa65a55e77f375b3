"""The report's first view: the front page (reproduce/front_page.py, ``python -m reproduce
front-page``) from summary.csv and comparison.csv, and the description that embeds it with the
style that puts the rule graph below it (workflow/report/workflow.rst); last, the tiny
workflow's report, made by the plain `snakemake --report`, opened in Chromium."""

from __future__ import annotations

import csv
import html
import re
import warnings
from pathlib import Path
from types import SimpleNamespace

import pandas as pd
import pytest
from tiers import slow
from workflow_helpers import chromium_and_report

from analysis.fit_files import FitFile
from chuteflow.paper import paper_values
from reproduce.__main__ import main
from reproduce.against_paper import law_rows
from reproduce.against_paper_rows import COLUMNS
from reproduce.front_page import law_counts, law_of, law_verdicts, reported_counts
from reproduce.summary_table import COLUMNS as SUMMARY_COLUMNS

REPO = Path(__file__).resolve().parents[1]


def _case(e_n, theta, flow, **values):
    row = dict.fromkeys(SUMMARY_COLUMNS, "")
    row.update(e_n=e_n, theta_deg=theta, flow=flow, t_steady=100.0, v_avg=5.0, h_max=26.0,
               v_slip=0.1, slip_fit="not determined", phi_bulk=0.78, bulk_defined=1,
               errors_determined=0, slip_fit_ok=0, com_y_verdict="dominant peak",
               h_bulk_verdict="dominant peak", ke_verdict="no dominant peak")
    row.update(values)
    return row


SUMMARY = [
    _case(0.5, 28.0, "steady", v_avg=123456.7, v_avg_err=0.00001234567, I_bulk=0.3,
          I_bulk_err=0.01, mu_bulk=0.4, mu_bulk_err=0.005, errors_determined=1,
          note="no trend beyond its error from t = 120"),
    _case(0.5, 20.0, "at rest", v_avg=0.0, phi_bulk=0.81, note="at rest from t = 40"),
    _case(0.1, 32.0, "not steady", v_avg=21.44353549206762, I_bulk=0.3917884227846143,
          note="still drifts: ke changes +57.2% +- 0.8% over t >= 150 (z = 76.09, threshold "
               "2.50); too short: ke holds n_eff = 5.9 < 20; slip fit not determined: t_s"),
]


def _parameter(quantity, verdict, e_n=0.5, ours="0.3", sigma="0.01", paper="0.3"):
    return {"kind": "parameter", "quantity": quantity, "e_n": e_n, "ours": ours,
            "ours_sigma": sigma, "paper": paper, "tolerance": "1-sigma of our fit",
            "diff_sigma": "", "verdict": verdict, "how_measured": "fit.yaml"}


def _reported(quantity, verdict):
    return {**dict.fromkeys(COLUMNS, ""), "kind": "reported", "quantity": quantity,
            "e_n": 0.5, "verdict": verdict}


COMPARISON = [
    *(_parameter(f"mk.{k}", v) for k, v in (
        ("mu_s", "agrees within 1 sigma"), ("c1", "agrees within 2 sigma"),
        ("c2", "agrees within 1 sigma"), ("I0", "agrees within 1 sigma"))),
    _parameter("jfp.mu_s", "off by -28 % (5.8 sigma)"),
    _parameter("jfp.mu_m", "agrees within 2 sigma"),
    _parameter("jfp.I0", "agrees within 1 sigma"),
    _parameter("dilatancy.phi_max", "agrees within 1 sigma"),
    _parameter("dilatancy.a", "agrees within 1 sigma"),
    _parameter("dilatancy.alpha", "not determined: 1-sigma >= |value| (0.41 sigma from the "
               "paper)"),
    _parameter("linear.tan_theta_r", "no paper value", paper=""),
    _parameter("linear.b", "no paper value", paper=""),
    _parameter("N1/P = f(I) (Table IV)", "not fitted: fitted N1 law {'A': -1.37, 'B': 1.36} "
               "is outside its domain: N1 law needs A > 0", ours="", sigma=""),
    *(_parameter(f"mk.{k} [rheometer]", "agrees within 1 sigma")
      for k in ("mu_s", "c1", "c2", "I0")),
    _parameter("MK mu(I) (Table II) [chute_window]", "not fitted: MK fit needs more than 4 "
               "points (angles), got 4", ours="", sigma=""),
    _parameter("mk.mu_s", "agrees within 1 sigma", e_n=0.1),
    _reported("a", "5 of 5 cases not steady; agrees within 20% (the paper's ~)"),
    _reported("b", "not steady (still drifts: x; too short: y); off by -71 %"),
    _reported("c", "agrees: the paper's grid angle above 34.3 deg is 36"),
    _reported("d", "not measured: no case at 42 deg"),
]


def _write(path: Path, rows: list[dict], columns) -> Path:
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(columns))
        writer.writeheader()
        writer.writerows(rows)
    return path


def _comparison_frame(rows=COMPARISON) -> pd.DataFrame:
    return pd.DataFrame(rows, columns=list(COLUMNS))


def _text(cell: str) -> str:
    return html.unescape(re.sub(r"<[^>]+>", "", cell)).strip()


def _tables(page: str) -> list[list[list[str]]]:
    return [[[_text(c) for c in re.findall(r"<t[dh][^>]*>(.*?)</t[dh]>", row, re.S)]
             for row in re.findall(r"<tr[^>]*>(.*?)</tr>", table, re.S)]
            for table in re.findall(r"<table>(.*?)</table>", page, re.S)]


@pytest.fixture
def front_page(tmp_path) -> str:
    summary = _write(tmp_path / "summary.csv", SUMMARY, SUMMARY_COLUMNS)
    table = _write(tmp_path / "comparison.csv", COMPARISON, COLUMNS)
    out = tmp_path / "report" / "front_page.html"
    assert main(["front-page", "--summary", str(summary), "--comparison", str(table),
                 "--out", str(out)]) == 0
    return out.read_text()


def test_front_page_heads_with_the_verdicts_the_cases_and_the_law_counts(front_page):
    page = front_page
    assert page.isascii() and page.rstrip().endswith("</html>")  # a whole page, as the report
    headline = _text(re.search(r'<p class="headline">(.*?)</p>', page, re.S).group(1))
    assert headline == ("1 of 3 DEM cases steady (1 not steady, 1 at rest) · 4 of 6 "
                        "rheology laws determined, 2 agreeing with the paper (1 off, 1 without "
                        "a paper value).")
    cases, laws = _tables(page)
    assert cases[0][:4] == ["e_n", "θ (deg)", "flow", "v_avg"]
    # sorted by e_n, then angle; 4 significant digits, scientific when large or small
    assert [row[:5] for row in cases[1:]] == [
        ["0.1", "32", "not steady", "21.44", "26"],
        ["0.5", "20", "at rest", "0", "26"],
        ["0.5", "28", "steady", "1.235e+05 ± 1.235e-05", "26"]]
    assert cases[1][5] == "0.3918" and cases[3][5] == "0.3 ± 0.01"
    # why: the steady test's first reason, its parentheses left to the hover text
    assert cases[1][-1] == "still drifts: ke changes +57.2% +- 0.8% over t >= 150"
    assert 'title="still drifts: ke changes +57.2% +- 0.8% over t &gt;= 150 (z = 76.09' in page
    assert laws[0] == ["law", "e_n = 0.1", "e_n = 0.5"]
    by_law = {row[0]: row[1:] for row in laws[1:]}
    assert by_law["MK mu(I) (Table II)"] == ["agrees 1 of 1 within 1 sigma",
                                             "agrees 4 of 4 within 2 sigma"]
    assert by_law["JFP mu(I) (Table I)"] == [
        "", "off mu_s -28 % (5.8 sigma) (2 of 3 within 2 sigma)"]
    assert by_law["dilatancy phi(I) = phi_max - a I^alpha (Table III)"][1] == (
        "not determined alpha: 1-sigma >= |value|")
    assert by_law["N1/P = f(I) (Table IV)"][1] == (
        "not fitted fitted N1 law is outside its domain: N1 law needs A > 0")
    assert by_law["linear mu(I) = tan(theta_r) + b I (Fig. 3a)"][1] == (
        "no paper value 2 parameters determined")
    # the fits of one source alone, the paper's stated numbers, and where the rows are
    assert ("Fits of one source alone (chute_window, rheometer): 1 of 2 determined, 1 "
            "agreeing with the paper") in _text(page)
    assert ("4 numbers the paper's text states: 2 agree, 1 off, 1 not measured; 2 of the 3 "
            "measured come from flows that are not steady.") in _text(page)
    assert "comparison.csv" in page and "figNN_*.png" in page


def test_a_law_is_determined_when_every_parameter_is_and_agrees_when_every_one_does():
    verdicts = law_verdicts(_comparison_frame())
    combined = {(v.law, v.e_n): v.status for v in verdicts if not v.source}
    assert combined == {("mk", "0.1"): "agrees", ("linear", "0.5"): "no paper value",
                        ("jfp", "0.5"): "off", ("mk", "0.5"): "agrees",
                        ("dilatancy", "0.5"): "not determined",
                        ("normal_stress_difference", "0.5"): "not fitted"}
    assert law_counts([v for v in verdicts if not v.source]) == {
        "laws": 6, "fitted": 5, "determined": 4, "agrees": 2, "off": 1, "no paper value": 1,
        "not determined": 1, "not fitted": 1}
    alone = {(v.law, v.source): v.status for v in verdicts if v.source}
    assert alone == {("mk", "rheometer"): "agrees", ("mk", "chute_window"): "not fitted"}
    assert law_of("mk.mu_s [chute_window]") == ("mk", "chute_window", "mu_s")
    assert law_of("JFP mu(I) (Table I)") == ("jfp", "", None)
    with pytest.raises(ValueError, match="'viscosity.eta' names no law"):
        law_of("viscosity.eta")


def test_a_stated_number_counts_by_its_verdicts_last_clause():
    assert reported_counts(_comparison_frame()) == {
        "rows": 4, "agrees": 2, "off": 1, "not measured": 1, "other": 0, "unsteady": 2}


def test_the_verdict_words_are_those_the_comparison_table_writes():
    """The front page reads comparison.csv's words: rows made by reproduce.against_paper
    itself get the status their numbers call for."""
    paper = paper_values()["rheology"]
    mk = {k: float(v) for k, v in paper["mk"]["0.5"].items()}
    jfp = {k: float(v) for k, v in paper["jfp"]["0.5"].items()}
    dil = {k: float(v) for k, v in paper["dilatancy"]["0.5"].items()}
    fit = FitFile("fit.yaml", {
        "rheology": {"mk": {"0.5": mk}, "jfp": {"0.5": {**jfp, "mu_s": jfp["mu_s"] + 0.1}},
                     "dilatancy": {"0.5": dil}},
        "uncertainty": {"mk": {"0.5": dict.fromkeys(mk, 0.01)},
                        "jfp": {"0.5": dict.fromkeys(jfp, 0.01)},
                        "dilatancy": {"0.5": {**dict.fromkeys(dil, 0.01), "alpha": 5.0}}},
        "fit_info": {"e_n": "0.5", "linear": {"skipped": "fit needs more than 2 points"}}})
    rows = [r for law in ("mk", "jfp", "dilatancy", "linear") for r in law_rows(law, "0.5", fit)]
    status = {v.law: v.status for v in law_verdicts(_comparison_frame(rows))}
    assert status == {"mk": "agrees", "jfp": "off", "dilatancy": "not determined",
                      "linear": "not fitted"}


def test_a_table_naming_no_law_is_refused_by_name_and_nothing_is_written(tmp_path, capsys):
    summary = _write(tmp_path / "summary.csv", SUMMARY, SUMMARY_COLUMNS)
    table = _write(tmp_path / "comparison.csv", [_parameter("viscosity.eta", "agrees")],
                   COLUMNS)
    out = tmp_path / "front_page.html"
    assert main(["front-page", "--summary", str(summary), "--comparison", str(table),
                 "--out", str(out)]) == 2
    assert "viscosity.eta" in capsys.readouterr().err and not out.exists()
    bad = _write(tmp_path / "bad.csv", [{"e_n": 0.5}], ["e_n"])
    assert main(["front-page", "--summary", str(bad), "--comparison", str(table),
                 "--out", str(out)]) == 2
    assert not out.exists()


def _description(categories: list[str], files: list) -> str:
    """workflow/report/workflow.rst as Snakemake renders the report's description: Jinja
    (``categories``, ``files``, ``snakemake.config``), then docutils to HTML; the link targets
    of the categories as Snakemake appends them."""
    from docutils.core import publish_parts
    from jinja2 import Environment
    from snakemake.report import Category

    links = "\n\n" + "\n".join(
        f".. _{name}: javascript:app.showCategory('{name.replace(' ', '%20')}')"
        for name in categories) + "\n"
    text = (REPO / "workflow" / "report" / "workflow.rst").read_text() + links
    rendered = Environment(trim_blocks=True, lstrip_blocks=True).from_string(text).render(
        snakemake=SimpleNamespace(config={}), categories={Category(n): {} for n in categories},
        files=files)
    with warnings.catch_warnings():  # Snakemake's call, which newer docutils warns about
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        return publish_parts(rendered, writer_name="html")["html_body"]


def test_the_report_description_opens_on_the_front_page_then_points_to_the_categories(
        front_page, tmp_path):
    record = SimpleNamespace(path=tmp_path / "report" / "front_page.html",
                             job=SimpleNamespace(rule=SimpleNamespace(name="report_front_page")))
    other = SimpleNamespace(path=tmp_path / "x.html",
                            job=SimpleNamespace(rule=SimpleNamespace(name="report_config")))
    page = _description(["Abstract", "Paper figures", "Comparison with the paper"],
                        [other, record])
    assert "System Message" not in page  # every link resolves
    first = page.index("This run at a glance")
    assert first < page.index("Where to read on") < page.index("Unsteady granular chute")
    assert "javascript:app.showCategory('Paper%20figures')" in page
    assert "javascript:app.showCategory('Comparison%20with%20the%20paper')" in page
    assert "Rheology fits" not in page.split("Unsteady granular chute")[0]  # not in this report
    # a report made before the front page exists: the description alone
    bare = _description(["Configuration"], [other])
    assert "System Message" not in bare and "This run at a glance" not in bare
    assert "Where to read on" not in bare and "Unsteady granular chute" in bare


def _smk_value(name: str) -> str:
    text = (REPO / "workflow" / "rules" / "report_common.smk").read_text()
    return re.search(rf'^{name} = "([^"]+)"', text, re.M).group(1)


def test_the_front_page_comes_first_in_the_menu_and_the_rule_graph_goes_below():
    first = _smk_value("FRONT_PAGE_CATEGORY")
    rules = "\n".join(p.read_text() for p in (REPO / "workflow" / "rules").glob("*.smk"))
    assert "category=FRONT_PAGE_CATEGORY" in rules
    others = set(re.findall(r'category="([^"]+)"', rules))
    assert others and all(first.casefold() < name.casefold() for name in others)
    # the style travels in the description: no stylesheet option for the report's command
    page = _description(["Configuration"], [])
    style = re.search(r"<style>(.*?)</style>", page, re.S).group(1)
    assert "div.flex:has(> #rulegraph)" in style and "flex-direction: column" in style
    assert "align-items: flex-start" in style


#: where the first view puts the front page and the rule graph, once the graph is drawn
PLACES = """(async () => {
  const t0 = Date.now();
  while (document.querySelector("#rulegraph svg, #rulegraph canvas") === null) {
    if (Date.now() - t0 > 30000) return {error: "no rule graph drawn in 30 s"};
    await new Promise(r => setTimeout(r, 100));
  }
  const front = document.querySelector(".chuteflow-front");
  const graph = document.querySelector("#rulegraph").getBoundingClientRect();
  const box = front && front.getBoundingClientRect();
  return {front: box && {top: box.top, bottom: box.bottom, width: box.width},
          graph_top: graph.top, text: front ? front.innerText : "",
          abstract: Object.keys(categories).sort((a, b) => a.localeCompare(b))[0]};
})()"""


@slow
@pytest.mark.timeout(900)
def test_the_tiny_report_opens_on_the_front_page_above_the_rule_graph(tiny_workflow, tmp_path):
    check, chromium, work = chromium_and_report(tiny_workflow, tmp_path)
    browser = check.Browser(chromium, 1400, 900)
    try:
        browser.open(work / "report.html")
        places = browser.evaluate(PLACES)
        browser.screenshot(tmp_path / "first_view.png")
    finally:
        browser.close()
    assert "error" not in places, places
    front = places["front"]
    assert front is not None and front["top"] < 100 and front["width"] > 800
    assert front["bottom"] < places["graph_top"]  # the answers first, the rule graph below
    assert "of 5 DEM cases steady" in places["text"]
    assert "rheology laws determined" in places["text"]
    assert places["abstract"] == _smk_value("FRONT_PAGE_CATEGORY")
