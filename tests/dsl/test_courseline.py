"""The course line that lint sees (dsl/courseline.py, filled by run/mapfacts.py): progress from the
robot's start, and the exact stretches and nearest points that rules L027 and L028 rely on."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aekrunner.dsl.courseline import CourseLine, nearest, stretches
from aekrunner.field import CircleArea, RectArea
from aekrunner.run.mapfacts import facts_of
from aekrunner.run.places import course_line
from aekrunner.sim import maps

MAP = maps.builtin_map("etrobo2010")
LINES = facts_of(MAP).courses


@pytest.mark.parametrize("side", ["in", "out"])
def test_a_lap_is_cut_open_at_the_robots_start(side):
    course = MAP.line_of(side)
    line = LINES[side]
    assert line.closed
    start = (course.start.x_mm, course.start.y_mm)
    assert line.points[0] == (0.0, *start) and line.points[-1] == (course.length_mm, *start)
    assert line.length_mm == pytest.approx(course.length_mm)
    assert all(a[0] < b[0] for a, b in zip(line.points, line.points[1:]))
    # each point's progress is its distance along the line from the start
    s0, _ = course.nearest(*start)
    for p, x, y in line.points[1:-1:50]:
        assert math.dist(course.at(s0 + p)[:2], (x, y)) < 1e-6


def _course(course: maps.Course, **changes) -> maps.Course:
    """A new course like ``course`` (validated afresh: a copy would keep its cached offsets)."""
    data = course.model_dump()
    data.update({k: [seg.model_dump() for seg in v] if k == "segments" else v for k, v in changes.items()})
    return maps.Course.model_validate(data)


def test_progress_counts_from_the_start_wherever_the_chain_begins():
    # the same lap with its chain of segments beginning elsewhere: the same progress
    course = MAP.line_of("out")
    rolled = _course(course, segments=[*course.segments[3:], *course.segments[:3]])
    a, b = course_line(course), course_line(rolled)
    for p in range(0, int(a.length_mm), 997):
        assert math.dist(a.point_at(p), b.point_at(p)) < 1.0


def test_an_open_line_keeps_the_part_behind_the_start():
    course = _course(MAP.line_of("out"), closed=False)
    line = course_line(course)
    assert not line.closed and line.points[0][0] == 0.0  # the chain begins at the start
    moved = _course(course, start={"x_mm": 4000.0, "y_mm": 3405.0, "heading_deg": 180.0})
    assert course_line(moved).points[0][0] == pytest.approx(-800.0)


def _dense(line: CourseLine, step: float = 2.0):
    """(progress, x, y) about every `step` mm along the line, and at every point of it."""
    for p0, x0, y0, p1, x1, y1 in line.segments():
        n = max(1, math.ceil((p1 - p0) / step))
        for k in range(n + 1):
            t = k / n
            yield p0 + t * (p1 - p0), x0 + t * (x1 - x0), y0 + t * (y1 - y0)


def _grown(area, grow: float):
    if isinstance(area, CircleArea):
        return CircleArea(area.cx, area.cy, area.r + grow)
    return RectArea(min(area.x1, area.x2) - grow, min(area.y1, area.y2) - grow,
                    max(area.x1, area.x2) + grow, max(area.y1, area.y2) + grow)


areas = st.one_of(
    st.builds(RectArea, st.integers(0, 5460), st.integers(0, 3640), st.integers(0, 5460),
              st.integers(0, 3640)),
    st.builds(CircleArea, st.integers(0, 5460), st.integers(0, 3640), st.integers(1, 600)))


@settings(max_examples=60, deadline=None)
@given(area=areas, side=st.sampled_from(["in", "out"]), grow=st.sampled_from([0.0, 50.0]))
def test_stretches_are_exactly_where_the_line_is_in_the_area(area, side, grow):
    line = LINES[side]
    found = stretches(line, area, grow)
    assert all(a <= b for a, b in found) and all(b1 < a2 for (_, b1), (a2, _) in zip(found, found[1:]))
    big = _grown(area, grow)
    for p, x, y in _dense(line):
        inside = any(a - 1e-6 <= p <= b + 1e-6 for a, b in found)
        if big.contains(x, y):
            assert inside
        elif inside:  # only at the edge, where a sample falls between the crossing and the next
            assert _grown(area, grow + 1.0).contains(x, y)


@settings(max_examples=60, deadline=None)
@given(area=areas, side=st.sampled_from(["in", "out"]))
def test_nearest_is_the_least_distance_from_the_line(area, side):
    line = LINES[side]
    if stretches(line, area):
        return  # for areas that the line does not meet
    d, p, x, y = nearest(line, area)
    assert math.dist(line.point_at(p), (x, y)) < 1e-6
    # of points equally near to 0.1 mm it names the first along the line
    assert d <= min(_distance(sx, sy, area) for _, sx, sy in _dense(line, 5.0)) + 0.1


def _distance(x: float, y: float, area) -> float:
    if isinstance(area, CircleArea):
        return max(math.hypot(x - area.cx, y - area.cy) - area.r, 0.0)
    dx = max(min(area.x1, area.x2) - x, 0.0, x - max(area.x1, area.x2))
    dy = max(min(area.y1, area.y2) - y, 0.0, y - max(area.y1, area.y2))
    return math.hypot(dx, dy)
