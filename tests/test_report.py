"""The HTML report: its tables (analysis.report_tables), and the real report of the tiny
workflow opened in headless Chromium (workflow/scripts/check_report.py)."""

from __future__ import annotations

import html
import json
import re
import struct
import sys
from pathlib import Path

import pytest
import yaml
from workflow_helpers import TINY, chromium_and_report

from analysis.report_tables import ReportInputError, config_html, fit_table_html, main

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "workflow" / "lib"))

import paper_figures  # noqa: E402  (workflow/lib: the workflow's table of the paper's figures)

FIT = {
    "rheology": {"jfp": {"0.5": {"mu_s": 0.25, "mu_m": 0.7, "I0": 0.3}}},
    "uncertainty": {"jfp": {"0.5": {"mu_s": 0.01, "mu_m": 0.9, "I0": 0.02}}},
    "fit_info": {
        "e_n": "0.5", "angles_deg": [20.0, 24.0, 28.0, 32.0], "cases_used": "steady cases",
        "jfp": {"n_points": 4, "rms_residual": 0.003, "poorly_determined": ["mu_m"]},
        "mk": {"skipped": "MK fit needs more than 4 points (angles), got 4"},
    },
}


def _cells(page: str) -> list[list[str]]:
    return [re.findall(r"<t[dh][^>]*>(.*?)</t[dh]>", row)
            for row in re.findall(r"<tr[^>]*>(.*?)</tr>", page)]


def test_fit_table_puts_each_parameter_beside_the_papers():
    page = fit_table_html(FIT, "fit.yaml")
    rows = {row[0]: row[1:] for row in _cells(page) if row[0] != "parameter"}
    # fitted value, 1 sigma, paper (Table I for e_n = 0.5: mu_s 0.23, mu_m 0.69, I0 0.20)
    assert rows == {"mu_s": ["0.25", "0.01", "0.23"], "mu_m": ["0.7", "0.9", "0.69"],
                    "I0": ["0.3", "0.02", "0.2"]}
    assert '<tr class="poor"><td>mu_m' in page
    assert "not fitted: MK fit needs more than 4 points (angles), got 4" in page
    assert page.count("not fitted: ") == 4  # linear, mk, dilatancy, N1 (no entry)
    assert "not fitted: the fit file has no entry for this law" in page
    assert "angles: 20, 24, 28, 32 deg" in page


def test_fit_table_escapes_text_and_refuses_a_file_without_fit_info(tmp_path):
    fit = json.loads(json.dumps(FIT))
    fit["fit_info"]["mk"]["skipped"] = "a < b & c"
    assert "a &lt; b &amp; c" in fit_table_html(fit)
    with pytest.raises(ReportInputError, match="bad.yaml: no fit_info.e_n"):
        fit_table_html({"rheology": {}}, "bad.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("rheology: {}\n")
    out = tmp_path / "fit.html"
    assert main(["fit", str(bad), "--out", str(out)]) == 2
    assert not out.exists()  # nothing written for bad input


def test_config_page_holds_the_merged_config(tmp_path):
    page = config_html(TINY, ["config/config.yaml", "config/paper.yaml"])
    text = re.search(r"<pre>(.*)</pre>", page, re.S).group(1)
    assert yaml.safe_load(html.unescape(text)) == TINY
    assert "<code>config/paper.yaml</code>" in page
    out = tmp_path / "config.html"
    assert main(["config", "--json", json.dumps(TINY), "--out", str(out)]) == 0
    assert out.read_text() == config_html(TINY)


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


@pytest.mark.timeout(900)
def test_report_of_the_tiny_workflow_renders_in_chromium(tiny_workflow, tmp_path):
    check, chromium, work = chromium_and_report(tiny_workflow, tmp_path)

    shot = tmp_path / "report.png"
    outcome = check.check_report(work / "report.html", chromium, shot, show="rheology")
    assert outcome["problems"] == []
    figures = {f"results/figures/{name}.png" for name in (
        *(f"dem_en0.5_tiny_theta{a}" for a in (20, 23, 26, 29, 32)),
        "rheology_en0.5_tiny", "locality_en0.5_tiny", "compare_mk_n1_en0.5_tiny",
        "continuum_mk_n1_en0.5")}
    # every paper figure, also where the tiny config lacks its cases (it says so)
    paper = {p.name for p in (work / "results" / "paper").glob("*.png")}
    assert sorted(name[:5] for name in paper if name.startswith("fig")) == sorted(
        name[:5] for name in paper_figures.PAPER_FIGURES)
    figures |= {f"results/paper/{name}" for name in paper}
    tables = {"results/report/config.html", "results/report/fit_en0.5_tiny.html",
              "results/report/comparison.html", "results/report/front_page.html"}
    captions = {r["path"]: r["caption"] for r in outcome["results"]}
    assert set(captions) == figures | tables
    assert {i["path"] for i in outcome["images"]} == figures
    assert all(i["width"] > 500 and i["height"] > 300 for i in outcome["images"])
    # captions name the paper's figure, the scene and the parameters' source
    assert "theta = 26 deg" in captions["results/figures/dem_en0.5_tiny_theta26.png"]
    assert "Figs. 1 and 3a" in captions["results/figures/rheology_en0.5_tiny.png"]
    compare = captions["results/figures/compare_mk_n1_en0.5_tiny.png"]
    assert "Figs. 10-12" in compare and "config/scenes/mk_n1.yaml" in compare
    assert "Parameters: paper" in captions["results/figures/continuum_mk_n1_en0.5.png"]
    assert _png_size(shot) == (1400, 900)

    # the check can fail: a report whose image does not decode is caught, by name
    broken = work / "broken.html"
    text = (work / "report.html").read_text()
    target = "results/figures/rheology_en0.5_tiny.png"
    start = text.index(f'"{target}"')
    payload = re.compile(r"(;base64,)[A-Za-z0-9+/=]+")
    broken.write_text(text[:start] + payload.sub(r"\1AAAA", text[start:], count=1))
    bad = check.check_report(broken, chromium)
    assert bad["problems"] == [f"{target}: image not rendered (naturalWidth 0)"]
