"""`sodacan sensitivity` and `sodacan lyapunov`: JSON fields, plots, bad input."""

from __future__ import annotations

import json

import pytest

from sodacan.cli import main


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out, err = capsys.readouterr()
    return exc.value.code, out, err


def test_sensitivity_json_and_plot_for_the_symmetric_can(tmp_path, capsys):
    png = tmp_path / "fig4.png"
    code, out, err = run(["sensitivity", "--case", "fig2", "--t-end", "30", "--json", "--plot", str(png)], capsys)
    assert code == 0, err
    res = json.loads(out)
    for key in ("envelope_coefficient", "growth_rate", "verdict", "J_B"):
        assert key in res
    assert res["verdict"] == "regular"
    assert 30 < res["envelope_coefficient"] < 60  # paper, Fig. 4a: ~46
    assert png.stat().st_size > 20_000


def test_sensitivity_says_chaotic_for_fig3(capsys):
    code, out, _ = run(["sensitivity", "--case", "fig3", "--t-end", "60", "--json"], capsys)
    assert json.loads(out)["verdict"] == "chaotic"


def test_lyapunov_json_lists_six_sorted_exponents(tmp_path, capsys):
    png = tmp_path / "ly.png"
    code, out, err = run(["lyapunov", "--case", "fig3", "--t-end", "100", "--json", "--plot", str(png)], capsys)
    assert code == 0, err
    res = json.loads(out)
    ex = res["exponents"]
    assert len(ex) == 6 and ex == sorted(ex, reverse=True)
    assert res["max_exponent"] == ex[0] and len(res["uncertainty"]) == 6 and res["t_end"] == 100.0
    assert png.stat().st_size > 20_000


@pytest.mark.parametrize("args,needle", [
    (["lyapunov", "--k", "7"], "--k"),
    (["lyapunov", "--k", "0"], "--k"),
    (["lyapunov", "--interval", "0"], "--interval"),
    (["lyapunov", "--interval", "50", "--t-end", "10"], "--interval"),
    (["lyapunov", "--transient", "20", "--t-end", "10"], "--transient"),
    (["lyapunov", "--tol", "1e-20"], "--tol"),
    (["sensitivity", "--dt", "-1"], "--dt"),
    (["sensitivity", "--state0", "0,0,0"], "6 comma-separated"),
    (["sensitivity", "--plot", "x.gif"], ".png"),
])
def test_bad_input_is_one_line_and_exit_2(args, needle, capsys):
    code, out, err = run(args, capsys)
    assert code == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and needle in lines[0], err
