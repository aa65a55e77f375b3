"""Realisation ensembles (analysis/ensemble.py): one case on beds of different seeds combined,
the seed-to-seed spread and each run's own error together."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis import synthetic, uncertainty
from analysis.case import CaseSettings, analyse_case, write_case
from analysis.case_files import STEADY_COLUMNS, read_steady_files
from analysis.ensemble import combine, combined_error, write_ensemble
from analysis.fits import fit_rheology
from analysis.plots_ensemble import plot_ensemble


def test_the_combined_error_is_the_larger_of_spread_and_own_errors():
    means = np.array([1.0, 1.2, 1.1])
    spread = np.std(means, ddof=1) * uncertainty.student_factor(3) / math.sqrt(3)
    assert combined_error(means, np.array([0.01, 0.01, 0.01])) == pytest.approx(spread)
    own = np.array([0.5, 0.5, 0.5])  # runs noisier than their spread: their errors count
    assert combined_error(means, own) == pytest.approx(0.5 / math.sqrt(3))
    assert combined_error(means[:1], own[:1]) == 0.5  # one realisation keeps its own
    assert math.isnan(combined_error(means[:2], np.array([np.nan, np.nan])))
    assert combined_error(means, np.full(3, np.nan)) == pytest.approx(spread)


def test_ensemble_errors_cover_the_true_mean_when_realisations_differ():
    """Each realisation's mean is offset by a bed-to-bed spread 3x its own error: the runs'
    own errors alone would cover the true mean far less than 68 %, the combined one does."""
    rng = np.random.default_rng(1)
    hits_combined, hits_own = 0, 0
    trials = 2000
    for _ in range(trials):
        means = rng.normal(0.0, 0.03, 3) + rng.normal(0.0, 0.01, 3)
        own = np.full(3, 0.01)
        err = combined_error(means, own)
        hits_combined += abs(means.mean()) < err
        hits_own += abs(means.mean()) < math.sqrt(np.sum(own ** 2)) / 3
    assert abs(hits_combined / trials - 0.683) < 0.04
    assert hits_own / trials < 0.35


@pytest.fixture(scope="module")
def realisations(tmp_path_factory):
    """One synthetic case on three 'beds' (seeds of the synthetic generator), analysed."""
    root = tmp_path_factory.mktemp("ensemble")
    paths = []
    for seed in (1, 2, 3):
        bed = synthetic.SyntheticBed(box_length=10, n_rows=10, seed=seed, gdot=0.2 + 0.01 * seed)
        case = synthetic.write_case(root / f"case{seed}", bed,
                                    report_times=(40.0, 60.0, 80.0, 100.0))
        tables = analyse_case(case, CaseSettings(), progress=lambda _: None)
        write_case(tables, root / f"an{seed}")
        paths.append(root / f"an{seed}" / "steady.csv")
    return paths


def test_the_ensemble_row_has_the_steady_columns_and_averages_the_realisations(
        realisations, tmp_path):
    out = write_ensemble(realisations, tmp_path / "ensemble" / "steady.csv")
    row = pd.read_csv(out).iloc[0]
    rows = pd.concat([pd.read_csv(p) for p in realisations], ignore_index=True)
    assert list(pd.read_csv(out).columns) == [*STEADY_COLUMNS, "n_realisations"]
    assert row["n_realisations"] == 3 and row["is_steady"] == 1
    assert row["I_bulk"] == pytest.approx(rows["I_bulk"].mean())
    assert row["I_bulk_err"] == pytest.approx(combined_error(rows["I_bulk"], rows["I_bulk_err"]))
    assert row["n_windows"] == rows["n_windows"].sum()
    assert row["steady_reason"].startswith("ensemble of 3 steady of 3 realisations")
    fit = fit_rheology(pd.read_csv(out).assign(source="e", left_out=""), "0.5", partial=True)
    assert fit["fit_info"]["angles_deg"] == [24.0]


def test_a_minority_of_steady_realisations_makes_the_ensemble_not_steady(realisations):
    rows = pd.concat([pd.read_csv(p) for p in realisations], ignore_index=True)
    rows.loc[[0, 1], "is_steady"] = 0
    out = combine(rows).iloc[0]
    assert out["is_steady"] == 0 and out["steady_reason"].startswith("not steady: 1 of 3")
    other = rows.copy()
    other.loc[2, "theta_deg"] = 30.0
    with pytest.raises(ValueError, match="differ in theta_deg"):
        combine(other)


def test_an_ensemble_of_an_older_steady_csv_is_refused_naming_the_columns(realisations,
                                                                          tmp_path):
    old = tmp_path / "old.csv"
    pd.read_csv(realisations[0]).drop(columns=["trend_z"]).to_csv(old, index=False)
    with pytest.raises(ValueError, match="old.csv: lacks column.*trend_z"):
        write_ensemble([old, realisations[1]], tmp_path / "e.csv")
    assert not (tmp_path / "e.csv").exists()


def test_the_ensemble_figure_draws_each_bed_and_the_ensembles_band(realisations, tmp_path):
    ensemble = write_ensemble(realisations, tmp_path / "e" / "steady.csv")
    fig = plot_ensemble(read_steady_files(realisations), read_steady_files([ensemble]))
    gids = {a.get_gid() for ax in fig.axes for a in [*ax.lines, *ax.collections]}
    assert {"ensemble:I_bulk", "ensemble-mean:mu_bulk", "seed:dem.seed:phi_bulk"} <= gids
