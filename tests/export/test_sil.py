"""Software in the loop: `--runtime c` runs the exported C in the simulator and writes what the
Python runtime writes.

The shipped strategies, under each disturbance profile and a few seeds, give trace.csv and
events.jsonl byte for byte the same with either runtime, and the same summary apart from its
wall-clock figures. Small plans run on the kinematic fake robot check
the reading back of every kind of C event (scans and decisions, aborts, loops, time-outs, a
monitor's verdict, corrections) against the Python Interpreter's trace. No C compiler is a
failure here, not a skip; the machine without one is shown by a run with an empty PATH.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import pytest
from c_helpers import SCAN_DECISION

from aekrunner.common import load_strategy
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.load import load
from aekrunner.export.sil import CInterpreter, CRuntimeError
from aekrunner.run.dryrun import dry_run, write_run
from aekrunner.runtime.fakes import BandFloor, KinematicRobot
from aekrunner.runtime.interpret import Interpreter

ROOT = Path(__file__).resolve().parents[2]
COURSES = ROOT / "courses"
WALL_CLOCK = ("wall_time_s", "realtime_factor")


def aek(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aekrunner.cli", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=600, env=env)


def comparable_summary(path: Path) -> dict[str, Any]:
    """summary.json without what the clock decides."""
    s = json.loads(path.read_text(encoding="utf-8"))
    for key in WALL_CLOCK:
        s.pop(key)
    for stats in s["task_stats"].values():
        del stats["mean_ms"], stats["max_ms"]
    return s


CASES = [("out_2010", "none", 1), ("out_2010", "default", 2), ("out_2010", "harsh", 3),
         ("in_2010", "none", 1), ("in_2010", "default", 1), ("in_2010", "harsh", 2),
         ("out_2010", "harsh", 1), ("in_2010", "default", 3)]


DATA = {"spike": "spike_trace.aek", "spike_colour": "spike_colour.aek"}
"""tests/data's strategies: spike, a `drive direct` strategy on the differential-drive robot;
spike_colour, one that takes its heading from the hub's IMU (`extends spike_rehacks`) and ends
a block on a colour told by its hue (the colour sensor's RGB read every 4 ms)."""


@pytest.mark.parametrize(("name", "disturbance", "seed"), [
    *CASES, ("spike", "default", 3), ("spike_colour", "default", 1), ("spike_colour", "default", 2)])
def test_the_c_runtime_writes_the_python_runtimes_files(tmp_path: Path, name: str, disturbance: str,
                                                        seed: int) -> None:
    path = ROOT / "tests" / "data" / DATA[name] if name in DATA else COURSES / f"{name}.aek"
    loaded = load_strategy(str(path))
    for runtime in ("python", "c"):
        run = dry_run(loaded, seed=seed, disturbance=disturbance, runtime=runtime)
        write_run(tmp_path / runtime, run, plots=False)
    for f in ("trace.csv", "events.jsonl"):
        py = (tmp_path / "python" / f).read_bytes()
        c = (tmp_path / "c" / f).read_bytes()
        assert len(py) > 500
        assert py == c, f"{f} differs"
    py_s = comparable_summary(tmp_path / "python" / "summary.json")
    c_s = comparable_summary(tmp_path / "c" / "summary.json")
    assert py_s == c_s
    assert py_s["task_stats"]["balance"]["calls"] > (500 if name == "spike_colour" else 1000)


def test_aek_run_runtime_c_prints_the_same_summary(tmp_path: Path) -> None:
    outs = {}
    for runtime in ("python", "c"):
        r = aek("run", "courses/out_2010.aek", "--runtime", runtime, "--no-plots",
                "-o", str(tmp_path / runtime))
        assert r.returncode == 0, r.stderr
        # the lines that name no wall-clock figure (the third line and the task timings do)
        outs[runtime] = [line for line in r.stdout.splitlines()
                         if not line.startswith(("simulated ", "tasks: ", "wrote "))]
    assert outs["c"] == outs["python"]
    assert any("in the garage" in line for line in outs["c"])
    for f in ("trace.csv", "events.jsonl"):
        assert (tmp_path / "c" / f).read_bytes() == (tmp_path / "python" / f).read_bytes()


def test_a_sweep_on_the_c_runtime_gives_the_python_rows(tmp_path: Path) -> None:
    rows = {}
    for runtime in ("python", "c"):
        r = aek("sweep", "courses/out_2010.aek", "--runs", "2", "-j", "2", "--runtime", runtime,
                "--no-plots", "--no-progress", "-o", str(tmp_path / runtime))
        assert r.returncode == 0, r.stderr
        rows[runtime] = (tmp_path / runtime / "sweep.csv").read_text(encoding="utf-8")
    assert rows["c"] == rows["python"] and rows["c"].count("\n") == 3  # a header and two runs


def test_without_a_compiler_runtime_c_says_it_needs_one(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "CC"}
    env["PATH"] = str(tmp_path)  # no cc, gcc or clang
    for command in (["run", "courses/out_2010.aek", "--runtime", "c"],
                    ["sweep", "courses/out_2010.aek", "--runtime", "c", "--runs", "1"]):
        r = aek(*command, env=env)
        assert r.returncode == 2
        assert "--runtime c needs a C compiler" in r.stderr and "apt-get install gcc" in r.stderr
        assert "Traceback" not in r.stderr
    r = aek("run", "courses/out_2010.aek", "--time-limit", "2", env=env)  # everything else runs
    assert r.returncode == 0, r.stderr


# ---- every kind of event, on the kinematic fake ---------------------------------------------------

HEAD = '''
strategy "c"
light { white 400 black 800 gray 600 smoothing 3 }
profile fake { drive direct wheel_radius 40 mm half_tread 70 mm }
'''


def both(text: str, *, limit_ms: int = 20_000, monitor: Any = None,
         **robot_kw: Any) -> tuple[Any, Any]:
    loaded = load("t.aek", textwrap.dedent(text))
    assert loaded.ok and loaded.checked is not None, loaded.diagnostics
    plan = compile_plan(loaded.checked)
    results = []
    for cls in (Interpreter, CInterpreter):
        robot = KinematicRobot(**robot_kw)
        watch = monitor(robot) if monitor is not None else None
        results.append(cls(plan, robot, time_limit_ms=limit_ms, monitor=watch, timing=False).run())
    py, c = results
    assert c.trace.events == py.trace.events
    assert c.trace.rows == py.trace.rows
    assert (c.result, c.reason, c.t_end_ms, c.blocks, c.sections_reached) == \
        (py.result, py.reason, py.t_end_ms, py.blocks, py.sections_reached)
    assert c.pwm_saturation_pct == py.pwm_saturation_pct
    assert {k: v["calls"] for k, v in c.task_stats.items()} == \
        {k: v["calls"] for k, v in py.task_stats.items()}
    assert list(c.task_stats) == list(py.task_stats)
    return py, c


ROBOT: dict[str, Any] = {"tread_mm": 140, "light": BandFloor(x_bands=((600, 640),))}


def test_sections_branches_and_an_abort_reason() -> None:
    py, _ = both(HEAD + '''
        section start {
          block "forward" straight { speed 50 until distance 300 mm }
          block "wait" stop { until { color black -> never
                                      time 500 ms -> second } }
        }
        section never { block "unused" stop { until time 1 s -> abort "wrong branch" } }
        section second {
          block "to the line" straight { speed 40 until { color black -> abort "found it"
                                                          time 5 s -> abort "no line" } }
        }
    ''', **ROBOT)
    assert (py.result, py.reason) == ("aborted", "found it")
    assert [e["type"] for e in py.trace.events].count("branch") == 2


def test_scan_result_and_decisions() -> None:
    text = SCAN_DECISION
    py, _ = both(text, tread_mm=162, walls=[((300.0, -500.0), (300.0, 500.0))])
    scans = py.trace.of_type("scan_result")
    assert scans and scans[0]["observations"] == {"front": True, "side": False} and scans[0]["hits"]
    py, _ = both(text, tread_mm=162, walls=[((-500.0, 300.0), (500.0, 300.0))])
    assert py.trace.of_type("decision")[0]["to"] == "side_seen"


def test_corrections_are_written_when_the_python_runtime_writes_them() -> None:
    py, _ = both('''
        strategy "corr"
        profile fake { drive direct }
        correction X { x 1000 mm  heading 0 deg  within rect (190 mm, -50 mm) .. (260 mm, 50 mm) }
        correction Y { y 5 mm  within circle (400 mm, 0 mm) r 60 mm }
        section main {
          block "go" straight { speed 40 correct X, Y until distance 500 mm }
          block "back" turn to 180 deg { speed 30 }
          block "return" straight { speed 40 correct Y until distance 900 mm }
        }
    ''', tread_mm=162)
    corrections = py.trace.of_type("correction")
    assert len(corrections) >= 2 and all(len(c["before"]) == 3 for c in corrections)


def test_a_time_out_and_a_loop_of_restarts() -> None:
    py, _ = both(HEAD + 'section s { block "wait" stop { until time 10 s } }', limit_ms=3_000, **ROBOT)
    assert py.result == "timed_out" and "'wait'" in py.reason
    py, _ = both('''
        strategy "loop"
        profile fake { drive direct }
        section main {
          block "a" stop { until time 1 ms -> "b" }
          block "b" stop { until time 1 ms -> "a" }
        }
    ''', limit_ms=1_500_000, tread_mm=162)
    assert py.result == "aborted" and "'a', 'b'" in py.reason


def test_a_monitors_verdict_with_its_data() -> None:
    def monitor(robot: KinematicRobot) -> Any:
        def verdict(_state: Any) -> tuple[str, str, dict] | None:
            if robot.time_ms() >= 1200:
                return "fell", "fell over in the test", {"x": 1.5, "y": -2.0}
            return None
        return verdict

    py, _ = both(HEAD + '''
        section s { block "go" straight { speed 40 until distance 5000 mm } finish }
    ''', monitor=monitor, **ROBOT)
    assert (py.result, py.reason) == ("fell", "fell over in the test")
    assert py.trace.events[-1] == {"t_ms": 1200, "type": "fell", "reason": "fell over in the test",
                                   "block": "go", "x": 1.5, "y": -2.0}


def test_an_exception_in_the_robot_stops_the_run_and_is_raised() -> None:
    class Broken(KinematicRobot):
        def light_raw(self) -> float:
            if self.time_ms() > 100:
                raise RuntimeError("the light sensor is gone")
            return super().light_raw()

    loaded = load("t.aek", textwrap.dedent(HEAD + 'section s { block "w" stop { until time 5 s } }'))
    assert loaded.checked is not None
    plan = compile_plan(loaded.checked)
    with pytest.raises(RuntimeError, match="the light sensor is gone"):
        CInterpreter(plan, Broken(**ROBOT), time_limit_ms=10_000).run()


def test_a_scan_with_more_echoes_than_the_c_keeps_is_refused_not_different() -> None:
    text = '''
        strategy "long scan"
        profile fake { drive direct }
        section look {
          block "slow scan" scan left {
            speed 1
            range 100 cm
            detect front from 0 deg to 30 deg
            until time 20 s
          }
          finish
        }
    '''
    loaded = load("t.aek", textwrap.dedent(text))
    assert loaded.checked is not None
    plan = compile_plan(loaded.checked)
    box = [((-400.0, -400.0), (400.0, -400.0)), ((400.0, -400.0), (400.0, 400.0)),
           ((400.0, 400.0), (-400.0, 400.0)), ((-400.0, 400.0), (-400.0, -400.0))]
    py = Interpreter(plan, KinematicRobot(tread_mm=162, walls=box), timing=False).run()
    assert len(py.trace.of_type("scan_result")[0]["hits"]) > 256
    with pytest.raises(CRuntimeError, match="more than the C runtime keeps"):
        CInterpreter(plan, KinematicRobot(tread_mm=162, walls=box)).run()
