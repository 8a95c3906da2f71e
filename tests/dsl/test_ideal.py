"""The plan's ideal run (dsl/ideal.py): what the paint looks like, where a path meets an area or a
colour, which end fires first, and the runs of the shipped strategies."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from dsl_helpers import check_text
from hypothesis import given
from hypothesis import strategies as st

from aekrunner import plan as P
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.courseline import CourseLine
from aekrunner.dsl.diagnostics import Reporter
from aekrunner.dsl.ideal import (
    FAST,
    REACH_MM,
    SLOW,
    End,
    LineTrack,
    Paint,
    Ray,
    World,
    _first,
    outcomes,
)
from aekrunner.dsl.lint import lint_loaded
from aekrunner.dsl.load import load
from aekrunner.dsl.rules import LintContext
from aekrunner.dsl.symbols import Values
from aekrunner.field import CircleArea, PolygonArea, RectArea
from aekrunner.run.mapfacts import map_facts

ROOT = Path(__file__).resolve().parents[2]
LINE = CourseLine(((0.0, 0.0, 500.0), (2000.0, 2000.0, 500.0)), closed=False)
MARKER = PolygonArea(((1200.0, 425.0), (1300.0, 425.0), (1300.0, 575.0), (1200.0, 575.0)))
PAINT = Paint((LINE,), ((500.0, 800.0, 100.0),), (("gray", MARKER),))
WORLD = World(LINE, PAINT, 2000.0, 1000.0, (0.0, 500.0, 0.0), 3.0)


def test_the_paint_is_black_on_the_line_and_the_ring_gray_on_a_marker_white_elsewhere():
    assert PAINT.color(700.0, 500.0) == "black"
    assert PAINT.color(700.0, 509.0) == "black" and PAINT.color(700.0, 511.0) == "white"
    assert PAINT.color(1250.0, 500.0) == "gray"  # the marker hides the line
    assert PAINT.color(500.0, 900.0) == "black"  # on the ring
    assert PAINT.color(500.0, 800.0) == "white"  # inside it


@given(st.floats(600.0, 1000.0), st.floats(-190.0, 190.0))
def test_a_drive_towards_the_line_sees_black_where_its_sensor_reaches_the_line(y0, x0):
    """Heading south from y0 above the line (its centre at y 500, 20 mm wide): the sensor, 70 mm
    ahead, reaches the line's edge (y 510) after y0 - 70 - 510 mm, to the 4 mm of the sampling."""
    ray = Ray(1000.0 + x0, y0, 270.0, 2000.0)  # clear of the ring and of the marker
    s = ray.first(WORLD, "black", 2000.0)
    expected = max(y0 - 70.0 - 510.0, 0.0)
    assert expected - 1e-6 <= s <= expected + 4.0 + 1e-6


@given(st.floats(0.0, 1500.0), st.floats(1.0, 400.0))
def test_a_trace_reaches_an_area_where_the_line_enters_it_or_first_comes_within_reach(start, ahead):
    """An area across the line `ahead` mm on is reached where the line enters it; one beside the
    line, 20 mm off it, REACH_MM before its edge (the estimate's room); one behind on an open
    line, never."""
    track = LineTrack(LINE, start)
    x = start + ahead
    if x + 50.0 > 2000.0:
        return
    assert track.area(RectArea(x, 400.0, x + 50.0, 600.0)) == pytest.approx(ahead, abs=1e-6)
    if ahead > REACH_MM:
        beside = RectArea(x, 520.0, x + 50.0, 600.0)
        assert track.area(beside) == pytest.approx(ahead - REACH_MM, abs=1e-6)
    if start > 200.0:
        behind = RectArea(0.0, 400.0, start - REACH_MM - 60.0, 600.0)
        assert track.area(behind) == math.inf


