"""Areas for diagonals and curves: a turned rectangle, and a stretch of the course's line.

What is checked: a turned rectangle holds exactly the points that, turned back, lie in the
rectangle (a property); a stretch `along A .. B` holds the line's own points between A and B and
none well beyond, with points as ends meaning the line's nearest place; the runtime's compiled
test of a polygon agrees with the plan's; fmt round-trips both; lint sees the line in a stretch
(no L027) and a turned rectangle away from the line (L027); a run ends a trace on a stretch at
the length it says; the viewer draws them.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from aekrunner import plan as P
from aekrunner.common import load_strategy
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.fmt import format_strategy
from aekrunner.field import PolygonArea, RectArea, turned_rect
from aekrunner.runtime.geometry import Region

LIGHT = "light {\n  white 505\n  black 699\n}\n"
HEAD = 'strategy "s"\ncourse etrobo2010 out\n'


def area_of(written: str) -> P.Area:
    item = load_strategy("s.aek", HEAD + LIGHT + 'section start {\n  block "a" trace left {\n'
                         f"    speed 50\n    pd    1.0 1.0\n    until area {written} -> finish\n"
                         "  }\n}\n")
    assert item.ok, item.diagnostics
    block = compile_plan(item.checked).items[0]
    return block.conditions[0].area


coords = st.floats(-3000, 3000, allow_nan=False)


@given(x=coords, y=coords, angle=st.floats(-360, 360))
def test_a_turned_rectangle_holds_what_turned_back_lies_in_the_rectangle(x, y, angle):
    rect = RectArea(-400.0, -100.0, 600.0, 300.0)  # centre (100, 100)
    turned = turned_rect(rect, angle)
    c, s = math.cos(math.radians(-angle)), math.sin(math.radians(-angle))
    bx, by = 100 + (x - 100) * c - (y - 100) * s, 100 + (x - 100) * s + (y - 100) * c
    margin = 1e-6 * 1000  # on an edge either answer is right
    if min(bx + 400, 600 - bx, by + 100, 300 - by) > margin:
        assert turned.contains(x, y)
    elif min(bx + 400, 600 - bx, by + 100, 300 - by) < -margin:
        assert not turned.contains(x, y)


@given(x=coords, y=coords, angle=st.floats(-360, 360))
def test_the_runtimes_polygon_test_is_the_plans(x, y, angle):
    area = turned_rect(RectArea(-400.0, -100.0, 600.0, 300.0), angle)
    assert Region(area).contains(x, y) == area.contains(x, y)


def test_a_rotated_rect_in_the_plan_is_the_turned_rectangle():
    area = area_of("rect (1400 mm, 3300 mm) .. (1500 mm, 3500 mm) rotated 30 deg")
    assert area == turned_rect(RectArea(1400.0, 3300.0, 1500.0, 3500.0), 30.0)
    assert area_of("rect (1400 mm, 3300 mm) .. (1500 mm, 3500 mm) rotated 0 deg").contains(1450, 3400)


def _line():
    from aekrunner.common import MapRef
    from aekrunner.run.places import course_line

    return course_line(MapRef("etrobo2010").load().line_of("out"))


def test_a_stretch_holds_the_lines_points_between_its_ends_and_none_far_beyond():
    line = _line()
    band = area_of("along 2.4 m .. 2.6 m")
    assert isinstance(band, PolygonArea)
    for p in range(2405, 2596, 10):  # inside: on the end edges either answer is right
        assert band.contains(*line.point_at(float(p))), p
    for p in (2300.0, 2700.0, 5000.0):
        assert not band.contains(*line.point_at(p)), p


def test_a_stretch_on_a_curve_follows_the_curve():
    line = _line()
    loop = line.progress_of(207.0, 3475.0)  # the top of the loop's circle (centre (207, 3375), r 100)
    band = area_of(f"along {loop - 60:.1f} mm .. {loop + 60:.1f} mm wide 40 mm")
    for d in range(-50, 51, 10):
        assert band.contains(*line.point_at(loop + d)), d
    assert not band.contains(207.0, 3375.0)  # the circle's centre, 100 mm inside the curve


def test_points_as_ends_mean_the_lines_nearest_place():
    line = _line()
    by_points = area_of("along (2000 mm, 3300 mm) .. (1800 mm, 3500 mm)")
    p0, p1 = line.progress_of(2000.0, 3300.0), line.progress_of(1800.0, 3500.0)
    assert by_points == line.band(p0, p1, 200.0)
    assert area_of("along map.O .. 3.2 m") == line.band(line.progress_of(1750.0, 3405.0), 3200.0, 200.0)


@pytest.mark.parametrize(("written", "code", "words"), [
    ("along 2.6 m .. 2.4 m", "E401", "runs from 2600 mm to 2400 mm"),
    ("along 2.4 m .. 99 m", "E401", "of the line, which has 0 mm to"),
    ("along 2.4 m .. 2.6 m wide 0 mm", "E401", "`wide` must be above 0"),
    ("along 2.4 s .. 2.6 m", "E301", "a place along the line"),
    ("along NOPE .. 2.6 m", "E201", "unknown name `NOPE`"),  # once, not once per look
    ("rect (1 mm, 1 mm) .. (5 mm, 5 mm) rotated 3 mm", "E301", "the rectangle's rotation"),
])
def test_a_stretch_or_a_turn_that_cannot_be_is_one_error(written, code, words):
    item = load_strategy("s.aek", HEAD + LIGHT + 'section start {\n  block "a" trace left {\n'
                         f"    speed 50\n    pd    1.0 1.0\n    until area {written} -> finish\n"
                         "  }\n}\n")
    (d,) = [d for d in item.diagnostics if d.is_error]
    assert d.code == code and words in d.summary, d


def test_a_stretch_without_a_map_is_E215():
    loaded = load_strategy(
        "s.aek", 'strategy "s"\n' + LIGHT + 'section start {\n  block "a" trace left {\n'
        "    speed 50\n    pd    1.0 1.0\n    until area along 1 m .. 2 m -> finish\n  }\n}\n")
    assert [d.code for d in loaded.diagnostics] == ["E215"]


def test_fmt_round_trips_both():
    text = (HEAD + "\n" + LIGHT + '\nsection start {\n  block "a" trace left {\n    speed 50\n'
            "    pd    1.0 1.0\n    until {\n      area along map.O .. 3.2 m wide 100 mm\n"
            "      area rect (1 mm, 1 mm) .. (5 mm, 5 mm) rotated 45 deg -> finish\n    }\n  }\n}\n")
    item = load_strategy("s.aek", text)
    assert item.ok, item.diagnostics
    assert format_strategy(item.strategy) == text


def test_lint_sees_the_line_in_a_stretch_and_not_in_a_far_turned_rectangle():
    from aekrunner.dsl.lint import lint_loaded
    from aekrunner.run.mapfacts import map_facts

    def codes(written: str) -> set[str]:
        item = load_strategy("s.aek", HEAD + LIGHT + 'section start {\n  block "a" trace left {\n'
                             f"    speed 50\n    pd    1.0 1.0\n    until {{\n      area {written}\n"
                             '      time 20 s -> abort "lost"\n    }\n  }\n  finish\n}\n')
        assert item.ok, item.diagnostics
        facts, _ = map_facts(item.strategy, "s.aek")
        return {d.code for d in lint_loaded(item, facts)}

    assert "L027" not in codes("along 2.4 m .. 2.6 m")
    assert "L027" in codes("rect (2500 mm, 1800 mm) .. (2700 mm, 2000 mm) rotated 30 deg")


def test_a_trace_ends_on_a_stretch_where_it_says():
    from aekrunner.run.dryrun import dry_run

    item = load_strategy("s.aek", HEAD + LIGHT + 'section start {\n  block "a" trace left {\n'
                         "    speed 50\n    pd    1.0 5.0\n    until area along 1.0 m .. 1.2 m -> finish\n"
                         "  }\n}\n")
    run = dry_run(item, seed=1, disturbance="none", time_limit_s=30)
    s = run.summary
    assert s["result"] == "finished" and s["blocks"][0]["fired"].startswith("area along")
    x = run.robot.plant.x_mm
    start_x = _line().point_at(0.0)[0]
    assert 900 <= start_x - x <= 1150  # the top straight runs west: about 1 m on from the start


def test_the_viewer_draws_a_turned_rectangle_as_a_polygon():
    from aekrunner.viewer.shapes import shapes_svg

    item = load_strategy("s.aek", HEAD + LIGHT + 'section start {\n  block "a" trace left {\n'
                         "    speed 50\n    pd    1.0 1.0\n    until area rect (1400 mm, 3300 mm) .. "
                         "(1500 mm, 3500 mm) rotated 30 deg -> finish\n  }\n}\n")
    svg = shapes_svg(compile_plan(item.checked), 3640.0)
    assert svg.count("<polygon") == 1
