"""HTML tables of the workflow report: a rheology fit beside the paper's values, and the config.

    python -m analysis.report_tables fit FIT.yaml --out fit.html
    python -m analysis.report_tables config --json CONFIG_JSON [--source FILE...] --out config.html

``snakemake --report report.html`` shows HTML results inline, next to the figures; these two
pages are its tables. Both are written atomically; a fit file without ``fit_info`` is refused.
"""

from __future__ import annotations

import argparse
import html
import json
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

import yaml

from chuteflow.atomic_io import write_text_atomic
from continuum.laws import LAWS
from continuum.parameters import ParameterError, load_parameters

from .fit_files import read_fit

STYLE = ("body{font-family:sans-serif;font-size:14px;margin:1em}"
         "table{border-collapse:collapse;margin:0.5em 0 1.5em}"
         "th,td{border:1px solid #bbb;padding:3px 8px;text-align:left}"
         "th{background:#eee}td.num{text-align:right;font-family:monospace}"
         ".skipped{color:#a33}.poor{color:#a60}pre{background:#f6f6f6;padding:0.8em}")


class ReportInputError(ValueError):
    """An input file of the report is missing a key it needs."""


def _page(title: str, body: str) -> str:
    return (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{html.escape(title)}"
            f"</title><style>{STYLE}</style></head>\n<body><h2>{html.escape(title)}</h2>\n"
            f"{body}</body></html>\n")


def _number(value: object) -> str:
    return f"{float(value):.4g}"


def _paper_row(law: str, e_n: str) -> dict[str, float]:
    try:
        return load_parameters("paper").law(law, float(e_n))
    except ParameterError:
        return {}


def fit_table_html(fit: Mapping, source: str = "fit.yaml") -> str:
    """One table per law: fitted value +- 1 sigma beside the paper's, or why it was left out."""
    info = fit.get("fit_info")
    if not isinstance(info, Mapping) or "e_n" not in info:
        raise ReportInputError(f"{source}: no fit_info.e_n (not a file of `analysis fit`)")
    e_n = str(info["e_n"])
    rheology, sigma = fit.get("rheology") or {}, fit.get("uncertainty") or {}
    angles = ", ".join(f"{float(a):g}" for a in info.get("angles_deg", []))
    parts = [f"<p>e_n = {html.escape(e_n)}; angles: {html.escape(angles)} deg; cases used: "
             f"{html.escape(str(info.get('cases_used', 'n/a')))}; source: "
             f"<code>{html.escape(source)}</code></p>"]
    for law, entry in LAWS.items():  # each with the paper's equation or table
        title = entry.title
        law_info = info.get(law) or {}
        parts.append(f"<h3>{html.escape(title)}</h3>")
        if law not in rheology:
            reason = law_info.get("skipped", "the fit file has no entry for this law")
            parts.append(f"<p class=\"skipped\">not fitted: {html.escape(str(reason))}</p>")
            continue
        fitted = rheology[law].get(e_n, {})
        errors = (sigma.get(law) or {}).get(e_n, {})
        paper = _paper_row(law, e_n)
        poor = set(law_info.get("poorly_determined", []))
        rows = ["<tr><th>parameter</th><th>this fit</th><th>1 sigma</th><th>paper</th></tr>"]
        for key in entry.parameters:
            if key not in fitted:
                continue
            mark = " class=\"poor\"" if key in poor else ""
            err = _number(errors[key]) if key in errors else "-"
            ref = _number(paper[key]) if key in paper else "-"
            rows.append(f"<tr{mark}><td>{html.escape(key)}</td><td class=\"num\">"
                        f"{_number(fitted[key])}</td><td class=\"num\">{err}</td>"
                        f"<td class=\"num\">{ref}</td></tr>")
        parts.append("<table>" + "".join(rows) + "</table>")
        notes = [f"{law_info['n_points']} points"] if "n_points" in law_info else []
        if "rms_residual" in law_info:
            notes.append(f"rms residual {_number(law_info['rms_residual'])}")
        if poor:
            notes.append("poorly determined (1 sigma >= |value|): " + ", ".join(sorted(poor)))
        if notes:
            parts.append(f"<p>{html.escape('; '.join(notes))}</p>")
    return _page(f"Rheology fit, e_n = {e_n}", "\n".join(parts))


def config_html(config: Mapping, sources: Sequence[str] = ()) -> str:
    """The run's configuration (after Snakemake merged its config files), as YAML."""
    files = ", ".join(f"<code>{html.escape(s)}</code>" for s in sources) or "n/a"
    text = yaml.safe_dump(json.loads(json.dumps(config)), sort_keys=False)
    body = (f"<p>config files: {files}; dimensionless units (d, sqrt(d/g), sqrt(g d), "
            f"rho_p g d)</p>\n<pre>{html.escape(text)}</pre>\n")
    return _page("Workflow configuration", body)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.report_tables",
                                     description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    fit = sub.add_parser("fit", help="a fit file of `analysis fit` as an HTML table")
    fit.add_argument("fit", type=Path)
    fit.add_argument("--out", type=Path, required=True)
    cfg = sub.add_parser("config", help="the workflow's config as an HTML page")
    cfg.add_argument("--json", required=True, help="the config as JSON text")
    cfg.add_argument("--source", nargs="*", default=[], help="the config files it came from")
    cfg.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    try:
        if args.command == "fit":
            page = fit_table_html(read_fit(args.fit).data, str(args.fit))
        else:
            page = config_html(json.loads(args.json), args.source)
    except (ValueError, OSError) as err:  # ReportInputError, JSONDecodeError among them
        print(f"error: {err}", file=sys.stderr)
        return 2
    write_text_atomic(args.out, page)
    print(f"[report] wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
