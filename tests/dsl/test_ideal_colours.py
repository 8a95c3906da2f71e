"""The ideal run on a colour map (dsl/ideal.py's Paint, run/mapfacts.py): the built-in
`lr_practice` field's green mat, white bands and coloured circles, read as the `color` end
condition names them, with the hue only for a strategy that reads the colour sensor."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest

from aekrunner import plan as P
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.diagnostics import Reporter
from aekrunner.dsl.ideal import Colour, Paint
from aekrunner.dsl.lint import lint_loaded
from aekrunner.dsl.load import load
from aekrunner.dsl.rules import LintContext
from aekrunner.dsl.symbols import Values
from aekrunner.run.mapfacts import colour_of, facts_of, map_facts
from aekrunner.run.robotfacts import robot_facts
from aekrunner.sim.maps import builtin_map

HEADER = 'strategy "t"\ncourse lr_practice l\n'
LIGHT = "light { white 94 black 6 }\n"
# L starts at (1200, 700) heading +x on its bottom straight; the blue circle (r 45 mm) sits on
# the line at (1500, 700); the white band reaches 160 mm either side of the line; the sensor is
# 70 mm ahead of the axle
GUARDED = '    time 9 s -> abort } }\n  block "s" stop { until time 1 s -> finish }\n}'


def _load(body: str):
    loaded = load("t.aek", HEADER + body)
    assert loaded.ok, loaded.diagnostics
    facts, why = map_facts(loaded.strategy, "t.aek")
    assert facts is not None, why
    return loaded, facts


def _codes(body: str) -> list[tuple[str, int]]:
    loaded, facts = _load(body)
    return [(d.code, d.span.line) for d in lint_loaded(loaded, facts, robot=robot_facts())]


def _runs(body: str):
    loaded, facts = _load(body)
    ctx = LintContext(checked=loaded.checked, plan=compile_plan(loaded.checked), map=facts,
                      values=Values(loaded.checked.symbols, Reporter()))
    return ctx.ideal_runs()


def _step(body: str, name: str):
    [run] = _runs(body)
    return next(s for s in run.steps if s.block.name == name)


# ---- the names of the map's colours ------------------------------------------------------------


@pytest.mark.parametrize(("colour", "seen"), [
    ("#4db85e", Colour("black", "green")),  # the mat: reflectance 0.464, under the 0.48 midpoint
    ("#e6e6e6", Colour("white", None)),  # the band: no saturation, no hue
    ("#1e50c8", Colour("black", "blue")),
    ("#dc2828", Colour("black", "red")),
    ("#f0d214", Colour("white", "yellow")),
    ("#101010", Colour("black", None)),  # too dark for a hue
])
def test_the_lr_practice_colours_read_by_hue_and_by_reflection(colour, seen):
    assert colour_of(colour, 0.90, 0.06) == seen


def test_a_reflection_between_the_thresholds_reads_gray_when_the_map_has_gray():
    assert colour_of("#7a7a7a", 0.90, 0.06) == Colour("black", None)
    assert colour_of("#7a7a7a", 0.90, 0.06, 0.48) == Colour("gray", None)
    assert colour_of("#7a7a7a", 0.90, 0.06, 0.95) == Colour("black", None)  # a gray out of order


def test_the_map_facts_paint_the_mat_the_bands_and_the_circles_in_paint_order():
    paint = facts_of(builtin_map("lr_practice")).paint
    assert paint is not None and paint.mat == Colour("black", "green")
    assert [(a.name, a.colour, a.over_line) for a in paint.areas][:3] == [
        ("l band", Colour("white"), False), ("r band", Colour("white"), False),
        ("l blue", Colour("black", "blue"), True)]
    for rgb, mat, band, line, blue in ((False, "black", "white", "black", "black"),
                                       (True, "green", "white", "black", "blue")):
        assert paint.color(1200.0, 1000.0, rgb) == mat
        assert paint.color(1200.0, 850.0, rgb) == band  # 150 mm off the line, inside the band
        assert paint.color(1200.0, 865.0, rgb) == mat  # 165 mm off it: the mat
        assert paint.color(1200.0, 705.0, rgb) == line  # the line over the band
        assert paint.color(1500.0, 700.0, rgb) == blue  # the circle over the line
    assert paint.color(700.0, 1340.0, True) == "yellow"
    assert paint.color(700.0, 1340.0) == "white"  # yellow reflects like the white band


def test_a_white_floor_map_keeps_its_paint():
    paint = facts_of(builtin_map("etrobo2010")).paint
    assert paint is not None and paint.mat == Colour() and paint.areas == ()
    assert Paint().color(0.0, 0.0, True) == "white"


# ---- the ideal run on it ---------------------------------------------------------------------


def test_a_straight_until_blue_over_the_circle_is_not_l041_and_one_that_misses_it_is():
    crosses = (LIGHT + 'section main {\n  block "b" straight { speed 30 until { color blue\n'
               + GUARDED)
    assert [c for c in _codes(crosses) if c[0] == "L041"] == []
    step = _step(crosses, "b")
    assert isinstance(step.way.condition, P.ColorEnd)
    # the sensor meets the circle's edge at x 1455, the axle 70 mm behind it
    assert 1385.0 - 1e-6 <= step.end.x <= 1385.0 + 4.0 and step.end.y == pytest.approx(700.0)
    misses = (LIGHT + 'section main {\n  block "t" turn to 90 deg { speed 30 }\n'
              '  block "b" straight { speed 30 until { color blue\n' + GUARDED)
    assert "L041" in {code for code, _ in _codes(misses)}


def test_a_navigate_until_blue_over_the_circle_is_not_l041_and_one_beside_it_is():
    way = (LIGHT + 'section main {\n  block "b" navigate to %s { speed 30 pd 1 1\n'
           '    until { color blue\n' + GUARDED)
    assert [c for c in _codes(way % "(1600 mm, 700 mm)") if c[0] == "L041"] == []
    assert "L041" in {code for code, _ in _codes(way % "(1200 mm, 1300 mm)")}


TURN = (LIGHT + 'section main {\n  block "n" navigate to (1500 mm, 770 mm) { speed 30 pd 1 1\n'
        '    until { area circle (1500 mm, 770 mm) r 20 mm\n    time 9 s -> abort } }\n'
        '  block "t" turn by %s { speed 30 until color blue }\n'
        '  block "b" straight { speed 30 until { color blue\n' + GUARDED)


def test_a_turn_until_blue_stops_where_its_sensor_sweeps_onto_the_circle():
    """Near (1500, 770), 70 mm above the circle's centre, facing about 13 deg and turning right:
    the turn ends where the sensor, 70 mm ahead, reaches the circle's edge (to the 2 deg of the
    sampling); the drive after it starts on blue."""
    step = _step(TURN % "-120 deg", "t")
    assert isinstance(step.way.condition, P.ColorEnd)

    def on_blue(heading: float) -> bool:
        sx, sy = step.start.sensor(70.0) if heading is None else replace(
            step.start, heading=heading).sensor(70.0)
        return math.hypot(sx - 1500.0, sy - 700.0) <= 45.0

    assert 30.0 < step.way.lo < 90.0
    assert on_blue(step.start.heading - step.way.lo)
    assert not on_blue(step.start.heading - step.way.lo + 2.0)
    assert [c for c in _codes(TURN % "-120 deg") if c[0] == "L041"] == []
    # turning left, away from the circle, the turn ends on its goal and the drive misses blue
    away = _step(TURN % "60 deg", "t")
    assert away.way.condition is None
    assert "L041" in {code for code, _ in _codes(TURN % "60 deg")}


GREEN = (LIGHT + 'section main {\n  block "t" turn to 90 deg { speed 30 }\n'
         '  block "b" straight { speed 30 until { color %s\n' + GUARDED)


def test_the_green_mat_reads_black_without_the_colour_sensor_and_green_with_it():
    """Heading +y from the start, the sensor leaves the band 160 mm off the line, when the axle
    is at y 790: there the mat reads black by its reflection (no `gray` calibrated), and green
    to a strategy that reads the colour sensor, which then meets black only at the next line."""
    black = _step(GREEN % "black", "b")
    assert 790.0 - 1e-6 <= black.end.y <= 794.0 + 1e-6
    green = _step(GREEN % "green", "b")
    assert 790.0 - 1e-6 <= green.end.y <= 794.0 + 1e-6
    both = _step(GREEN % "black\n    color green for 1 -> \"s\"", "b")
    assert isinstance(both.way.condition, P.ColorEnd) and both.way.condition.color == "green"
    rgb = GREEN.replace(LIGHT, "light { white 94 black 6 saturation 35 %% }\n")
    far = _step(rgb % "black", "b")  # reads the colour sensor: the mat is green, not black
    [black_end] = [e for e in far.ends if isinstance(e.condition, P.ColorEnd)]
    assert black_end.lo > 1300.0  # only at the line of the lap's S-bend, at its top


# ---- a trace until a hue: the circle over the line ------------------------------------------

SAMPLE = (Path(__file__).resolve().parents[2] / "courses" / "spike_sample.aek").read_text(encoding="utf-8")


def _sample_codes(text: str) -> list[tuple[str, int]]:
    loaded = load("spike_sample.aek", text)
    assert loaded.ok, loaded.diagnostics
    facts, why = map_facts(loaded.strategy, "spike_sample.aek")
    assert facts is not None, why
    return [(d.code, d.span.line) for d in lint_loaded(loaded, facts, robot=robot_facts())]


def test_a_trace_until_blue_ends_where_the_line_enters_the_circle():
    step = _step(LIGHT + 'section main {\n  block "b" trace left { speed 30 pd 1 1 target 50 %\n'
                 '    until { color blue\n' + GUARDED, "b")
    assert isinstance(step.way.condition, P.ColorEnd)
    assert 1455.0 - 1e-6 <= step.end.x <= 1455.0 + 4.0 and step.end.y == pytest.approx(700.0)


def test_the_samples_ideal_run_walks_the_whole_lap():
    loaded, facts = _load(SAMPLE.split("course lr_practice l\n", 1)[1])
    ctx = LintContext(checked=loaded.checked, plan=compile_plan(loaded.checked), map=facts,
                      values=Values(loaded.checked.symbols, Reporter()))
    (run,) = ctx.ideal_runs()
    assert [s.block.name for s in run.steps][-2:] == ["into the goal", "stop"]
    assert _sample_codes(SAMPLE) == []


@pytest.mark.parametrize(("edit", "line_of"), [
    # a colour that no circle ahead has: the guard ends the block, as the dry run's abort does
    (("color red for 2", "color green for 2"), 'distance 2300 mm -> abort "missed the red circle"'),
    # the blue circle lies behind the robot: only next lap, beyond the guard
    (("color yellow for 2  # through the gate, down the left-hand straight", "color blue for 2"),
     'distance 3800 mm -> abort "missed the yellow circle"'),
])
def test_a_trace_until_a_colour_it_never_meets_is_l041(edit, line_of):
    text = SAMPLE.replace(*edit)
    line = text.splitlines().index(next(x for x in text.splitlines() if line_of in x)) + 1
    assert ("L041", line) in _sample_codes(text)
