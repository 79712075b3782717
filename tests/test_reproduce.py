"""`sodacan reproduce --quick`: files, figures that are real pictures, a filled report, resume."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from sodacan.cli import main
from sodacan.reproduce import reproduce

FIGS = ["fig2", "fig3", "fig4", "fig5", "fig6"]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    summary = reproduce(out, quick=True, progress=False)
    return out, summary


def test_quick_run_writes_every_figure_as_png_and_pdf(quick_run):
    out, summary = quick_run
    for f in FIGS:
        assert (out / f"{f}.pdf").stat().st_size > 10_000
        img = np.asarray(Image.open(out / f"{f}.png").convert("L"), dtype=float)
        assert img.shape[0] > 400 and img.shape[1] > 800  # readable size
        assert img.std() > 10  # not blank
        assert (img < 128).mean() > 0.005  # there are lines and text on it
    assert not list(out.glob(".*.tmp*"))  # nothing half-written


def test_summary_holds_measured_numbers_and_settings(quick_run):
    out, summary = quick_run
    s = json.loads((out / "summary.json").read_text())
    assert s["sensitivity"]["fig2"]["J"]["verdict"] == "regular"
    assert s["sensitivity"]["fig3"]["J"]["verdict"] == "chaotic"
    assert 10 < s["sensitivity"]["fig2"]["J"]["envelope_coefficient"] < 200
    assert s["lambda_max_fig3"]["mean"] > 0.1
    assert len(s["lyapunov"]["fig3"]["exponents"]) == 6
    assert s["toppling"]["m_o = 0.3"]["E_star"] == pytest.approx(1.0112104, rel=1e-6)
    for key in ("versions", "horizons", "seconds_total", "tolerance"):
        assert key in s["run"]
    assert s["parameters"]["fig3"]["m_o"] == 0.3


def test_report_table_has_a_computed_verdict_for_every_claim(quick_run):
    out, summary = quick_run
    text = (out / "REPORT.md").read_text()
    rows = [ln for ln in text.splitlines() if ln.startswith("| ") and "---" not in ln][1:]
    assert len(rows) == len(summary["claims"]) >= 12
    for row in rows:
        assert any(f"**{v}**" in row for v in ("confirmed", "differs", "refuted")), row
    for needle in ("46", "0.3", "E*", "1e-8", "Fig. 5", "Fig. 6"):
        assert needle in text


def test_a_second_run_reuses_every_task_and_gives_the_same_numbers(quick_run):
    out, first = quick_run
    second = reproduce(out, quick=True, progress=False)
    assert len(second["run"]["reused_from_cache"]) == len(second["run"]["seconds_per_task"])
    assert second["claims"] == first["claims"]


def test_cli_refuses_an_output_path_that_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--out", str(f), "--quick"])
    assert exc.value.code == 2
    assert "not a directory" in capsys.readouterr().err
