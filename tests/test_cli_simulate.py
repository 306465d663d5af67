"""The ``frisbee-gym simulate`` contract: flags, JSON fields, batch CSV, plots, and bad input (exit 2)."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from frisbee_gym.cli import main
from frisbee_gym.physics import Release, simulate

F2302_ARGS = ["-9.03E-01", "-6.33E-01", "-9.13E-01", "1.34E+01", "-4.11E-01", "1.12E-03", "-7.11E-02",
              "2.11E-01", "-1.49E+01", "-1.48E+00", "5.43E+01", "5.03E+00"]


def run_json(capsys, *args: str) -> dict:
    assert main(["simulate", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_fields_match_the_api(capsys):
    out = run_json(capsys, "--speed", "14", "--spin", "50", "--pitch", "11", "--roll", "0", "--aoa", "5",
                   "--height", "1")
    for key in ("flight_time_s", "range_m", "lateral_m", "peak_height_m", "landed", "landing_speed_m_s",
                "final_state_thesis"):
        assert key in out
    assert out["landed"] is True and len(out["final_state_thesis"]) == 12
    ref = simulate(Release(14, 50, 11, 0, 5, 1))
    assert out["range_m"] == pytest.approx(ref.range_m, rel=1e-12)
    assert out["lateral_m"] == pytest.approx(ref.lateral_m, rel=1e-12)
    # thesis frame: y right, z down
    assert out["final_state_thesis"][1] == pytest.approx(-out["lateral_m"])
    assert out["final_state_thesis"][2] == pytest.approx(0.0, abs=1e-9)


def test_direction_turns_the_throw_left(capsys):
    a = run_json(capsys, "--direction", "0")
    b = run_json(capsys, "--direction", "90")
    assert b["lateral_m"] == pytest.approx(a["range_m"], rel=1e-6)
    assert b["range_m"] == pytest.approx(-a["lateral_m"], rel=1e-6)


def test_thesis_state_and_wind_and_models(capsys):
    out = run_json(capsys, "--thesis-state", *F2302_ARGS, "--t-end", "1.46", "--no-ground",
                   "--model", "hummel-short")
    assert out["landed"] is False and out["flight_time_s"] == pytest.approx(1.46)
    assert out["range_m"] == pytest.approx(13.2, rel=0.1)  # S-1, Sec. 3.5
    still = run_json(capsys)
    windy = run_json(capsys, "--wind", "-4", "0", "0")
    assert windy["range_m"] != pytest.approx(still["range_m"], rel=1e-3)


def test_batch_csv_round_trip(tmp_path, capsys):
    rel = tmp_path / "rel.csv"
    rel.write_text("speed,spin,pitch,roll,aoa,height\n14,50,11,0,5,1\n20,60,10,-5,4,1.5\n")
    out = tmp_path / "res.csv"
    assert main(["simulate", "--batch", str(rel), "--out", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 2
    assert float(rows[0]["range_m"]) == pytest.approx(simulate(Release(14, 50, 11, 0, 5, 1)).range_m, rel=1e-9)
    assert float(rows[1]["range_m"]) == pytest.approx(
        simulate(Release(20, 60, 10, -5, 4, 1.5)).range_m, rel=1e-9)


def test_trajectory_csv_and_plot(tmp_path, capsys):
    traj, fig = tmp_path / "t.csv", tmp_path / "f.png"
    assert main(["simulate", "--csv", str(traj), "--plot", str(fig)]) == 0
    data = np.genfromtxt(traj, delimiter=",", names=True)
    assert data["z"][-1] == pytest.approx(0.0, abs=1e-9) and data["t"][-1] == pytest.approx(3.5, rel=0.1)
    assert fig.stat().st_size > 20_000


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--speed", "nan"], "--speed"),
        (["--speed", "-3"], "speed"),
        (["--pitch", "120"], "pitch"),
        (["--wind", "1", "inf", "0"], "--wind"),
        (["--model", "nope"], "--model"),
        (["--thesis-state", "1", "2"], "--thesis-state"),
        (["--t-end", "-1"], "--t-end"),
    ],
)
def test_bad_input_exits_2_with_one_line(args, needle, capsys):
    with pytest.raises(SystemExit) as e:
        rc = main(["simulate", *args])
        raise SystemExit(rc)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and needle in err and "Traceback" not in err


@pytest.mark.parametrize(
    "content, needle",
    [
        ("speed,spin,pitch,roll,aoa,height\n14,50,11,0,5,1\n20,abc,10,-5,4,1.5\n", "row 3, column spin"),
        ("speed,spin,pitch,roll,aoa\n14,50,11,0,5\n", "height"),
        ("speed,spin,pitch,roll,aoa,height\n14,50,11,0,5\n", "row 2 has 5 fields"),
        ("speed,spin,pitch,roll,aoa,height\n-1,50,11,0,5,1\n", "row 2, column speed"),
        ("speed,spin,pitch,roll,aoa,height\n14,nan,11,0,5,1\n", "row 2, column spin"),
        ("", "empty"),
    ],
)
def test_malformed_batch_csv(tmp_path, content, needle, capsys):
    rel = tmp_path / "bad.csv"
    rel.write_text(content)
    assert main(["simulate", "--batch", str(rel), "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and needle in err
    assert not (tmp_path / "o.csv").exists()


def test_console_script_runs_in_a_subprocess():
    p = subprocess.run([sys.executable, "-m", "frisbee_gym.cli", "simulate", "--speed", "nan"],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "Traceback" not in p.stderr


def test_method_and_tolerance_flags(capsys):
    """--method ark3 --rtol 3e-3 (the env setting) lands within 2 cm of the tight default."""
    fast = run_json(capsys, "--method", "ark3", "--rtol", "3e-3")
    ref = run_json(capsys)
    assert abs(fast["range_m"] - ref["range_m"]) < 0.02 and abs(fast["lateral_m"] - ref["lateral_m"]) < 0.02
    assert main(["simulate", "--rtol", "-1"]) == 2
    assert "--rtol" in capsys.readouterr().err
