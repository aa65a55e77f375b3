"""No paper figure hides its data or runs text into text: every legend and inset sits off the
data (reproduce/clear_of_data.py moves them), checked here by the test's own count of what
lies under each box, and no text runs past the figure's edge: on synthetic figures and on every
paper figure of the tiny workflow as saved."""

from __future__ import annotations

import importlib
from pathlib import Path

import numpy as np
import pytest
from figure_helpers import figure_commands, overlapping_texts, overlays_over_data, texts_outside
from tiers import quick_first

from analysis.plots import plt

ROOT = Path(__file__).resolve().parents[1]
#: the paper figures by name, those that once hid data first (they stay in the quick tier)
PAPER_FIGURES = sorted((p.stem for p in (ROOT / "workflow/report/paper").glob("fig*.rst")),
                       key=lambda name: (name[:5] not in ("fig12", "fig15"), name))


def _clear(fig):
    return importlib.import_module("reproduce.clear_of_data").clear_overlays(fig)


def _rising_lines(ax, n: int = 6):
    t = np.linspace(0.0, 300.0, 200)
    for k in range(n):
        ax.plot(t, (k + 1) * (1.0 - np.exp(-t / 60.0)), label=f"{20 + 2 * k} deg")


def test_a_legend_on_curves_is_found_then_moved_off_them():
    fig, ax = plt.subplots(figsize=(5, 3.5))
    _rising_lines(ax)
    ax.legend(loc="lower right")
    assert overlays_over_data(fig), "the lower right legend sits on the curves' flat ends"
    _clear(fig)
    assert overlays_over_data(fig) == []
    assert ax.get_legend() is not None and len(ax.get_legend().texts) == 6
    plt.close(fig)


def test_a_twin_axes_points_count_and_an_inset_moves_to_a_free_corner():
    fig, ax = plt.subplots(figsize=(6, 4))
    theta = np.arange(20.0, 38.0, 4.0)
    ax.plot(theta, 0.1 + 0.01 * theta, "o", label="y_com")
    twin = ax.twinx()
    twin.plot(theta[-1:], [1.0], "^", color="tab:blue", label="KE")
    twin.set_ylim(0.0, 1.05)
    ax.legend(loc="upper right")
    inset = ax.inset_axes((0.05, 0.55, 0.35, 0.35))
    inset.plot(theta, theta)
    ax.plot([21.0, 22.0], [0.55, 0.6], "s")
    found = dict(overlays_over_data(fig))
    assert any(what.startswith("legend") for what in found), found
    assert any(what.startswith("inset") for what in found), found
    _clear(fig)
    assert overlays_over_data(fig) == []
    plt.close(fig)


def test_a_legend_with_no_free_corner_gets_headroom_not_a_cover():
    fig, ax = plt.subplots(figsize=(5, 3.5))
    t = np.linspace(0.0, 1.0, 400)
    for k in range(10):
        ax.plot(t, np.full_like(t, k / 9.0), label=f"line {k}")
    ax.legend(loc="center")
    low, high = ax.get_ylim()
    _clear(fig)
    assert overlays_over_data(fig) == []
    assert ax.get_ylim()[0] == low and ax.get_ylim()[1] > high
    plt.close(fig)


def test_text_run_into_text_is_found():
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.text(0.1, 0.5, "20.0", transform=ax.transAxes)
    ax.text(0.1 + 0.06, 0.5, "0.0", transform=ax.transAxes)
    ax.set_ylabel("a y label next to the tick labels")
    assert overlapping_texts(fig) == [("20.0", "0.0")]
    plt.close(fig)


def test_a_long_note_on_a_narrow_figure_is_wrapped_inside_it():
    from compare.plot_style import finish, new_figure

    fig, axes = new_figure(1, 1, width=4.0, height=3.0)
    axes[0].plot([0, 1], [0, 1])
    note = "a note as long as two lines of this narrow figure: " * 3
    finish(fig, "title", [note, "a short one"])
    assert texts_outside(fig) == []
    notes = next(t for t in fig.texts if t.get_gid() == "notes").get_text()
    assert notes.replace("\n  ", " ").split("\n")[-1] == "a short one"
    assert notes.count("\n") >= 2  # the long note took more than one line
    plt.close(fig)


@pytest.mark.parametrize("name", quick_first(PAPER_FIGURES, quick=2))
def test_a_paper_figure_as_saved_hides_no_data_and_no_text(tiny_workflow, monkeypatch, name):
    from reproduce.__main__ import build_parser, drawn_figure

    argv = figure_commands(tiny_workflow.work)[name]
    monkeypatch.chdir(tiny_workflow.work)
    fig = drawn_figure(build_parser(True).parse_args(argv))
    try:
        assert overlays_over_data(fig) == [], name
        assert overlapping_texts(fig) == [], name
        assert texts_outside(fig) == [], name
    finally:
        plt.close(fig)
