"""`aek calibrate odometry`: dead reckoning as the runtime does it, and a least-squares fit that
recovers the true wheel radius and half tread from simulator logs made with wrong ones."""

from __future__ import annotations

import csv
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aekrunner.calibrate.logs import LogError
from aekrunner.calibrate.odometry import (
    EncoderLog,
    KnownPoint,
    Pose,
    dead_reckon,
    fit,
    read_encoder_log,
    read_points,
    read_run_dir,
)
from aekrunner.cli import main
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.load import load
from aekrunner.runtime.odometry import Odometry

ROOT = Path(__file__).resolve().parents[2]
LOOP = ROOT / "tests" / "data" / "loop.toml"
TRUE_R, TRUE_D = 40.0, 70.0  # the simulated NXTway-GS

STRATEGY = '''strategy "odometry calibration"
course "loop.toml" out

profile sim {
  wheel_radius 41.6 mm
  half_tread   67 mm
  k_f -0.870303 -31.9978 -1.1566 -1.673238  # the gains the real robot drives with cleanly
}

light {
  white 415
  black 785
}

correction A { heading 0 deg  y 500 mm  within rect (1550 mm, 350 mm) .. (1950 mm, 650 mm) }
correction R { heading 90 deg  x 2500 mm  within rect (2350 mm, 900 mm) .. (2700 mm, 1100 mm) }
correction E { x by 5 mm  within rect (1550 mm, 350 mm) .. (1950 mm, 650 mm) }

section start {
  block "周回" trace left {
    speed   50
    pd      0.6 15.0
    target  50 %
    correct A, R, E
    until time 32 s -> finish
  }
}
'''


@pytest.fixture(scope="module")
def sim_run(tmp_path_factory):
    """A run whose profile is 4 % off the simulated robot in both parameters."""
    root = tmp_path_factory.mktemp("odo")
    strategy = root / "wrong.aek"
    strategy.write_text(STRATEGY, encoding="utf-8")
    shutil.copy(LOOP, root / "loop.toml")  # a strategy names maps beside it (E609)
    assert main(["run", str(strategy), "--out", str(root / "run"), "--no-plots"]) == 0
    rows = list(csv.DictReader((root / "run" / "trace.csv").open(encoding="utf-8")))
    # the known points: the robot's true pose at a few moments, as marks on the floor would give
    lines = ["t_ms,name,x,y,heading",
             f"{rows[0]['t_ms']},start,{rows[0]['true_x']},{rows[0]['true_y']},{rows[0]['true_heading']}"]
    for k, r in enumerate(rows[200::250]):
        lines.append(f"{r['t_ms']},P{k},{r['true_x']},{r['true_y']},{r['true_heading'] if k % 2 else ''}")
    (root / "points.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    with (root / "robot.csv").open("w", encoding="utf-8") as fh:
        fh.write("t_ms,enc_left,enc_right\n")
        fh.writelines(f"{r['t_ms']},{r['enc_left']},{r['enc_right']}\n" for r in rows)
    return root


def printed_profile(text: str) -> tuple[float, float]:
    r = float(re.search(r"wheel_radius ([\d.]+) mm", text).group(1))
    d = float(re.search(r"half_tread\s+([\d.]+) mm", text).group(1))
    return r, d


@pytest.mark.parametrize("source", ["run", "robot.csv"])
def test_fit_recovers_the_true_parameters_within_1_percent(sim_run, source, capsys):
    argv = ["calibrate", "odometry", str(sim_run / source), "--points", str(sim_run / "points.csv")]
    if source == "run":
        argv += ["--strategy", str(sim_run / "wrong.aek")]
    assert main(argv) == 0
    out = capsys.readouterr().out
    r, d = printed_profile(out)
    assert abs(r - TRUE_R) / TRUE_R < 0.01, out
    assert abs(d - TRUE_D) / TRUE_D < 0.01, out
    assert "extends sim" in out if source == "run" else "extends" not in out


def test_the_profile_snippet_pastes_into_a_shipped_strategy(sim_run, capsys):
    main(["calibrate", "odometry", str(sim_run / "run"), "--points", str(sim_run / "points.csv"),
          "--strategy", str(sim_run / "wrong.aek"), "--name", "実機2号"])
    snippet = capsys.readouterr().out
    robot = ROOT / "courses" / "robot_2010.aek"  # where the shipped strategies keep their profiles
    source = robot.read_text(encoding="utf-8")
    pasted = source.replace("# ---- light calibration", snippet + "\n\n# ---- light calibration")
    item = load(str(ROOT / "courses" / "out_2010.aek"), files={str(robot): pasted})
    assert item.ok, item.diagnostics
    plan = compile_plan(item.checked)
    assert plan.profiles["実機2号"].wheel_radius_mm == pytest.approx(TRUE_R, rel=0.01)


def test_a_run_directory_gives_the_correction_events_at_the_strategy_coordinates(sim_run):
    plan = compile_plan(load(str(sim_run / "wrong.aek")).checked)
    log, start, points, summary = read_run_dir(sim_run / "run", plan.corrections)
    events = [p.name for p in points]
    assert events and set(events) <= {"A", "R"}  # E is relative: it states no coordinate
    a = next(p for p in points if p.name == "A")
    assert (a.x, a.y, a.heading) == (None, 500.0, 0.0)
    assert summary["profile"] == "sim" and log.t_ms.size > 1000
    # dead reckoning with the run's own profile gives the run's estimate up to the first correction
    # (within one update: the trace may sample the estimate just before the tick's update)
    t, x, y, h = dead_reckon(log, start, 41.6, 67.0)
    rows = list(csv.DictReader((sim_run / "run" / "trace.csv").open(encoding="utf-8")))
    before = [k for k, r in enumerate(rows) if float(r["t_ms"]) < min(p.t_ms for p in points)]
    est = np.array([[float(rows[k]["x"]), float(rows[k]["y"])] for k in before])
    assert np.abs(np.c_[x[before], y[before]] - est).max() < 2.0


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(-30, 30), st.integers(-30, 30)), min_size=1, max_size=80),
       st.floats(20, 60), st.floats(40, 120))
