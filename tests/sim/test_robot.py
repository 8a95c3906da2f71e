"""The simulated robot under the real runtime: balance, speed, falls, stairs, seesaw, sonar, odometry."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from aekrunner.dsl.load import load
from aekrunner.run.dryrun import dry_run
from aekrunner.sim.maps import builtin_map
from aekrunner.sim.robot import SimRobot
from aekrunner.sim.terrain import terrain_at

ROOT = Path(__file__).resolve().parents[2]
HEAD = textwrap.dedent('''
    strategy "physics"
    course etrobo2010 out
    profile sim { wheel_radius 40 mm  half_tread 70 mm  k_f -0.870303 -31.9978 -1.1566 -1.673238 }
    light { white 415 black 785 gray 598 smoothing 4 }
''')


def run_text(body: str, **kw):
    loaded = load("physics.aek", HEAD + textwrap.dedent(body))
    assert loaded.ok, loaded.diagnostics
    return dry_run(loaded, **kw)


def series(run, name):
    return run.result.trace.columns[name]


def test_standing_still_for_10_s_stays_within_2_degrees():
    run = run_text('section main { block "stand" stop { until time 10 s -> finish } }')
    assert run.summary["result"] == "finished"
    pitch = series(run, "pitch_deg")
    assert max(abs(p) for p in pitch) < 2.0
    assert math.hypot(series(run, "true_x")[-1] - 4800, series(run, "true_y")[-1] - 3405) < 30


def test_speed_50_moves_at_the_documented_speed():
    # straight along the start straight: the balancer tracks 7.5 rad/s x 0.5 x 40 mm = 150 mm/s
    run = run_text('section main { block "go" straight { speed 50 until time 5 s -> finish } }')
    t, v = series(run, "t_ms"), series(run, "speed_mm_s")
    late = [s for ti, s in zip(t, v) if ti > 2000]
    assert 120 < sum(late) / len(late) < 180


def test_a_huge_pwm_offset_makes_the_robot_fall():
    run = run_text('section main { block "tip" stop { pwm_offset 100 until time 10 s -> finish } }')
    assert run.summary["result"] == "fell"
    ev = run.result.trace.events[-1]
    assert ev["type"] == "fell" and ev["reason"].startswith("fell at ")
    assert ev["t_ms"] < 5000 and "x" in ev and "y" in ev


def test_the_seesaw_tips_when_the_robot_passes_the_pivot():
    # straight along the top line from before the seesaw (board from x 1400 to 600, pivot 1000)
    cmap = builtin_map("etrobo2010")
    robot = SimRobot(cmap, "out", start=(1700.0, 3405.0, 180.0))
    board = robot.seesaws["seesaw"][1]
    assert board.angle_deg == pytest.approx(6.0)
    _drive(robot, forward=90, ms=4_500)  # fast enough to take the board's 10 mm edge in one go
    tipped = [e for e in robot.events if e.kind == "seesaw_tipped"]
    assert tipped, [e.kind for e in robot.events]
    assert board.angle_deg == pytest.approx(-6.0, abs=0.5)
    assert robot.plant.x_mm < 1000 and not robot.plant.fallen  # over the pivot, and down standing


def _drive(robot, forward: float, ms: int, pwm_offset: float = 0.0):
    """Closes the loop with the runtime's balancer, as BalanceTask does, without a strategy."""
    from aekrunner.runtime.balancer import Balancer, Drive

    bal, drive = Balancer(), Drive()
    base = robot.encoders()
    for _ in range(ms // 4):
        enc_l, enc_r = robot.encoders()
        left, right = bal.step(forward, 0.0, robot.gyro_raw(), 600.0, enc_l - base[0], enc_r - base[1],
                               robot.battery_mv())
        robot.set_pwm(*drive.apply(left, right, pwm_offset, bal.saturated))
        robot.advance(4)
        if robot.plant.fallen:
            break


def test_sonar_sees_a_partition_at_30_cm_and_not_at_60_cm():
    cmap = builtin_map("etrobo2010")
    # p3 stands across x = 1300 (y 2100..2400); face it from the west
    near = SimRobot(cmap, "in", start=(1300 - 10 - 300 - 50, 2250.0, 0.0), layout="p1-p3")
    far = SimRobot(cmap, "in", start=(1300 - 10 - 600 - 50, 2250.0, 0.0), layout="p1-p3")
    assert near.sonar_mm() == pytest.approx(300, abs=10)
    assert far.sonar_mm() == pytest.approx(600, abs=10)
    # the scan's range is 45 cm: only the near one counts as seen
    assert near.sonar_mm() <= 450 < far.sonar_mm()


@pytest.fixture(scope="module")
def in_world():
    return SimRobot(builtin_map("etrobo2010"), "in", layout="p1-p3").world


@settings(max_examples=200, deadline=None)
@given(x=st.floats(0, 5460), y=st.floats(0, 3640), heading=st.floats(-360, 360))
def test_the_sonar_skips_only_beams_that_no_wall_could_echo(in_world, x, y, heading):
    world = in_world
    rays = min(world.ray((x, y), heading + k * 5.0, 2550.0) for k in (-2, -1, 0, 1, 2))
    assert world.sonar((x, y), heading, 2550.0, 20.0) == rays


@pytest.mark.parametrize(("forward", "offset", "climbs"), [
    (90, 8, True),    # the shipped tactic: from rest, fast, the riser taken in one go
    (80, 15, True),   # a little slower, the PWM offset decides: enough of it climbs ...
    (80, 0, False),   # ... none stalls against the second riser, winds up and falls
    (70, 8, False),   # too slow: it climbs the first riser only after stalling, and falls
])
def test_stairs_climb_only_in_a_window_of_speed_and_offset(forward, offset, climbs):
    cmap = builtin_map("etrobo2010")
    robot = SimRobot(cmap, "out", start=(2300.0, 241.0, 0.0))
    _drive(robot, forward=forward, ms=10_000, pwm_offset=offset)
    over = robot.plant.x_mm > 3250 and not robot.plant.fallen
    assert over == climbs, (robot.plant.x_mm, robot.plant.fallen)
    assert any(e.kind == "step_up" for e in robot.events)


def test_leaning_on_a_stair_edge_is_no_fall_until_the_body_itself_leans_past_the_limit():
    """Stalled against the first riser the balancer leans the body further and further: it
    stands on the edge's arc, whose slope (about 40 deg) is no lean of the body; it falls when
    its own lean from the floor passes 60 deg."""
    from aekrunner.runtime.balancer import Balancer, Drive

    robot = SimRobot(builtin_map("etrobo2010"), "out", start=(2300.0, 241.0, 0.0))
    p = robot.plant
    bal, drive = Balancer(), Drive()
    base = robot.encoders()
    leaning_on_edge = []  # (lean, lean + the path's slope), on the edge's arc
    for _ in range(10_000 // 4):
        enc_l, enc_r = robot.encoders()
        left, right = bal.step(50, 0.0, robot.gyro_raw(), 600.0, enc_l - base[0], enc_r - base[1],
                               robot.battery_mv())
        robot.set_pwm(*drive.apply(left, right, 8, bal.saturated))
        robot.advance(4)
        if p.fallen:
            break
        if p.slope_rad > math.radians(30):
            leaning_on_edge.append((p.pitch_deg, p.pitch_deg + math.degrees(p.slope_rad)))
    assert max(lean for lean, _ in leaning_on_edge) > 12.0
    # what the old verdict (pitch plus the path's slope) would have called a fall, long before
    assert max(tilt for _, tilt in leaning_on_edge) > 60.0
    assert max(lean for lean, _ in leaning_on_edge) < 40.0
    # the robot breaks free, rushes the second riser and falls over it: a lean of 60 deg
    assert p.fallen and not p.diverged
    assert abs(p.pitch_deg + math.degrees(p.floor_rad)) >= 60.0 and p.floor_rad == 0.0


def test_odometry_against_truth_on_a_2_m_straight():
    body = 'section main { block "go" straight { speed 60 until distance 2 m -> finish } }'
    clean = run_text(body)
    err = clean.summary["final_localisation_error_mm"]
    assert err < 5.0
    skewed = run_text(body, disturbance="harsh",
                      seed=3)
    assert skewed.summary["final_localisation_error_mm"] > 5.0
    assert skewed.summary["disturbances"]["wheel_radius_scale"] != [1.0, 1.0]


def test_same_seed_same_trace_bytes_across_processes(tmp_path):
    outs = []
    for k in range(2):
        out = tmp_path / f"r{k}"
        r = subprocess.run([sys.executable, "-m", "aekrunner.cli", "run",
                            str(ROOT / "courses" / "out_2010.aek"),
                            "--seed", "7", "--disturb", "default", "--time-limit", "20",
                            "--out", str(out), "--no-plots"], capture_output=True, text=True, cwd=ROOT,
                           timeout=300)
        assert r.returncode in (0, 1), r.stderr
        outs.append(out)
    for name in ("trace.csv", "events.jsonl"):
        assert (outs[0] / name).read_bytes() == (outs[1] / name).read_bytes(), name
    a, b = (json.loads((o / "summary.json").read_text()) for o in outs)
    a.pop("wall_time_s"); b.pop("wall_time_s"); a.pop("realtime_factor"); b.pop("realtime_factor")
    a.pop("task_stats"); b.pop("task_stats")
    assert a == b


def test_run_writes_every_output(tmp_path):
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "aekrunner.cli", "run", str(ROOT / "courses" / "in_2010.aek"),
                        "--time-limit", "5", "--out", str(out)], capture_output=True, text=True, cwd=ROOT,
                       timeout=300)
    assert r.returncode in (0, 1), r.stderr
    assert "result:" in r.stdout and "Traceback" not in r.stderr
    s = json.loads((out / "summary.json").read_text())
    for key in ("result", "in_garage", "lap_time_s", "sim_time_s", "wall_time_s", "seed", "sections_reached",
                "blocks", "max_localisation_error_mm", "pwm_saturation_pct"):
        assert key in s
    assert s["result"] in ("finished", "aborted", "timed_out", "fell", "collided", "error")
    header = (out / "trace.csv").read_text().splitlines()[0].split(",")
    assert {"t_ms", "true_x", "true_y", "x", "y", "pwm_left", "light_raw", "gyro"} <= set(header)
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    assert events[0]["type"] == "run_start"
    for png in ("trajectory.png", "signals.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_run_refuses_a_strategy_with_errors(tmp_path):
    f = tmp_path / "bad.aek"
    f.write_text('strategy "x"\nsection main { block "b" stop { } }\n', encoding="utf-8")
    r = subprocess.run([sys.executable, "-m", "aekrunner.cli", "run", str(f)], capture_output=True,
                       text=True, cwd=ROOT, timeout=60)
    assert r.returncode == 1 and "error[E502]" in r.stderr


_PROFILE_ROBOT = SimRobot(builtin_map("etrobo2010"), "out")


def _envelope(robot, x, y, c, s, tilts, step=0.05):
    """The wheel centre's resting height asked of the terrain point by point, every `step` mm
    across the rim and right under the centre: the highest of (surface + rim lift). (Under the
    centre too: the terrain holds its edges, so a centre exactly over a step's corner rests on
    that one point, which a grid that misses d = 0 never asks.)"""
    rho = robot.rim_radius_mm
    n = int(2 * rho / step)
    best = -1e9
    for d in [-rho + k * step for k in range(1, n)] + [0.0]:
        h = terrain_at(robot.map, x + d * c, y + d * s, tilts).height_mm
        best = max(best, h + math.sqrt(rho * rho - d * d) - rho)
    return best


@settings(max_examples=120, deadline=None)
@given(which=st.integers(0, 10), du=st.floats(-500, 1000), dv=st.floats(-300, 300),
       heading=st.floats(0, 360), tilt=st.sampled_from([None, -6.0, 0.0, 3.5]))
@example(which=1, du=0.0, dv=170.0, heading=1.0, tilt=None)  # the centre on the stairs' corner
def test_wheel_contact_is_the_pointwise_envelope_of_the_terrain(which, du, dv, heading, tilt):
    """The fast wheel-contact search finds the highest rest of the rim that asking the terrain
    point by point finds, on and around every slope, seesaw and stairs of the map."""
    robot = _PROFILE_ROBOT
    obstacles = [ob for ob in robot.map.obstacles if ob.kind in ("slope", "seesaw", "stairs")]
    (ox, oy), *_ = obstacles[which % len(obstacles)].box()
    x, y = ox + du, oy + dv
    tilts = {} if tilt is None else {name: tilt for name in robot.seesaws}
    c, s = math.cos(math.radians(heading)), math.sin(math.radians(heading))
    height, grade, curve, floor = robot.terrain.contact(x, y, c, s, robot._rim, tilts)
    dense = _envelope(robot, x, y, c, s, tilts)
    # the dense search may miss a corner's high side by up to a step, so the height by that
    # times the path's grade there (and a board's slant)
    assert dense - 1e-3 <= height <= dense + 0.05 * (abs(grade) + 0.2) + 1e-3
    assert curve in (0.0, -1.0 / robot.rim_radius_mm)


def test_the_rim_is_the_tyre_squashed_by_its_load():
    from aekrunner.sim.params import PlantParams

    p = PlantParams()
    assert p.wheel_load == pytest.approx((0.3 + 0.03) * 9.81)
    assert _PROFILE_ROBOT.rim_radius_mm == pytest.approx(40.0 - p.wheel_load / 5.0)
    soft = SimRobot(builtin_map("etrobo2010"), "out", plant=PlantParams(tyre_stiffness_n_per_mm=3.0))
    assert soft.rim_radius_mm == pytest.approx(40.0 - p.wheel_load / 3.0)


def test_wheel_contact_rolls_over_the_stairs_edge_on_the_arc_about_it():
    robot = _PROFILE_ROBOT
    rho = robot.rim_radius_mm
    stairs = next(ob for ob in robot.map.obstacles if ob.kind == "stairs")
    (ox, oy), *_ = stairs.box()
    h = math.radians(stairs.heading_deg)
    c, s = math.cos(h), math.sin(h)
    first = stairs.steps[0].height_mm
    touch = math.sqrt(rho * rho - (rho - first) ** 2)  # how far ahead the rim first meets the edge
    for ahead in (touch - 0.5, 20.0, 10.0, 1.0):
        height, grade, curve, floor = robot.terrain.contact(ox - ahead * c, oy - ahead * s, c, s,
                                                            robot._rim, {})
        assert height == pytest.approx(first - rho + math.sqrt(rho * rho - ahead * ahead), abs=1e-6)
        assert grade == pytest.approx(ahead / math.sqrt(rho * rho - ahead * ahead), rel=1e-6)
        assert curve == -1.0 / rho and floor == 0.0
    # short of the edge, on the floor; past it, on the step
    assert robot.terrain.contact(ox - (touch + 0.5) * c, oy - (touch + 0.5) * s, c, s, robot._rim,
                                 {}) == (0.0, 0.0, 0.0, 0.0)
    assert robot.terrain.contact(ox + 5 * c, oy + 5 * s, c, s, robot._rim, {}) == (first, 0.0, 0.0, 0.0)
    # the path's slope where the rim meets the edge: the static push F/W = sqrt(h(2r-h))/(r-h)
    assert touch / (rho - first) == pytest.approx(math.sqrt(first * (2 * rho - first)) / (rho - first))