def test_a_trace_inside_its_area_ends_at_once_and_a_lap_comes_round_to_one_behind():
    lap = CourseLine(((0.0, 0.0, 0.0), (1000.0, 1000.0, 0.0), (2000.0, 0.0, 0.0)), closed=True)
    assert LineTrack(lap, 500.0).area(CircleArea(500.0, 0.0, 20.0)) == 0.0
    # 200 mm behind the start, past x 300 on the way out: reached on the way back, at progress
    # 1690, where the line enters the circle round x 300
    assert LineTrack(lap, 500.0).area(CircleArea(300.0, 0.0, 10.0)) == pytest.approx(1690 - 500)


def _time(ms: float, lo: float, hi: float) -> End:
    return End(P.TimeEnd(None, f"time {ms} ms", 1, ms), lo, hi)


def _distance(mm: float) -> End:
    return End(P.DistanceEnd(None, f"distance {mm} mm", 1, mm), mm, mm)


@given(st.floats(1.0, 5000.0), st.floats(1.0, 5000.0), st.floats(0.0, 500.0))
def test_a_time_end_fires_first_only_when_it_surely_does(lo, distance, slack):
    timed, exact = _time(1000, lo, lo * FAST / SLOW), _distance(distance)
    first = _first([exact, timed], slack)
    if timed.hi < distance - slack:
        assert first is timed
    else:
        assert first is exact


def _decision(*cases: tuple[P.Expr, int]) -> P.Decision:
    return P.Decision(0, "s", "d", tuple(P.Case(e, P.Branch(i, label=f"to{i}")) for e, i in cases),
                      P.Branch(9, label="otherwise"), 1)


def test_a_decision_goes_otherwise_only_when_some_detection_leaves_every_case_false():
    a, b = P.Obs("a"), P.Obs("b")
    every = _decision((P.And(a, b), 1), (P.And(a, P.Not(b)), 2), (P.And(P.Not(a), b), 3),
                      (P.Not(P.Or(a, b)), 4))
    assert sorted(i for i, _ in outcomes(every)) == [1, 2, 3, 4]
    some = _decision((a, 1))
    assert sorted(i for i, _ in outcomes(some)) == [1, 9]


def _runs(name: str):
    loaded = load(str(ROOT / "courses" / name))
    facts, _ = map_facts(loaded.strategy, str(ROOT / "courses" / name))
    ctx = LintContext(checked=loaded.checked, plan=compile_plan(loaded.checked), map=facts,
                      values=Values(loaded.checked.symbols, Reporter()))
    return ctx.ideal_runs()


def test_the_out_strategys_ideal_run_parks_in_the_garage():
    [run] = _runs("out_2010.aek")
    assert run.outcome == "finish" and all(s.failure is None for s in run.steps)
    last = run.steps[-1]
    assert last.block.name == "停止" and RectArea(3350, 1873, 3650, 2153).contains(last.end.x, last.end.y)
    sections = [s.block.section for s in run.steps]
    assert list(dict.fromkeys(sections)) == ["start", "seesaw", "left_side", "stairs", "garage"]


def test_the_in_strategy_has_one_ideal_run_per_enigma_route_and_each_parks():
    runs = _runs("in_2010.aek")
    assert sorted(r.choices[0].split(": ")[1] for r in runs) == [
        "route_back", "route_circle", "route_south", "route_straight"]
    for run in runs:
        assert run.outcome == "finish", run.choices
        assert {s.block.section for s in run.steps} >= {"start", "enigma", "bottom"}
        last = run.steps[-1]
        assert last.block.name == "停止"


def test_a_navigate_to_a_far_hostile_aim_ends_the_walk_and_lint_answers():
    """The farthest aim and the widest turn the language takes (100 m, 3600 deg): the walk
    samples at most RAY_MM of a way and one full turn of a sweep."""
    from test_lint import FACTS

    loaded = check_text('light { white 400 black 800 }\nsection main {\n'
                        '  block "t" turn by 3600 deg { speed 30 until color gray }\n'
                        '  block "b" navigate to (100 m, 0 mm) { speed 30 pd 1 1\n'
                        '    until { color black\n    time 9 s -> abort } }\n'
                        '  block "s" stop { until time 1 s -> finish }\n}')
    assert loaded.ok
    codes = {d.code for d in lint_loaded(loaded, FACTS)}
    assert "L003" in codes  # the aim is off the field; lint answered