def test_dead_reckoning_is_the_runtime_odometry(steps, r, d):
    left = np.cumsum([0] + [a for a, _ in steps]).astype(float)
    right = np.cumsum([0] + [b for _, b in steps]).astype(float)
    odo = Odometry(r, 2 * d, x=100.0, y=200.0, heading_deg=30.0)
    odo.reset_encoders(0.0, 0.0)
    for el, er in zip(left[1:], right[1:]):
        odo.update(el, er)
    log = EncoderLog(np.arange(left.size) * 10.0, left, right)
    _, x, y, h = dead_reckon(log, Pose(0.0, 100.0, 200.0, 30.0), r, d)
    assert x[-1] == pytest.approx(odo.x, abs=1e-6) and y[-1] == pytest.approx(odo.y, abs=1e-6)
    assert h[-1] == pytest.approx(odo.heading_deg, abs=1e-9)


def test_points_that_cannot_separate_the_parameters_are_reported():
    # straight ahead only: the distance says r, nothing says d
    n = 200
    enc = np.linspace(0, 3600, n)
    log = EncoderLog(np.arange(n) * 10.0, enc, enc)
    res = fit(log, Pose(0, 0, 0, 0), [KnownPoint(1990.0, "end", x=2513.3, y=0.0, heading=0.0)],
              41.0, 70.0)
    assert res.problems and "do not tell" in res.problems[0]
    assert abs(res.wheel_radius_mm - 41.0) < 1.5
    with pytest.raises(LogError, match="at least two"):
        fit(log, Pose(0, 0, 0, 0), [KnownPoint(500.0, "a", y=0.0)], 40.0, 70.0)
    with pytest.raises(LogError, match="`b` lies after the end of the encoder log"):
        fit(log, Pose(0, 0, 0, 0), [KnownPoint(500.0, "a", y=0.0), KnownPoint(9000.0, "b", y=0.0)],
            40.0, 70.0)
    with pytest.raises(LogError, match="after the start"):
        fit(log, Pose(600, 0, 0, 0), [KnownPoint(500.0, "a", x=1.0, y=0.0)], 40.0, 70.0)


@pytest.mark.parametrize(("log", "points", "message"), [
    ("t_ms,enc_left\n0,1\n", None, r"robot.csv:1: the header has no column `enc_right`"),
    ("t_ms,enc_left,enc_right\n0,0,0\n10,x,1\n", None,
     r"robot.csv:3: column 2 \(`enc_left`\): `x` is not valid; expected a number"),
    ("t_ms,enc_left,enc_right\n0,0,0\n0,1,1\n", None, r"robot.csv:3: column 1 \(`t_ms`\): times must rise"),
    ("t_ms,enc_left,enc_right\n0,0,0\n10,1,1\n", "t_ms,name,x,y,heading\n5,P,1,,\n", "no `start` row"),
    ("t_ms,enc_left,enc_right\n0,0,0\n10,1,1\n", "t_ms,name,x,y,heading\n0,start,0,0,\n",
     r"points.csv:2: the `start` row needs x, y and heading"),
    ("t_ms,enc_left,enc_right\n0,0,0\n10,1,1\n", "t_ms,name,x,y,heading\n0,start,0,0,0\n5,P,,,\n",
     "point `P` gives none of x, y, heading"),
])
def test_bad_logs_name_file_line_and_column(tmp_path, log, points, message, capsys):
    (tmp_path / "robot.csv").write_text(log, encoding="utf-8")
    (tmp_path / "points.csv").write_text(points or "t_ms,name,x,y,heading\n0,start,0,0,0\n5,P,1,,\n",
                                         encoding="utf-8")
    with pytest.raises(LogError, match=message):
        read_encoder_log(tmp_path / "robot.csv")
        read_points(tmp_path / "points.csv")
    assert main(["calibrate", "odometry", str(tmp_path / "robot.csv"), "--points",
                 str(tmp_path / "points.csv")]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_usage_errors(tmp_path, sim_run, capsys):
    assert main(["calibrate", "odometry", str(sim_run / "robot.csv")]) == 2
    assert "needs --points" in capsys.readouterr().err
    assert main(["calibrate", "odometry", str(sim_run / "run")]) == 2
    assert "needs --strategy" in capsys.readouterr().err
    for bad in ("1bad", "a b", "a-b"):
        assert main(["calibrate", "odometry", str(sim_run / "run"), "--points",
                     str(sim_run / "points.csv"), "--name", bad]) == 2
        assert "--name" in capsys.readouterr().err
