"""Each lint rule: a case that triggers it (code, line, column) and a close case that stays quiet."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from dsl_helpers import check_text
from hypothesis import given, settings
from hypothesis import strategies as st

from aekrunner import plan as P
from aekrunner.dsl.courseline import CourseLine
from aekrunner.dsl.ideal import Paint
from aekrunner.dsl.lint import ConfigError, LintConfig, find_config, lint_loaded
from aekrunner.dsl.rules import RULES, MapFacts
from aekrunner.dsl.validate import GAINS_FIT_MM
from aekrunner.field import PolygonArea, RectArea
from aekrunner.run.robotfacts import robot_facts

ROOT = Path(__file__).resolve().parents[2]
LIGHT = "light { white 400 black 800 gray 600 }\n"
# a 2000 x 1000 field whose OUT line runs along y = 500 towards +x from the start at x = 0, with a
# garage above its end
# and a gray marker over the line at x 1200..1300 (the ideal run's rules, L041..L045)
LINE = CourseLine(((0.0, 0.0, 500.0), (2000.0, 2000.0, 500.0)), closed=False)
FACTS = MapFacts("test", 2000, 1000, {"out": [(x, 500.0, 0.0) for x in range(0, 2001, 20)]},
                 {"out": RectArea(1800, 600, 1950, 800)},
                 courses={"out": LINE}, starts={"out": (0.0, 500.0, 0.0)},
                 garage_doors={"out": "-y"},
                 paint=Paint((LINE,), markers=(("gray", PolygonArea(((1200.0, 425.0), (1300.0, 425.0),
                                                                     (1300.0, 575.0), (1200.0, 575.0)))),)))


ROBOT = robot_facts()  # as `aek lint` has it


def findings(body: str, facts: MapFacts | None = FACTS):
    loaded = check_text(body)
    assert loaded.ok, loaded.diagnostics
    return [(d.code, d.span.line, d.span.column) for d in lint_loaded(loaded, facts, robot=ROBOT)]


STOP = 'section main {\n  block "b" stop { until time 1 s }\n}'

# the ideal run (L041): trace to x 300, turn north, and drive until an area (%s)
IDEAL = (LIGHT + 'section main {\n  block "a" trace left { speed 50 pd 1 1\n'
         '    until { area rect (300 mm, 400 mm) .. (400 mm, 600 mm)\n    time 9 s -> abort } }\n'
         '  block "t" turn to 90 deg { speed 30 }\n'
         '  block "n" straight { speed 30 until { area %s\n'
         '    time 9 s -> abort } }\n  block "s" stop { until time 1 s -> finish }\n}')
# L043: trace to an area at x %s, then navigate into the garage (x 1800..1950, y 600..800; its door,
# y 600, faces -y): from x 1650 the way runs through its west wall, from x 1870 through the door
INTO_GARAGE = (LIGHT + 'section main {\n  block "a" trace left { speed 50 pd 1 1\n'
               '    until { area rect (%s, 400 mm) .. (1880 mm, 600 mm)\n    time 20 s -> abort } }\n'
               '  block "in" navigate to (1875 mm, 700 mm) { speed 30 pd 1 1\n'
               '    until { area rect (1850 mm, 650 mm) .. (1900 mm, 750 mm)\n    time 9 s -> abort } }\n'
               '  block "s" stop { until time 1 s -> finish }\n}')
# L046: trace to x 450, drive 30 mm north of the line, and trace its %s edge (left: the north)
SIDE = (LIGHT + 'section main {\n  block "a" trace left { speed 50 pd 1 1\n'
        '    until { area rect (500 mm, 400 mm) .. (600 mm, 600 mm)\n    time 9 s -> abort } }\n'
        '  block "t" turn to 90 deg { speed 30 }\n'
        '  block "u" straight { speed 30 until { distance 30 mm\n    time 9 s -> abort } }\n'
        '  block "v" turn to 0 deg { speed 30 }\n'
        '  block "w" straight { speed 30 until { distance 100 mm\n    time 9 s -> abort } }\n'
        '  block "j" %s { speed 20 pd 1 1 until { distance 200 mm\n    time 9 s -> abort } }\n'
        '  block "s" stop { until time 1 s -> finish }\n}')
# L047: trace to x 950, then navigate back to x 300 (%s: a turn to face it first)
BEHIND_AIM = (LIGHT + 'section main {\n  block "a" trace left { speed 50 pd 1 1\n'
              '    until { area rect (1000 mm, 400 mm) .. (1100 mm, 600 mm)\n    time 9 s -> abort } }\n'
              '%s  block "back" navigate to (300 mm, 500 mm) { speed 30 pd 1 1\n'
              '    until { area circle (300 mm, 500 mm) r 40 mm\n    time 9 s -> abort } }\n'
              '  block "s" stop { until time 1 s -> finish }\n}')
# L044: 100 mm north of the line, turn to %s, find the line, and trace it: square on at 270 deg
SQUARE_JOIN = (LIGHT + 'section main {\n  block "a" trace left { speed 50 pd 1 1\n'
               '    until { area rect (500 mm, 400 mm) .. (600 mm, 600 mm)\n    time 9 s -> abort } }\n'
               '  block "t" turn to 90 deg { speed 30 }\n'
               '  block "u" straight { speed 30 until { distance 100 mm\n    time 9 s -> abort } }\n'
               '  block "v" turn to %s { speed 30 }\n'
               '  block "w" straight { speed 30 until { color black\n    distance 300 mm -> abort } }\n'
               '  block "j" trace left { speed 20 pd 1 1 until { distance 200 mm\n    time 9 s -> abort } }\n'
               '  block "s" stop { until time 1 s -> finish }\n}')

# (code, body that triggers it, line, column, close body that must stay quiet)
CASES = [
    ("L001",
     LIGHT + 'section main {\n  block "b" trace left { speed 50 pd 1 1 until color black }\n}',
     5, 9,
     LIGHT + 'section main {\n  block "b" trace left { speed 50 pd 1 1 until { color black\n'
             '    time 5 s -> abort } }\n}'),
    ("L002",
     'section main {\n  block "b" navigate to (500 mm, 500 mm) { speed 30 pd 1 1\n'
     '    until { area circle (600 mm, 500 mm) r 50 mm\n time 3 s } }\n}',
     5, 13,
     'section main {\n  block "b" navigate to (500 mm, 500 mm) { speed 30 pd 1 1\n'
     '    until { area circle (520 mm, 500 mm) r 50 mm\n time 3 s } }\n}'),
    ("L003",
     'section main {\n  block "b" navigate to (2500 mm, 500 mm) { speed 30 pd 1 1\n'
     '    until time 3 s }\n}',
     4, 13,
     'section main {\n  block "b" navigate to (1900 mm, 500 mm) { speed 30 pd 1 1\n'
     '    until time 3 s }\n}'),
    ("L004",
     LIGHT + 'section main {\n  block "b" trace left { speed 50 pd 1 1\n'
             '    until { color black -> "b"\n time 3 s } }\n}',
     6, 13,
     LIGHT + 'section main {\n  block "b" trace left { speed 50 pd 1 1\n'
             '    until { time 3 s -> "b"\n color black } }\n}'),
    ("L005",
     'section main {\n  block "a" stop { until time 1 s -> finish }\n'
     '  block "b" stop { until time 1 s }\n}',
     5, 9,
     'section main {\n  block "a" stop { until { time 1 s -> finish\n distance 1 m } }\n'
     '  block "b" stop { until time 1 s }\n}'),
    ("L006",
     'section main {\n  block "a" stop { until time 1 s -> loop }\n}\n'
     'section loop {\n  block "x" stop { until time 1 s -> "y" }\n'
     '  block "y" stop { until time 1 s -> "x" }\n}',
     6, 9,
     'section main {\n  block "a" stop { until time 1 s -> loop }\n}\n'
     'section loop {\n  block "x" stop { until time 1 s -> "y" }\n'
     '  block "y" stop { until { time 1 s -> "x"\n distance 1 m -> finish } }\n}'),
    ("L007",
     LIGHT + 'section main {\n  block "b" trace left { speed 95 pd 1 1 until time 1 s }\n}',
     5, 26,
     LIGHT + 'section main {\n  block "b" trace left { speed 90 pd 1 1 until time 1 s }\n}'),
    ("L008",
     LIGHT + 'section main {\n  block "b" trace left { speed 50 pd 2.5 20 until time 1 s }\n}',
     5, 35,
     LIGHT + 'section main {\n  block "b" trace left { speed 50 pd 2.0 20 until time 1 s }\n}'),
    ("L009",
     'section main {\n  block "b" stop { pwm_offset 30 until time 1 s }\n}',
     4, 20,
     'section main {\n  block "b" stop { pwm_offset 10 until time 1 s }\n}'),
    ("L010",
     LIGHT + 'section main {\n  block "b" trace left { speed 50 pd 1 1 target 850 until time 1 s }\n}',
     5, 42,
     LIGHT + 'section main {\n  block "b" trace left { speed 50 pd 1 1 target 650 until time 1 s }\n}'),
    ("L011",
     'light { white 400 black 800 }\nsection main {\n  block "b" stop { until { color gray\n'
     ' time 1 s } }\n}',
     5, 28,
     'light { white 400 black 800 }\nsection main {\n  block "b" stop { until { color black\n'
     ' time 1 s } }\n}'),
    ("L012",
     'correction O { heading 90 deg  y 500 mm  within rect (100 mm, 450 mm) .. (300 mm, 550 mm) }\n'
     'section main { block "b" stop { correct O until time 1 s } }',
     3, 16,
     'correction O { heading 0 deg  y 500 mm  within rect (100 mm, 450 mm) .. (300 mm, 550 mm) }\n'
     'section main { block "b" stop { correct O until time 1 s } }'),
    ("L013",
     'section main {\n  block "Turn" stop { until time 1 s }\n  block "ｔｕｒｎ" stop { until time 1 s }\n}',
     5, 9,
     'section main {\n  block "Turn" stop { until time 1 s }\n  block "Turn2" stop { until time 1 s }\n}'),
    ("L014",
     'section a {\n  block "b" stop { until time 1 s }\n}\nsection c {\n'
     '  block "b" stop { until time 1 s }\n}',
     7, 9,
     'section a {\n  block "b" stop { until time 1 s }\n}\nsection c {\n'
     '  block "b2" stop { until time 1 s }\n}'),
    ("L015",
     'section main {\n  block "b" stop { until { time 1 s\n time 1 s -> abort } }\n}',
     5, 2,
     'section main {\n  block "b" stop { until { time 1 s\n time 2 s -> abort } }\n}'),
    ("L016",
     'section main {\n  block "s" scan left { speed 20 detect p from 0 deg to 30 deg\n'
     '    detect p from 30 deg to 60 deg until turned 60 deg }\n}',
     5, 5,
     'section main {\n  block "s" scan left { speed 20 detect p from 0 deg to 30 deg\n'
     '    detect q from 30 deg to 60 deg until turned 60 deg }\n}'),
    ("L017",
     'section main {\n  block "s" scan left { speed 20 detect p from 0 deg to 30 deg\n'
     '    until turned 60 deg }\n  decide "d" { when p -> finish }\n}',
     6, 10,
     'section main {\n  block "s" scan left { speed 20 detect p from 0 deg to 30 deg\n'
     '    until turned 60 deg }\n  decide "d" { when p -> finish\n otherwise -> abort }\n}'),
    ("L018",
     'section main {\n  block "b" stop { until time 1 s }\n}\nsection later { }',
     6, 9,
     'section main {\n  block "b" stop { until time 1 s }\n}\nsection later { finish }'),
    ("L019",
     'profile sim {\n  wheel_radius 40 mm\n  gains nxt\n}\n' + STOP,
     5, 3,
     'profile sim {\n  wheel_radius 40 mm\n  gains rcx\n}\n' + STOP),
    ("L020",
     'section main {\n  block "a" stop { until { time 1 s\n distance 1 m -> recover } }\n'
     '  block "b" stop { until time 1 s }\n}\n'
     'section recover {\n  block "r" stop { until time 1 s -> abort }\n}',
     6, 9,
     'section main {\n  block "a" stop { until { time 1 s\n distance 1 m -> recover } }\n'
     '  block "b" stop { until time 1 s -> next }\n}\n'
     'section recover {\n  block "r" stop { until time 1 s -> abort }\n}'),
    ("L021",
     'section main {\n  block "a" stop { until { area circle (500 mm, 500 mm) r 50 mm\n'
     '    time 1 s -> abort } }\n'
     '  block "b" stop { until { area circle (500 mm, 500 mm) r 80 mm -> finish\n'
     '    time 1 s -> abort } }\n}',
     6, 28,
     'section main {\n  block "a" stop { until { area circle (500 mm, 500 mm) r 50 mm\n'
     '    time 1 s -> abort } }\n'
     '  block "b" stop { until { area circle (560 mm, 500 mm) r 80 mm -> finish\n'
     '    time 1 s -> abort } }\n}'),
    ("L022",
     LIGHT + 'section main {\n  block "b" trace left { speed -30 pd 1 1 until time 1 s }\n}',
     5, 26,
     LIGHT + 'section main {\n  block "b" straight { speed -30 pd 1 1 until time 1 s }\n}'),
    ("L023",
     LIGHT + 'section main {\n  block "b" trace left { speed 80 pid 0.8 0.01 20\n'
             '    until distance 2400 mm }\n}',
     5, 35,
     LIGHT + 'section main {\n  block "b" trace left { speed 80 pid 0.8 0.001 20\n'
             '    until distance 2400 mm }\n}'),
    ("L024",
     'section main {\n  block "b" stop { until time 1 s }\n  defaults { pwm_offset 5 }\n}',
     5, 3,
     'section main {\n  defaults { pwm_offset 5 }\n  block "b" stop { until time 1 s }\n}'),
    ("L025",
     'section main {\n  block "s" scan left { speed 20 detect p from 0 deg to 30 deg\n'
     '    detect q from 130 deg to 170 deg until turned 120 deg }\n}',
     5, 5,
     'section main {\n  block "s" scan left { speed 20 detect p from 0 deg to 30 deg\n'
     '    detect q from 90 deg to 170 deg until turned 120 deg }\n}'),
    ("L026",
     'section main {\n  block "n" navigate to (100 mm, 100 mm) { speed 30 pid 1 0.5 10 until time 1 s }\n}',
     4, 59,
     'section main {\n  block "n" navigate to (100 mm, 100 mm) { speed 30 pd 1 10 until time 1 s }\n}'),
    ("L027",
     LIGHT + 'section main {\n  block "b" trace left { speed 50 pd 1 1\n'
             '    until { area rect (900 mm, 600 mm) .. (1100 mm, 700 mm)\n time 5 s -> abort } }\n}',
     6, 13,
     LIGHT + 'section main {\n  block "b" trace left { speed 50 pd 1 1\n'
             '    until { area rect (900 mm, 540 mm) .. (1100 mm, 700 mm)\n time 5 s -> abort } }\n}'),
    ("L028",
     LIGHT + 'section main {\n  block "a" trace left { speed 50 pd 1 1\n'
             '    until { area rect (1200 mm, 400 mm) .. (1300 mm, 600 mm)\n time 5 s -> abort } }\n'
             '  block "b" trace left { speed 50 pd 1 1\n'
             '    until { area rect (500 mm, 400 mm) .. (600 mm, 600 mm)\n time 5 s -> abort } }\n}',
     9, 13,
     LIGHT + 'section main {\n  block "a" trace left { speed 50 pd 1 1\n'
             '    until { area rect (1200 mm, 400 mm) .. (1300 mm, 600 mm)\n time 5 s -> abort } }\n'
             '  block "b" trace left { speed 50 pd 1 1\n'
             '    until { area rect (1500 mm, 400 mm) .. (1600 mm, 600 mm)\n time 5 s -> abort } }\n}'),
    ("L029",
     LIGHT + 'section main {\n  block "a" trace left { speed 50 pd 1 1 until distance 500 mm }\n'
             '  block "b" trace right { speed 50 pd 1 1 until distance 500 mm -> finish }\n}',
     6, 13,
     LIGHT + 'section main {\n  block "a" trace left { speed 50 pd 1 1 until distance 500 mm }\n'
             '  block "b" trace left { speed 50 pd 1 1 until distance 500 mm -> finish }\n}'),
    ("L030",
     'section main {\n  block "b" straight { speed 90 until { distance 600 mm\n'
     '    time 8 ms -> abort } }\n}',
     5, 5,
     'section main {\n  block "b" straight { speed 90 until { distance 600 mm\n'
     '    time 8 s -> abort } }\n}'),
    ("L031",
     LIGHT + 'section main {\n  block "b" trace left { speed 0 pd 1 1 until { distance 500 mm\n'
             '    time 5 s -> abort } }\n}',
     5, 26,
     LIGHT + 'section main {\n  block "b" trace left { speed 30 pd 1 1 until { distance 500 mm\n'
             '    time 5 s -> abort } }\n}'),
    ("L032",
     'light { white 0 black 785 }\n' + STOP,
     3, 9,
     'light { white 415 black 785 }\n' + STOP),
    ("L033",
     'const GARAGE = rect (1850 mm, 650 mm) .. (1900 mm, 750 mm)\nsection main {\n'
     '  block "b" navigate to (1500 mm, 500 mm) { speed 30 pd 1 1\n'
     '    until { area circle (1500 mm, 500 mm) r 50 mm -> finish\n    time 9 s -> abort } }\n}',
     6, 13,
     'const GARAGE = rect (1850 mm, 650 mm) .. (1900 mm, 750 mm)\nsection main {\n'
     '  block "b" navigate to (1875 mm, 700 mm) { speed 30 pd 1 1\n'
     '    until { area GARAGE -> finish\n    time 9 s -> abort } }\n}'),
    ("L035",
     'section main {\n  block "b" straight { speed 30 until time 1 s -> main }\n}',
     1, 1,
     'section main {\n  block "b" straight { speed 30 until time 1 s -> finish }\n}'),
    ("L036",
     'section main {\n  block "b" straight { speed 30 until { time 5 s -> abort } }\n'
     '  block "c" stop { until time 1 s -> finish }\n}',
     4, 33,
     'section main {\n  block "b" straight { speed 30 until { distance 1 m\n time 5 s -> abort } }\n'
     '  block "c" stop { until time 1 s -> finish }\n}'),
    ("L037",
     'section main {\n  block "b" turn to 500 deg { speed 30 }\n'
     '  block "c" stop { until time 1 s -> finish }\n}',
     4, 21,
     'section main {\n  block "b" turn to 140 deg { speed 30 }\n'
     '  block "c" stop { until time 1 s -> finish }\n}'),
    ("L038",
     'section main {\n  block "b" turn to 90 deg { speed 30 tolerance 3 rad }\n'
     '  block "c" stop { until time 1 s -> finish }\n}',
     4, 39,
     'section main {\n  block "b" turn to 90 deg { speed 30 tolerance 45 deg }\n'
     '  block "c" stop { until time 1 s -> finish }\n}'),
    ("L039",
     LIGHT + 'section main {\n  block "a" straight { speed 30 until { color black\n'
             '    distance 300 mm } }\n'
             '  block "b" straight { speed -30 until { color black\n    distance 600 mm -> abort } }\n'
             '  block "c" stop { until time 1 s -> finish }\n}',
     7, 42,
     LIGHT + 'section main {\n  block "a" straight { speed 30 until { color black -> "c"\n'
             '    distance 300 mm } }\n'
             '  block "b" straight { speed -30 until { color black\n    distance 600 mm -> abort } }\n'
             '  block "c" stop { until time 1 s -> finish }\n}'),
    ("L034",
     "profile sim {\n  wheel_radius 40 mm\n  k_f -0.870303 -31.9978 -1.1566 0\n}\n" + STOP,
     5, 3,
     "profile sim {\n  wheel_radius 40 mm\n  k_f -0.870303 -31.9978 -1.1566 -1.673238\n}\n" + STOP),
    ("L040",  # the EV3's 50 mm / 88 mm is 1.25 / 1.26 times the simulated robot: quiet
     "profile ev3 {\n  wheel_radius 5 cm\n  half_tread 8.8 cm\n}\nprofile big extends ev3 {\n"
     "  half_tread 88 cm\n}\n" + STOP,
     8, 3,
     "profile ev3 {\n  wheel_radius 5 cm\n  half_tread 8.8 cm\n}\nprofile big extends ev3 {\n"
     "  half_tread 88 mm\n}\n" + STOP),
    ("L041",  # north from x 250: the area straight ahead is met, the one far east never
     IDEAL % "rect (1500 mm, 650 mm) .. (1600 mm, 750 mm)", 10, 5,
     IDEAL % "rect (250 mm, 650 mm) .. (350 mm, 750 mm)"),
    ("L042",  # the trace's sensor runs over the marker at x 1200..1300, or stops before it
     LIGHT + 'section main {\n  block "a" trace left { speed 50 pd 1 1\n'
             '    until { area rect (1500 mm, 400 mm) .. (1600 mm, 600 mm)\n    time 20 s -> abort } }\n'
             '  block "s" stop { until time 1 s -> finish }\n}',
     5, 9,
     LIGHT + 'section main {\n  block "a" trace left { speed 50 pd 1 1\n'
             '    until { area rect (1000 mm, 400 mm) .. (1100 mm, 600 mm)\n    time 20 s -> abort } }\n'
             '  block "s" stop { until time 1 s -> finish }\n}'),
    ("L043", INTO_GARAGE % "1650 mm", 8, 9, INTO_GARAGE % "1870 mm"),
    ("L044", SQUARE_JOIN % "270 deg", 14, 9, SQUARE_JOIN % "315 deg"),
    ("L046", SIDE % "trace right", 14, 9, SIDE % "trace left"),
    ("L047", BEHIND_AIM % "", 8, 9,
     BEHIND_AIM % '  block "t" turn to 180 deg { speed 30 pd 3 0 until time 4 s }\n'),
    ("L045",  # K lies further on than the block runs
     LIGHT + 'correction K { x 1250 mm  within rect (1240 mm, 400 mm) .. (1260 mm, 600 mm) }\n'
             'section main {\n  block "a" trace left { speed 50 pd 1 1 correct K\n'
             '    until { area rect (500 mm, 400 mm) .. (600 mm, 600 mm)\n    time 20 s -> abort } }\n'
             '  block "s" stop { until time 1 s -> finish }\n}',
     6, 42,
     LIGHT + 'correction K { x 1250 mm  within rect (1240 mm, 400 mm) .. (1260 mm, 600 mm) }\n'
             'section main {\n  block "a" trace left { speed 50 pd 1 1 correct K\n'
             '    until { area rect (1500 mm, 400 mm) .. (1600 mm, 600 mm)\n    time 20 s -> abort } }\n'
             '  block "s" stop { until time 1 s -> finish }\n}'),
]


def test_every_rule_has_a_case():
    assert {c[0] for c in CASES} == set(RULES)


@pytest.mark.parametrize(("code", "bad", "line", "column", "good"), CASES, ids=[c[0] for c in CASES])
def test_rule_triggers_and_close_case_is_quiet(code, bad, line, column, good):
    assert (code, line, column) in findings(bad)
    assert code not in [c for c, _, _ in findings(good)]


def l019(body: str) -> list[tuple[int, int, str, str | None]]:
    loaded = check_text(body + STOP)
    assert loaded.ok, loaded.diagnostics
    return [(d.span.line, d.span.column, d.summary, d.help) for d in lint_loaded(loaded, None)
            if d.code == "L019"]


def test_l019_points_at_the_field_that_made_the_misfit():
    # the base profile's own `gains`; the profile that extends it with the same fix is not repeated
    found = l019('profile sim {\n  wheel_radius 40 mm\n  gains nxt\n}\n'
                 'profile real extends sim {\n  wheel_radius 40.8 mm\n}\n')
    assert [(ln, col) for ln, col, _, _ in found] == [(5, 3)]
    assert found[0][2] == ("`gains nxt` is made for wheels of 29.6..34.6 mm radius, and this "
                           "profile's wheel is 40 mm; `gains rcx` fits it")
    assert found[0][3] == "write `gains rcx`, the preset made for wheels of 38.2..45.7 mm"
    # a wheel_radius that leaves an inherited preset's range: at the wheel_radius
    found = l019('profile sim {\n  wheel_radius 40 mm\n  gains rcx\n}\n'
                 'profile small extends sim {\n  wheel_radius 32 mm\n}\n')
    assert [(ln, col) for ln, col, _, _ in found] == [(8, 3)]
    assert found[0][2] == ("a 32 mm wheel, but the balancer runs `gains rcx` from `sim`, made for "
                           "wheels of 38.2..45.7 mm radius; `gains nxt` fits it")
    # no `gains` written: the default `rcx`, at the wheel_radius; the default wheel fits it
    found = l019('profile sim {\n  wheel_radius 32 mm\n}\nprofile bare {\n  half_tread 70 mm\n}\n')
    assert [(ln, col) for ln, col, _, _ in found] == [(4, 3)]
    assert "the default `gains rcx`" in found[0][2]


def test_l019_no_preset_fits_asks_for_the_teams_own_k_f():
    found = l019('profile mid {\n  wheel_radius 37 mm\n  gains rcx\n}\n')
    assert [(ln, col) for ln, col, _, _ in found] == [(5, 3)]
    assert found[0][2].endswith("no preset fits it")
    assert "own `k_f`" in (found[0][3] or "")


def test_l019_is_quiet_with_the_teams_own_k_f_or_without_the_balancer():
    assert l019('profile own {\n  wheel_radius 40 mm\n  k_f -0.87 -32 -1.16 -2.79\n}\n') == []
    assert l019('profile base {\n  wheel_radius 37 mm\n  k_f -0.85 -35 -1.1 -3\n}\n'
                'profile worn extends base {\n  wheel_radius 36.5 mm\n}\n') == []
    assert l019('profile pwm {\n  wheel_radius 40 mm\n  drive direct\n}\n') == []
    assert l019('') == []  # no profile: the built-in one is nothing a strategy can fix by a field


def test_l019_reads_constants_and_other_units():
    assert l019('const R = 4.08 cm\nprofile sim {\n  wheel_radius R\n  gains rcx\n}\n') == []
    assert [ln for ln, _, _, _ in l019('const R = 4.08 cm\nprofile sim {\n  wheel_radius R\n'
                                      '  gains nxt\n}\n')] == [6]


@settings(max_examples=150, deadline=None)
@given(radius=st.floats(min_value=10.0, max_value=80.0).map(lambda r: round(r, 1)),
       gains=st.sampled_from([None, *GAINS_FIT_MM]),
       own_k_f=st.booleans(), direct=st.booleans())
def test_l019_fires_exactly_when_the_preset_is_made_for_another_radius(radius, gains, own_k_f,
                                                                       direct):
    body = (f"profile p {{\n  wheel_radius {radius:g} mm\n"
            + (f"  gains {gains}\n" if gains else "")
            + ("  k_f -0.85 -35 -1.1 -3\n" if own_k_f else "")
            + ("  drive direct\n" if direct else "") + "}\n")
    found = l019(body)
    lo, hi = GAINS_FIT_MM[gains or P.Profile(name="p").gains]  # the plan's default preset
    assert bool(found) == (not own_k_f and not direct and not lo <= radius <= hi)
    fitting = [k for k, (a, b) in GAINS_FIT_MM.items() if a <= radius <= b]
    assert len(fitting) <= 1  # the ranges are apart: never two presets for one wheel
    for *_, help in found:
        assert f"`gains {fitting[0]}`" in help if fitting else "own `k_f`" in help


def test_map_rules_are_skipped_without_a_map():
    bad = CASES[2][1]
    assert "L003" in [c for c, _, _ in findings(bad)]
    assert "L003" not in [c for c, _, _ in findings(bad, facts=None)]


def test_inline_suppression_on_the_line_and_the_line_above():
    body = LIGHT + ('section main {\n'
                    '  block "a" trace left { speed 95 pd 1 1 until time 1 s }  # aek: ignore[L007] tuned\n'
                    '  # aek: ignore[L007] the straight is long\n'
                    '  block "b" trace left { speed 95 pd 1 1 until time 1 s }\n'
                    '  block "c" trace left { speed 95 pd 1 1 until time 1 s -> finish }'
                    '  # aek: ignore[L001]\n}')
    assert [(c, ln) for c, ln, _ in findings(body)] == [("L007", 8)]


def test_configuration_select_ignore_and_per_file(tmp_path):
    (tmp_path / "aek.toml").write_text(
        '[lint]\nignore = ["L018"]\n[lint.per-file-ignores]\n"draft_*.aek" = ["L014"]\n',
        encoding="utf-8")
    f = tmp_path / "draft_1.aek"
    f.write_text("x", encoding="utf-8")
    cfg = find_config(f)
    assert not cfg.enabled("L018", str(f)) and not cfg.enabled("L014", str(f))
    assert cfg.enabled("L014", str(tmp_path / "final.aek"))
    (tmp_path / "aek.toml").write_text('[lint]\nselect = ["L999"]\n', encoding="utf-8")
    with pytest.raises(ConfigError, match="unknown rule `L999`"):
        find_config(f)


@pytest.mark.parametrize("value", ['"L001"', '"l018"'])
def test_a_lone_code_instead_of_a_list_is_refused(tmp_path, value):
    (tmp_path / "aek.toml").write_text(f"[lint]\nignore = {value}\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"ignore: expected a list of rule codes, such as \["):
        find_config(tmp_path / "x.aek")
    (tmp_path / "aek.toml").write_text('[lint]\nselect = "ALL"\n', encoding="utf-8")
    assert find_config(tmp_path / "x.aek").select == set(RULES)


def test_pyproject_table(tmp_path):
    (tmp_path / "pyproject.toml").write_text('[tool.aek.lint]\nselect = ["L001"]\n', encoding="utf-8")
    cfg = find_config(tmp_path / "x.aek")
    assert cfg.select == {"L001"}
    assert isinstance(LintConfig().select, set) and len(LintConfig().select) == len(RULES)


def aek(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "aekrunner.cli", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=60)


def test_lint_command_formats_and_exit_codes(tmp_path):
    f = tmp_path / "s.aek"
    f.write_text('strategy "x"\nsection main {\n  block "b" stop { pwm_offset 30 until time 1 s -> finish }'
                 '\n}\n',
                 encoding="utf-8")
    r = aek("lint", str(f))
    assert r.returncode == 1 and "warning[L009]" in r.stderr
    doc = json.loads(aek("lint", "--format", "json", str(f)).stdout)
    assert doc["warning_count"] == 1 and doc["diagnostics"][0]["code"] == "L009"
    assert doc["diagnostics"][0]["range"]["start"] == {"line": 3, "column": 20, "byte": 47}
    gh = aek("lint", "--format", "github", str(f)).stdout
    assert gh.startswith(f"::warning file={f},line=3,col=20,")
    assert aek("lint", "--ignore", "L009", str(f)).returncode == 0
    assert aek("lint", str(tmp_path / "missing.aek")).returncode == 2


def test_shipped_strategies_lint_clean():
    r = aek("lint", *[str(p) for p in sorted((ROOT / "courses").glob("*.aek"))])
    assert r.returncode == 0, r.stderr


def _l020(body: str) -> list[tuple[int, int]]:
    return [(line, col) for code, line, col in findings(body) if code == "L020"]


def test_l020_off_the_last_section_and_the_explicit_continuation():
    last = 'section main {\n  block "b" stop { until time 1 s }\n}'
    assert _l020(last) == [(4, 9)]
    assert _l020(last.replace("1 s }", "1 s -> finish }")) == []
    # a turn block also ends by itself: only the `next` statement says the run goes on
    turn = ('section main {\n  block "t" turn by 90 deg { speed 20 until time 3 s -> recover }\n'
            '%s}\nsection recover {\n  block "r" stop { until time 1 s -> main }\n  abort\n}')
    assert _l020(turn % "") == [(4, 9)]
    assert _l020(turn % "  next\n") == []
    # a decision without `otherwise` runs off the end too
    scan = ('section main {\n  block "s" scan left { speed 20 detect p from 0 deg to 30 deg\n'
            '    until turned 60 deg }\n  decide "d" { when p -> recover%s }\n}\n'
            'section recover {\n  block "r" stop { until time 1 s -> finish }\n}')
    assert _l020(scan % "") == [(6, 10)]
    assert _l020(scan % "\n otherwise -> next") == []


def test_next_compiles_to_the_next_sections_entry():
    from dsl_helpers import check_text as ct

    from aekrunner.dsl.compile import compile_plan

    body = ('section a {\n  block "x" stop { until time 1 s -> next }\n  next\n}\nsection empty { }\n'
            'section c {\n  block "y" stop { until time 1 s -> finish }\n}')
    plan = compile_plan(ct(body).checked)
    x, stmt, y = plan.items
    assert x.conditions[0].branch.index == y.index == stmt.branch.index


def _l021(body: str) -> list[tuple[int, int]]:
    return [(line, col) for code, line, col in findings(body) if code == "L021"]


L021_TWO = ('const SPOT = rect (400 mm, 400 mm) .. (600 mm, 600 mm)\n'
            'section main {\n  block "a" stop { until { %s } }\n'
            '  block "b" stop { until { area SPOT -> finish\n    time 1 s -> abort } }\n}')


def test_l021_same_area_again_and_the_ways_into_the_block():
    # the same area written again, through a constant
    assert _l021(L021_TWO % "area SPOT\n time 1 s -> abort") == [(7, 28)]
    # an area that only partly overlaps is not sure to hold
    assert _l021(L021_TWO % "area rect (500 mm, 500 mm) .. (700 mm, 600 mm)\n time 1 s -> abort") \
        == []
    # a `time` or `distance` that also goes on into `b` is a fallback: the area is the usual way
    assert _l021(L021_TWO % "area SPOT\n time 1 s") == [(7, 28)]
    assert _l021(L021_TWO % "area SPOT\n distance 2 m\n time 1 s -> abort") == [(8, 28)]
    # another condition that goes on into `b` may be the usual way: the robot may be anywhere
    assert _l021(L021_TWO % "area SPOT\n color black\n time 1 s -> abort") == []
    # a branch by name leads into `b` as well
    assert _l021(L021_TWO % 'area SPOT -> "b"\n time 1 s -> abort') == [(7, 28)]
    # an area that branches elsewhere does not lead into `b`; the time guard does
    assert _l021(L021_TWO % "area SPOT -> finish\n time 1 s") == []


def test_l021_a_block_that_ends_by_itself_and_across_sections():
    turn = ('section main {\n  block "t" turn by 90 deg { speed 20\n'
            '    until { area circle (500 mm, 500 mm) r 10 mm\n time 3 s -> abort } }\n}\n'
            'section next_one {\n  block "b" stop { until { area circle (500 mm, 500 mm) r 40 mm'
            ' -> finish\n    time 1 s -> abort } }\n}')
    # the turn may end on its heading anywhere: quiet
    assert _l021(turn) == []
    # a block falling off its section into the next one leads into that one's first block
    across = turn.replace('"t" turn by 90 deg { speed 20', '"t" stop {')
    assert _l021(across) == [(9, 28)]
    # so does `-> next`, into the first block of the next section
    assert _l021(across.replace("r 10 mm\n", "r 10 mm -> next\n")) == [(9, 28)]
    # a time guard that goes on into it too is a fallback: the area is still the usual way in
    assert _l021(across.replace("time 3 s -> abort", "time 3 s -> next")) == [(9, 28)]


@settings(max_examples=400, deadline=None)
@given(st.data())
def test_area_within_is_exact(data):
    from aekrunner.field import CircleArea, RectArea, area_within

    coord = st.integers(-60, 60)

    def area():
        rect = st.builds(RectArea, coord, coord, coord, coord)
        circle = st.builds(CircleArea, coord, coord, st.integers(0, 40))
        return data.draw(st.one_of(rect, circle))

    inner, outer = area(), area()
    if area_within(inner, outer):
        # every point of the inner area is in the outer one (integer points keep it exact)
        x, y = data.draw(coord), data.draw(coord)
        if inner.contains(x, y):
            assert outer.contains(x, y)
        return
    # otherwise some point of the inner area lies outside the outer one
    if isinstance(inner, RectArea):
        corners = [(x, y) for x in (inner.x1, inner.x2) for y in (inner.y1, inner.y2)]
        assert not all(outer.contains(x, y) for x, y in corners)
    elif isinstance(outer, RectArea):
        rim = [(inner.cx - inner.r, inner.cy), (inner.cx + inner.r, inner.cy),
               (inner.cx, inner.cy - inner.r), (inner.cx, inner.cy + inner.r)]
        assert not all(outer.contains(x, y) for x, y in rim)
    else:
        dx, dy = inner.cx - outer.cx, inner.cy - outer.cy
        d = (dx * dx + dy * dy) ** 0.5
        ux, uy = (dx / d, dy / d) if d else (1.0, 0.0)
        # the inner rim's point farthest from the outer centre
        fx, fy = inner.cx + inner.r * ux, inner.cy + inner.r * uy
        far = ((fx - outer.cx) ** 2 + (fy - outer.cy) ** 2) ** 0.5
        assert far > outer.r - 1e-9


def _only(code: str, body: str, facts: MapFacts | None = FACTS) -> list[tuple[int, int]]:
    return [(line, col) for c, line, col in findings(body, facts) if c == code]


def test_l022_speed_from_defaults_or_a_constant_and_the_methods_checked():
    body = (LIGHT + 'const BACK = -20\ndefaults { speed BACK }\nsection main {\n'
            '  block "t" trace left { pd 1 1 until time 1 s }\n'
            '  block "n" navigate to (100 mm, 100 mm) { pd 1 1 until time 1 s }\n'
            '  block "s" straight { until time 1 s }\n'
            '  block "r" turn by 90 deg { until time 1 s -> finish }\n}')
    # once for each of the trace and navigate blocks, at the defaults' speed; not for the others
    assert _only("L022", body) == [(5, 12), (5, 12)]
    assert _only("L022", body.replace("= -20", "= 20")) == []
    assert _only("L022", body.replace("{ pd 1 1 until time 1 s }\n  block \"n\"",
                                      "{ speed 20 pd 1 1 until time 1 s }\n  block \"n\"")) \
        == [(5, 12)]


def test_l023_the_bound_the_calibration_and_the_methods():
    from aekrunner.dsl.rules import DRIVE_TICK_MS
    from aekrunner.runtime.conditions import DRIVE_PERIOD_MS

    assert DRIVE_TICK_MS == DRIVE_PERIOD_MS
    trace = (LIGHT + 'section main {\n  block "b" trace left { speed 80 pid 0.8 %s 20\n'
             '    until { %s } }\n}')
    # contrast 400: e = 40; I = 0.01 saturates in 1 s
    assert _only("L023", trace % ("0.01", "time 2 s")) == [(5, 35)]
    assert _only("L023", trace % ("0.01", "time 1.9 s")) == []
    # the shortest bound counts; 300 mm at speed 80 (240 mm/s) is 1.25 s
    assert _only("L023", trace % ("0.01", "time 20 s\n distance 300 mm")) == []
    # no time or distance: no bound to compare with
    assert _only("L023", trace % ("0.01", "color black")) == []
    # without a calibrated contrast the rule is quiet
    bare = (trace % ("0.01", "time 20 s")).replace(LIGHT, "").replace("pid", "target 600 pid")
    assert _only("L023", bare) == []
    # navigate's controller does not use the I gain
    nav = ('light { white 400 black 800 }\nsection main {\n  block "n" navigate to (100 mm, 100 mm)'
           ' { speed 60 pid 1 1 1 until time 20 s }\n}')
    assert _only("L023", nav) == []
    # from a defaults: the finding is at its `pid`
    dflt = (LIGHT + 'defaults { pid 0.8 0.01 20 }\nsection main {\n'
            '  block "b" trace left { speed 80 until time 10 s }\n}')
    assert _only("L023", dflt) == [(4, 12)]


def test_l024_top_level_shadowed_and_empty_sections():
    # a top-level defaults after the last section
    last = 'section main {\n  block "b" stop { until time 1 s }\n}\ndefaults { pwm_offset 5 }'
    assert _only("L024", last) == [(6, 1)]
    # a top-level defaults that a later section takes
    assert _only("L024", 'defaults { pwm_offset 5 }\n' + STOP) == []
    # every later block sets the field itself, or its method does not take it
    own = ('defaults { pwm_offset 5 }\nsection main {\n'
           '  block "b" stop { pwm_offset 3 until time 1 s }\n}')
    assert _only("L024", own) == [(3, 1)]
    assert _only("L024", 'defaults { target 600 }\n' + STOP) == [(3, 1)]
    # shadowed by a nearer defaults before any block takes it
    near = ('defaults { pwm_offset 5 }\nsection main {\n  defaults { pwm_offset 3 }\n'
            '  block "b" stop { until time 1 s }\n}')
    assert _only("L024", near) == [(3, 1)]
    # a section holding only a defaults is L018's
    assert _only("L024", STOP + '\nsection later { defaults { pwm_offset 5 } }') == []


SCAN = ('section main {\n  block "s" scan %s { speed 20 detect w from %s to %s\n'
        '    until { %s } }\n}')


def _l025(start: str, end: str, until: str = "turned 120 deg", direction: str = "left"):
    return _only("L025", SCAN % (direction, start, end, until))


def test_l025_the_reach_is_the_smaller_of_turned_and_the_search_window():
    from aekrunner.dsl.rules import SCAN_WINDOW_DEG
    from aekrunner.runtime.partition import PartitionSearch

    assert PartitionSearch().angle_window_deg == SCAN_WINDOW_DEG
    # a `turned` short of the window stops the scan there
    assert _l025("95 deg", "100 deg", "turned 90 deg") == [(4, 34)]
    assert _l025("85 deg", "100 deg", "turned 90 deg") == []
    # the smallest `turned` counts; a `time` does not shorten the reach
    assert _l025("95 deg", "100 deg", "turned 200 deg\n turned 90 deg") == [(4, 34)]
    assert _l025("95 deg", "100 deg", "time 2 s\n turned 200 deg") == []
    # turning past 120 degrees does not widen the search window; no `turned` at all neither
    assert _l025("125 deg", "170 deg", "turned 200 deg") == [(4, 34)]
    assert _l025("125 deg", "170 deg", "time 8 s") == [(4, 34)]
    # a window that only touches the reach, or reaches past it from inside, is judged by its start
    assert _l025("120 deg", "130 deg") == [(4, 34)]
    assert _l025("119 deg", "170 deg") == []


def test_l025_behind_the_start_constants_and_units():
    # angles count in the direction of the scan, for a right scan too
    assert _l025("-40 deg", "-5 deg", direction="right") == [(4, 35)]
    assert _l025("-40 deg", "0 deg", direction="right") == [(4, 35)]
    assert _l025("-40 deg", "1 deg", direction="right") == []
    # constants and radians resolve like any angle
    consts = 'const FAR = 1.9 rad\nconst END = 170 deg\n'  # 1.9 rad is 108.9 degrees
    assert _only("L025", consts + SCAN % ("left", "FAR", "END", "turned 1.8 rad")) == [(6, 34)]
    assert _only("L025", consts + SCAN % ("left", "FAR", "END", "turned 3 rad")) == []


def test_l025_message_says_what_the_scan_covers_and_what_to_write():
    loaded = check_text(SCAN % ("right", "125 deg", "170 deg", "turned 120 deg"))
    (d,) = [d for d in lint_loaded(loaded, None) if d.code == "L025"]
    assert "from 0° to 120° of its turn" in d.summary
    assert d.summary.endswith("write the window within 0..120 deg")
    assert "second `scan` block" in (d.help or "")
    loaded = check_text(SCAN % ("right", "95 deg", "100 deg", "turned 90 deg"))
    (d,) = [d for d in lint_loaded(loaded, None) if d.code == "L025"]
    assert "it ends on `turned 90 deg`" in d.summary and "within 0..90 deg" in d.summary
    assert "`turned 100 deg`" in (d.help or "")


@settings(max_examples=150, deadline=None)
@given(turned=st.one_of(st.none(), st.integers(1, 360)),
       window=st.lists(st.integers(-360, 360), min_size=2, max_size=2, unique=True).map(sorted),
       direction=st.sampled_from(["left", "right"]))
def test_l025_warns_exactly_when_no_angle_of_the_window_is_in_sight(turned, window, direction):
    lo, hi = window
    until = f"turned {turned} deg" if turned is not None else "time 8 s"
    reach = min(120, turned) if turned is not None else 120
    found = _l025(f"{lo} deg", f"{hi} deg", until, direction)
    # a window that overlaps the angles from 0 to the reach never warns; any other always does
    assert bool(found) == (not (hi > 0 and lo < reach))


def test_l025_an_out_of_sight_window_reads_false_in_the_run():
    """The rule's premise, on the shipped IN strategy: the scan records nothing past its reach,
    so a window moved beyond it reads false and the decode takes the wrong route."""
    from aekrunner.dsl.load import load
    from aekrunner.run.dryrun import dry_run

    path = ROOT / "courses" / "in_2010.aek"
    text = path.read_text(encoding="utf-8")
    moved = text.replace("detect p2 from 70 deg to 120 deg", "detect p2 from 125 deg to 170 deg")
    assert moved != text
    loaded = load(str(path), moved)
    assert [d.code for d in lint_loaded(loaded, None)] == ["L025"]
    run = dry_run(loaded, seed=1)
    (scan,) = run.result.trace.of_type("scan_result")
    angles = [-a for a, _ in scan["hits"]]  # a right scan records clockwise angles as negative
    assert min(angles) >= 0 and max(angles) < 120
    assert scan["observations"] == {"p3": True, "p2": False}
    (decision,) = run.result.trace.of_type("decision")
    assert decision["to"] == "route_south"
    page = (ROOT / "docs" / "rules" / "L025.md").read_text(encoding="utf-8")
    assert f"{run.summary['result']} ({run.summary['reason']})" in page
    assert f"the last hit is at {max(angles):.1f}°" in page


def test_l026_defaults_constants_and_zero():
    body = ('const I = 0.02\ndefaults { pid 0.8 I 20 }\nsection main {\n'
            '  block "t" trace left { speed 50 target 600 until time 1 s }\n'
            '  block "n" navigate to (100 mm, 100 mm) { speed 30 until time 1 s }\n'
            '  block "s" straight { speed 30 until time 1 s }\n'
            '  block "r" turn by 90 deg { speed 30 until time 1 s -> finish }\n}')
    # once for each block of a method without an I term, at the defaults' I; not for the trace
    assert _only("L026", body) == [(4, 20)] * 3
    assert _only("L026", body.replace("= 0.02", "= 0")) == []
    own = body.replace("{ speed 30 until time 1 s }\n  block \"s\"",
                       "{ speed 30 pd 0.8 20 until time 1 s }\n  block \"s\"")
    assert _only("L026", own) == [(4, 20)] * 2
    loaded = check_text(body)
    msgs = {d.summary for d in lint_loaded(loaded, None) if d.code == "L026"}
    assert ("I = 0.02 (from `defaults`) does nothing in `navigate` block `n`: the `navigate` "
            "controller has no I term, and only `trace` uses the I gain; give `n` its own "
            "`pd 0.8 20`, which steers the same") in msgs


# a block of each method that takes steering gains, with `%s` for its gains
GAINED = {
    "trace": 'trace left { speed 50 %s target 600 until time 1 s }',
    "navigate": 'navigate to (1000 mm, 500 mm) { speed 50 %s until time 1 s }',
    "straight": 'straight { speed 50 %s until time 1 s }',
    "turn": 'turn by 90 deg { speed 100 %s until time 1 s }',
}


def _turns(kind: str, gains: str, drift: float = 0.0) -> list[float]:
    """The turn commands of the block's controller over 50 ticks of a steady error: the light 100
    above the target, the heading 5 degrees off the block's start; with a ``drift``, both errors
    grow by it every tick (10 raw units of light and 1 degree per unit), so that D acts too."""
    from aekrunner.dsl.compile import compile_plan
    from aekrunner.runtime.controllers import CONTROLLERS
    from aekrunner.runtime.state import SharedState

    loaded = check_text('section main {\n  block "b" ' + GAINED[kind] % gains + "\n}")
    method = compile_plan(loaded.checked).items[0].method
    ctrl = CONTROLLERS[kind].from_plan(method, 1)
    state = SharedState()
    ctrl.start(state)
    state.light_smooth, state.heading = 700.0, 5.0
    out = []
    for _ in range(50):
        ctrl.update(state)
        out.append(state.turn)
        state.light_smooth += 10.0 * drift
        state.heading += drift
    return out


def test_integral_methods_are_the_controllers_that_use_the_i_gain():
    from aekrunner.dsl.kinds import METHODS, method_syntax
    from aekrunner.dsl.rules import INTEGRAL_METHODS

    assert set(GAINED) == {k for k in METHODS if "gains" in method_syntax(k).fields}
    uses_i = {k for k in GAINED if _turns(k, "pid 0.5 0.05 2") != _turns(k, "pd 0.5 2")}
    assert uses_i == INTEGRAL_METHODS


def test_p_only_methods_are_the_controllers_that_ignore_d():
    from aekrunner.dsl.rules import P_ONLY_METHODS

    ignore_d = {k for k in GAINED if _turns(k, "pd 0.5 2", 0.5) == _turns(k, "pd 0.5 0", 0.5)}
    assert ignore_d == P_ONLY_METHODS
    # with P 0 such a controller never turns, whatever the error and its D
    assert all(t == 0 for k in P_ONLY_METHODS for t in _turns(k, "pd 0 3", 0.5))


# ---- L008: a turn with P 0 ----------------------------------------------------------------


def _l008(body: str) -> list[tuple[int, int, str, str | None]]:
    loaded = check_text(body)
    assert loaded.ok, loaded.diagnostics
    return [(d.span.line, d.span.column, d.summary, d.help) for d in lint_loaded(loaded, None)
            if d.code == "L008"]


TURN = 'section main {\n  block "t" turn to 90 deg { speed 40 %s until time 3 s -> finish }\n}'


def test_l008_a_turn_with_p_0_and_what_to_write():
    (found,) = _l008(TURN % "pd 0.0 3.0")
    assert found[:2] == (4, 39)
    assert "never turns" in found[2] and found[3].startswith("write `pd 3.0 0.0`: P and D look swapped")
    (found,) = _l008(TURN % "pd 0 0")
    assert found[3] == "give P a value above 0, e.g. `pd 3.0 0.0`"
    # a small P still turns; a trace or navigate with P 0 is steered by its D
    assert _l008(TURN % "pd 0.1 0.0") == []
    assert _l008(LIGHT + 'section main {\n  block "b" trace left { speed 50 pd 0 10 target 600 '
                         'until time 1 s }\n}') == []
    # from a defaults, through a constant: at the defaults' gains, once per turn
    dflt = ('const P0 = 0\ndefaults { pd P0 2.0 }\nsection main {\n'
            '  block "t" turn to 90 deg { speed 40 until time 3 s }\n'
            '  block "u" turn by 90 deg { speed 40 until time 3 s -> finish }\n}')
    found = _l008(dflt)
    assert [f[:2] for f in found] == [(4, 12), (4, 12)]
    assert "(from `defaults`)" in found[0][2] and "`pd 2.0 P0`" in found[0][3]


# ---- L029: the other edge ------------------------------------------------------------------

TRACE = 'block "%s" trace %s { speed 50 pd 1 1 until distance 300 mm%s }'
OTHER = {
    "stop": 'block "%s" stop { until time 1 s%s }',
    "navigate": 'block "%s" navigate to (500 mm, 500 mm) { speed 30 pd 1 1 until distance 100 mm%s }',
    "turn": 'block "%s" turn by 30 deg { speed 30%s }',
    "straight": 'block "%s" straight { speed 30 until distance 100 mm%s }',
}


def _sequence(kinds: list[str]) -> str:
    """One section of blocks b0, b1, ... of these kinds ("left", "right" or a key of OTHER), the
    last one finishing."""
    lines = []
    for i, k in enumerate(kinds):
        end = " -> finish" if i == len(kinds) - 1 else ""
        if k in ("left", "right"):
            lines.append(TRACE % (f"b{i}", k, end))
        elif k == "turn":
            lines.append(OTHER[k] % (f"b{i}", f" until time 3 s{end}" if end else ""))
        else:
            lines.append(OTHER[k] % (f"b{i}", end))
    return LIGHT + "section main {\n" + "".join(f"  {x}\n" for x in lines) + "}"


def test_l029_through_stops_not_through_blocks_that_move():
    assert _only("L029", _sequence(["left", "stop", "stop", "right"])) == [(8, 14)]
    for between in ("navigate", "turn", "straight"):
        assert _only("L029", _sequence(["left", between, "right"])) == [], between
    # the same edge again is what the shipped strategies do
    assert _only("L029", _sequence(["right", "right", "stop", "right"])) == []


def test_l029_ways_in_across_sections_and_guards():
    two = (LIGHT + 'section a {\n  block "x" trace left { speed 50 pd 1 1 until { %s } }\n}\n'
           'section b {\n  block "y" trace right { speed 50 pd 1 1 until distance 1 m -> finish }\n}')
    # falling off a section into the next, `-> next`, and a branch by name all lead in
    assert _only("L029", two % "distance 1 m") == [(8, 13)]
    assert _only("L029", two % "area circle (500 mm, 500 mm) r 50 mm -> next\n time 5 s -> abort") \
        == [(9, 13)]
    assert _only("L029", two % 'color gray -> b."y"\n time 5 s -> abort') == [(9, 13)]
    # a guard on trouble leaves the robot anywhere: no edge to switch from
    assert _only("L029", two % "distance 1 m -> abort\n time 5 s -> b") == []
    assert _only("L029", two % "distance 1 m -> abort\n pitch above 20 deg -> b") == []


def test_l029_message_names_the_block_before_and_the_edge_to_write():
    loaded = check_text(_sequence(["left", "stop", "right"]))
    (d,) = [d for d in lint_loaded(loaded, None) if d.code == "L029"]
    assert d.summary.startswith("`trace right` starts where block `b0` left the robot, on the left edge")
    assert d.help.startswith("write `trace left` to stay on the left edge")


@settings(max_examples=150, deadline=None)
@given(st.lists(st.sampled_from(["left", "right", "stop", "navigate", "turn", "straight"]),
                min_size=2, max_size=7))
def test_l029_warns_exactly_at_a_trace_whose_last_mover_traced_the_other_edge(kinds):
    found = {line for line, _ in _only("L029", _sequence(kinds))}
    expected = set()
    for i, k in enumerate(kinds):
        before = [j for j in kinds[:i] if j != "stop"]
        if k in ("left", "right") and before and before[-1] in ("left", "right") and before[-1] != k:
            expected.add(i + 5)  # the two header lines, `light` and the section line come first
    assert found == expected


# ---- L030: a time limit the block cannot meet ----------------------------------------------


def test_l030_the_estimate_from_the_speed_and_the_margin():
    from aekrunner.runtime.balancer import BalancerParams

    assert BalancerParams().k_thetadot == 7.5  # the rule's speed law, rad/s at command 100
    body = 'section main {\n  block "b" straight { speed 50 until { distance 300 mm\n    %s } }\n}'
    # speed 50: 150 mm/s with 40 mm wheels; 300 mm takes 2 s, so the time warns below 1 s
    assert _only("L030", body % "time 999 ms -> abort") == [(5, 5)]
    assert _only("L030", body % "time 1 s -> abort") == []
    # a wheel of 80 mm halves the estimate
    big = 'profile p {\n  wheel_radius 80 mm\n  gains nxt\n}\n' + body
    assert _only("L030", big % "time 600 ms -> abort") == []
    assert _only("L030", big % "time 400 ms -> abort") == [(9, 5)]
    # both go on: the time would always win, and the distance could never fire
    assert _only("L030", body % "time 500 ms") == [(5, 5)]


def test_l030_the_time_as_the_goal_and_the_other_as_the_guard():
    body = 'section main {\n  block "b" straight { speed 50 until { %s\n    %s } }\n}'
    # the distance aborts, the time goes on: a short stretch is meant
    assert _only("L030", body % ("distance 300 mm -> abort", "time 500 ms")) == []
    assert _only("L030", body % ("distance 300 mm -> finish", "time 500 ms")) == []
    # the time branches away too, or aborts: it is the guard and it is too short
    assert _only("L030", body % ("distance 300 mm -> finish", "time 500 ms -> abort")) == [(5, 5)]
    assert _only("L030", body % ("distance 300 mm -> abort", "time 500 ms -> abort")) == [(5, 5)]


AREAS = ('section main {\n  block "a" trace left { speed %s pd 1 1 target 600 until { %s } }\n'
         '  block "b" trace left { speed 50 pd 1 1 target 600\n'
         '    until { area rect (1000 mm, 400 mm) .. (1100 mm, 600 mm)\n    %s } }\n}')


def test_l030_an_area_measured_from_where_the_block_before_ends():
    """The straight gap between the areas, which needs no map (with one, the way along the line
    is measured as well: the next test)."""
    start = "area rect (400 mm, 400 mm) .. (500 mm, 600 mm)\n time 9 s -> abort"
    # 500 mm from the area of `a` to that of `b`: 3.3 s at speed 50, at least 1.7 s before a warning
    assert _only("L030", AREAS % (50, start, "time 1.6 s -> abort"), None) == [(8, 5)]
    assert _only("L030", AREAS % (50, start, "time 1.7 s -> abort"), None) == []
    # `a` comes in at speed 90: the robot may cover the gap at that speed
    assert _only("L030", AREAS % (90, start, "time 1 s -> abort"), None) == []
    # `a` may also end on a distance: the robot may be anywhere, no estimate
    assert _only("L030", AREAS % (50, start + "\n distance 2 m", "time 300 ms -> abort"), None) == []
    # the first block of the run: nothing says where it starts
    first = 'section main {\n  block "b" trace left { speed 50 pd 1 1 target 600\n' \
            '    until { area rect (1000 mm, 400 mm) .. (1100 mm, 600 mm)\n    time 200 ms -> abort } }\n}'
    assert _only("L030", first, None) == []


def test_l030_says_what_to_write():
    def help_of(body: str) -> str:
        loaded = check_text(body)
        (d,) = [d for d in lint_loaded(loaded, None) if d.code == "L030"]
        return d.help or ""

    body = 'section main {\n  block "b" straight { speed 90 until { distance 600 mm\n    %s } }\n}'
    assert help_of(body % "time 8 ms -> abort") == "write `time 8 s`: the limit is in milliseconds"
    # 2 ms would still be too short in seconds: twice the 2.2 s estimate, rounded up
    assert help_of(body % "time 2 ms -> abort") == "write at least `time 5 s`, twice the estimate"


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_gap_is_the_shortest_distance_between_the_areas(data):
    from aekrunner.dsl.rules import _gap_mm
    from aekrunner.field import CircleArea

    coord = st.integers(-60, 60)

    def area():
        rect = st.builds(RectArea, coord, coord, coord, coord).filter(
            lambda r: r.x1 != r.x2 and r.y1 != r.y2)
        return data.draw(st.one_of(rect, st.builds(CircleArea, coord, coord, st.integers(1, 40))))

    a, b = area(), area()
    gap = _gap_mm(a, b)
    assert gap == _gap_mm(b, a) >= 0

    def points(x):
        if isinstance(x, RectArea):
            xs = [min(x.x1, x.x2) + (abs(x.x2 - x.x1)) * i / 8 for i in range(9)]
            ys = [min(x.y1, x.y2) + (abs(x.y2 - x.y1)) * i / 8 for i in range(9)]
            return [(u, v) for u in xs for v in ys]
        import math
        return [(x.cx + x.r * f * math.cos(t / 16 * math.tau), x.cy + x.r * f * math.sin(t / 16 * math.tau))
                for t in range(16) for f in (0.0, 0.5, 1.0)]

    # no two points of the areas are nearer than the gap, and sampled points come close to it
    near = min(((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2) ** 0.5 for p in points(a) for q in points(b))
    assert near >= gap - 1e-9
    assert near <= gap + 16  # the samples lie at most 15 mm (a circle's chord, a rect's step) apart


# ---- L031: speed 0 -------------------------------------------------------------------------


def test_l031_methods_end_conditions_and_defaults():
    body = (LIGHT + 'const STILL = 0\ndefaults { speed STILL }\nsection main {\n'
            '  block "t" trace left { pd 1 1 until { distance 100 mm\n time 1 s } }\n'
            '  block "s" straight { until time 1 s }\n'
            '  block "n" navigate to (100 mm, 100 mm) { pd 1 1 until { area circle (100 mm, 100 mm)'
            ' r 20 mm\n time 1 s } }\n'
            '  block "r" turn by 90 deg { until time 1 s }\n'
            '  block "c" scan left { detect p from 0 deg to 30 deg until turned 60 deg -> finish }\n}')
    # trace (distance), navigate (area), turn and scan; not the straight that ends on time only
    assert _only("L031", body) == [(5, 12)] * 4
    assert _only("L031", body.replace("= 0", "= 20")) == []
    # a trace at speed 0 on time only may mean to turn on the spot towards its edge
    spin = LIGHT + 'section main {\n  block "b" trace left { speed 0 pd 1 1 until time 1 s }\n}'
    assert _only("L031", spin) == []


def test_l031_suggests_the_speed_of_the_block_before():
    body = (LIGHT + 'section main {\n  block "a" trace left { speed 70 pd 1 1 until distance 1 m }\n'
            '  block "b" trace left { speed 0 pd 1 1 until { distance 1 m -> finish\n'
            '    time 5 s -> abort } }\n}')
    loaded = check_text(body)
    (d,) = [d for d in lint_loaded(loaded, None) if d.code == "L031"]
    assert d.summary.startswith("speed 0 in `trace` block `b`: the robot never drives off its spot, "
                                "so `distance 1 m` never fires")
    assert d.help == "write `speed 70`, as the block before it drives"


# ---- L032: a light level no sensor reads ---------------------------------------------------


def test_l032_white_0_levels_above_1023_and_black_0():
    def l032(light: str) -> list[tuple[int, int]]:
        return _only("L032", f"const W = 0\nlight {{ {light} }}\n" + STOP)

    assert l032("white W black 785") == [(4, 9)]
    assert l032("white 415 black 1100") == [(4, 19)]
    assert l032("white 415 black 1100 gray 1050") == [(4, 19), (4, 30)]
    assert l032("white 415 black 1023") == []
    # an EV3 colour sensor reads about 0 on black, and higher on white: plausible
    assert l032("white 55 black 0") == []
    assert l032("white 415 black 785 smoothing 4") == []


# ---- L033: finishing outside the garage ----------------------------------------------------

PARK = ('const GARAGE = rect (1850 mm, 650 mm) .. (1900 mm, 750 mm)\nsection main {\n'
        '  block "b" navigate to (1500 mm, 500 mm) { speed 30 pd 1 1\n'
        '    until { area %s\n    time 9 s -> abort } }\n'
        '  block "t" turn to 90 deg { speed 30 until time 2 s }\n'
        '  block "s" stop { until time 1 s -> finish }\n}')


def test_l033_through_the_blocks_that_stay_on_the_spot():
    assert _only("L033", PARK % "circle (1500 mm, 500 mm) r 50 mm") == [(6, 13)]
    # an area that meets the garage: the robot may be in it
    assert _only("L033", PARK % "rect (1700 mm, 500 mm) .. (1800 mm, 600 mm)") == []
    # a block that drives after the last area: the rule does not guess where it ends
    drives = (PARK % "circle (1500 mm, 500 mm) r 50 mm").replace(
        '"t" turn to 90 deg { speed 30 until time 2 s }', '"t" straight { speed 30 until time 2 s }')
    assert _only("L033", drives) == []
    # a strategy that names no place in the garage means to finish where it does
    practice = (PARK % "circle (1500 mm, 500 mm) r 50 mm").replace(
        "(1850 mm, 650 mm) .. (1900 mm, 750 mm)", "(1500 mm, 450 mm) .. (1600 mm, 550 mm)")
    assert _only("L033", practice) == []
    # without a garage on the map, or without the map, the rule is quiet
    bare = MapFacts("test", 2000, 1000, FACTS.lines)
    assert "L033" not in [c for c, _, _ in findings(PARK % "circle (1500 mm, 500 mm) r 50 mm", bare)]


def test_l033_every_way_to_finish_must_end_outside():
    two = ('const GARAGE = rect (1850 mm, 650 mm) .. (1900 mm, 750 mm)\nsection main {\n'
           '  block "b" navigate to (1500 mm, 500 mm) { speed 30 pd 1 1\n'
           '    until { area circle (1500 mm, 500 mm) r 50 mm -> finish\n    %s } }\n}')
    # the guard finishes too, somewhere unknown: quiet
    assert _only("L033", two % "time 9 s -> finish") == []
    # a second way to finish that parks: quiet
    parks = two % ('time 9 s -> "p" } }\n  block "p" navigate to (1875 mm, 700 mm) { speed 30 pd 1 1\n'
                   '    until { area GARAGE -> finish\n    time 9 s -> abort')
    assert _only("L033", parks) == []
    assert _only("L033", two % "time 9 s -> abort") == [(6, 13)]


def test_l033_map_facts_know_the_garages():
    from aekrunner.run.mapfacts import map_facts

    loaded = check_text(STOP)
    facts, _ = map_facts(loaded.strategy, "t.aek")
    assert facts is not None and set(facts.garages) == {"in", "out"}
    assert facts.garages["out"] == RectArea(3350, 1873, 3650, 2153)


# ---- the campaign's silent mutants of the shipped strategies, one per rule --------------------

GARAGE_IN = '''  block "ガレージイン" navigate to (3500 mm, 2010 mm) {
    speed 30
    pd    0.8 15.0
    until area GARAGE
  }
'''

# (rule, shipped file, the edit as (old, new), what benchmarks/mutants.py calls it)
SILENT_MUTANTS = [
    ("L008", "out_2010.aek",
     ('block "ガレージへ向く" turn to 90 deg {\n    speed 40\n    pd    3.0 0.0',
      'block "ガレージへ向く" turn to 90 deg {\n    speed 40\n    pd    0.0 3.0'),
     'gains: garage."ガレージへ向く": `pd 3.0 0.0` P and D swapped'),
    # the block after it, which starts that much earlier along the line, has too little time: L030
    # (the OUT strategy's own guards were each block's once, and these edits of them failed
    # silently: an area copied from the block before, the other edge of the line, and deleted
    # blocks whose next block's guard then fired. Under the shared guards of 30 s the lap
    # survives them, so they are no longer silent failures, and the guards' own units are)
    ("L030", "out_2010.aek",
     ('time 12 s -> abort "stuck on the seesaw"', 'time 12 ms -> abort "stuck on the seesaw"'),
     'unit: seesaw defaults: `12 s` -> `12 ms`'),
    ("L030", "out_2010.aek",
     ('until time 30 s -> abort "lost the line or stuck"',
      'until time 30 ms -> abort "lost the line or stuck"'),
     'unit: defaults: `30 s` -> `30 ms`'),
    ("L031", "out_2010.aek",
     ("speed   60\n    correct D", "speed   0\n    correct D"),
     'number-speed: garage."右直線": `60` -> `0`'),
    ("L032", "in_2010.aek", ("white     505", "white     0"), "number-plain: light: `505` -> `0`"),
    ("L033", "out_2010.aek", (GARAGE_IN, ""), 'delete-block: garage."ガレージイン"'),
    ("L030", "in_2010.aek",
     ('time 10 s -> abort "lost the line after the slope"',
      'time 10 ms -> abort "lost the line after the slope"'),
     'unit: bottom."坂道後": `10 s` -> `10 ms`'),
    ("L035", "out_2010.aek", ("    until time 1 s -> finish\n  }\n}\n\n# ---- recovery",
                              "    until time 1 s -> left_side\n  }\n}\n\n# ---- recovery"),
     'retarget: garage."停止": `finish` -> `left_side`'),
    ("L036", "in_2010.aek",
     ('      area rect (1550 mm, 1250 mm) .. (1900 mm, 1320 mm)\n'
      '      time 30 s -> abort "lost the line on the bottom"',
      '      time 30 s -> abort "lost the line on the bottom"'),
     'drop-condition: bottom."G線～バンプ手前": end condition `area rect (1550 mm, 1250 mm) ..` deleted'),
    # the garage approach then ends far on: the block after it has too little time (L030)
    (("L003", "L030"), "in_2010.aek",
     ("area rect (4250 mm, 2950 mm)", "area rect (4250 cm, 2950 mm)"),
     'unit: bottom."ガレージ手前まで": `4250 mm` -> `4250 cm`'),
    ("L030", "in_2010.aek",
     ('  block "ガレージ手前まで" trace left {\n    speed   80\n    correct M\n    until {\n'
      '      area rect (4250 mm, 2950 mm) .. (4300 mm, 3300 mm)\n'
      '      time 30 s -> abort "lost the line before the garage"\n    }\n  }\n', ""),
     'delete-block: bottom."ガレージ手前まで"'),
    ("L003", "in_2010.aek",
     ("area rect (4500 mm, 250 mm) .. (4700 mm, 800 mm)",
      "area rect (-4500 mm, 250 mm) .. (4700 mm, 800 mm)"),
     'number-length: bottom."下直線": `4500 mm` -> `-4500 mm` (negated)'),
    ("L033", "in_2010.aek",
     ('  block "INガレージイン" navigate to (4000 mm, 2830 mm) {\n    speed 30\n'
      '    pd    2.0 5.0  # a sharp curve: turn authority is limited at low speed\n    until {\n'
      '      # just inside the door: the balancing stop rolls on some 70 mm\n'
      '      area rect (3930 mm, 2820 mm) .. (4070 mm, 2950 mm)\n'
      '      time 8 s -> abort "missed the garage"\n    }\n  }\n', ""),
     'delete-block: bottom."INガレージイン"'),
    ("L012", "in_2010.aek",
     ("within rect (4550 mm, 2100 mm) .. (4640 mm, 2950 mm)",
      "within rect (0 mm, 2100 mm) .. (4640 mm, 2950 mm)"),
     "number-length: correction Q2: `4550 mm` -> `0 mm` (0)"),
    ("L039", "out_2010.aek",
     ("      color black for 2 -> garage\n      # 10-360 mm", "      color black for 2\n      # 10-360 mm"),
     'drop-branch: stairs."階段後ライン探索": `color black for 2 -> garage` lost its branch'),
    ("L039", "out_2010.aek",
     ("      color black for 2 -> garage\n      # 10-360 mm",
      "      color black for 2 -> recover\n      # 10-360 mm"),
     'retarget: stairs."階段後ライン探索": `garage` -> `recover`'),
    ("L037", "out_2010.aek", ("const EXIT_HEADING = 250 deg", "const EXIT_HEADING = 500 deg"),
     "number-angle: const EXIT_HEADING: `250 deg` -> `500 deg` (x2)"),
    ("L038", "out_2010.aek", ("speed     40\n    tolerance 3 deg", "speed     40\n    tolerance 3 rad"),
     'unit: seesaw."ループ脱出": `3 deg` -> `3 rad`'),
    ("L034", "in_2010.aek", ("-0.870303 -31.9978", "-0.870303 31.9978"),
     "number-plain: profile sim: `-31.9978` -> `31.9978` (negated)"),
    ("L034", "in_2010.aek", ("-1.1566 -1.673238", "-1.1566 0.0"),
     "number-plain: profile sim: `-1.673238` -> `0.0` (0)"),
    ("L034", "out_2010.aek", ("-31.9978 -1.1566", "-31.9978 -0.5783"),
     "number-plain: profile sim: `-1.1566` -> `-0.5783` (x0.5)"),
    # edits of the shared robot, courses/robot_2010.aek, run on the OUT course
    ("L040", "out_2010.aek", ("  half_tread   70 mm", "  half_tread   70 cm"),
     "unit: profile sim: `70 mm` -> `70 cm`"),
    ("L040", "out_2010.aek", ("  wheel_radius 40 mm", "  wheel_radius 80 mm"),
     "number-length: profile sim: `40 mm` -> `80 mm` (x2)"),
    ("L040", "out_2010.aek", ("  half_tread   70 mm", "  half_tread   35 mm"),
     "number-length: profile sim: `70 mm` -> `35 mm` (x0.5)"),
    # the plan's ideal run (dsl/ideal.py) finds these: each block reads well, but swapped,
    # deleted or given another block's area, it is met where it cannot end as meant
    ('L044', 'in_2010.aek',
     ('  block "西へ戻る" navigate to (830 mm, 2260 mm) {\n'
      '    speed 30\n'
      '    pd    1.0 5.0\n'
      '    until {\n'
      '      area rect (600 mm, 2050 mm) .. (840 mm, 2450 mm)\n'
      '      distance 450 mm\n'
      '    }\n'
      '  }\n'
      '  block "南西へ向く" turn to 225 deg {\n'
      '    speed     60\n'
      '    pd        3.0 0.0\n'
      '    tolerance 3 deg\n'
      '    until time 3 s\n',
      '  block "南西へ向く" turn to 225 deg {\n'
      '    speed     60\n'
      '    pd        3.0 0.0\n'
      '    tolerance 3 deg\n'
      '    until time 3 s\n'
      '  }\n'
      '  block "西へ戻る" navigate to (830 mm, 2260 mm) {\n'
      '    speed 30\n'
      '    pd    1.0 5.0\n'
      '    until {\n'
      '      area rect (600 mm, 2050 mm) .. (840 mm, 2450 mm)\n'
      '      distance 450 mm\n'
      '    }\n'),
     'swap-blocks: route_back: blocks "西へ戻る" and "南西へ向く" swapped'),
    ('L041', 'out_2010.aek',
     ('    until area rect (4600 mm, -300 mm) .. (4800 mm, 800 mm)  # below the field too: see C2\n',
      '    until area rect (2250 mm, 0 mm) .. (2310 mm, 500 mm)  # below the field too: see C2\n'),
     'area-from-previous: garage."右下まで": `rect (4600 mm, -300 mm) .. (4800 mm, 800 mm)` -> `rect'
     ' (2250 mm, 0 mm) .. (2310 mm, 500 mm)`'),
    ('L045', 'out_2010.aek',
     ('  block "反転直前減速" trace left {\n'
      '    speed   SEE_SLOW\n'
      '    target  BOARD_UP  # aek: ignore[L010] as above\n'
      '    correct S\n'
      '    until {\n'
      '      distance SEE_D3\n'
      '      time 4 s\n'
      '    }\n'
      '  }\n'
      '  block "シーソー降り" navigate to BOARD_AIM {\n'
      '    speed 30\n'
      '    pd    0.8 10.0\n'
      '    until {\n'
      '      # aek: ignore[L002] the aim lies beyond the board on purpose: only the heading matters\n'
      '      area rect (560 mm, 3150 mm) .. (640 mm, 3640 mm)\n'
      '      distance 700 mm\n'
      '      time 10 s\n',
      '  block "シーソー降り" navigate to BOARD_AIM {\n'
      '    speed 30\n'
      '    pd    0.8 10.0\n'
      '    until {\n'
      '      # aek: ignore[L002] the aim lies beyond the board on purpose: only the heading matters\n'
      '      area rect (560 mm, 3150 mm) .. (640 mm, 3640 mm)\n'
      '      distance 700 mm\n'
      '      time 10 s\n'
      '    }\n'
      '  }\n'
      '  block "反転直前減速" trace left {\n'
      '    speed   SEE_SLOW\n'
      '    target  BOARD_UP  # aek: ignore[L010] as above\n'
      '    correct S\n'
      '    until {\n'
      '      distance SEE_D3\n'
      '      time 4 s\n'),
     'swap-blocks: seesaw: blocks "反転直前減速" and "シーソー降り" swapped'),
    ('L041', 'in_2010.aek',
     ('      area rect (1550 mm, 1250 mm) .. (1900 mm, 1320 mm)\n',
      '      area rect (600 mm, 2050 mm) .. (840 mm, 2450 mm)\n'),
     'area-from-previous: bottom."G線～バンプ手前": `rect (1550 mm, 1250 mm) .. (1900 mm, 1320 mm)` -> '
     '`rect (600 mm, 2050 mm) .. (840 mm, 2450 mm)`'),
    ('L043', 'in_2010.aek',
     ('  block "ガレージ前減速" trace left {\n'
      '    speed 30\n'
      '    until {\n'
      "      # 90 mm past the garage's east third: from here the curve in crosses the\n"
      '      # door at x 3980..4030 (40 runs), 30..40 mm clear of either wall; from\n'
      '      # x 4170 it crossed at up to 4050 and often hit the east wall\n'
      '      area rect (4000 mm, 2950 mm) .. (4090 mm, 3300 mm)\n'
      '      time 8 s -> abort "lost the line before the garage"\n'
      '    }\n'
      '  }\n'
      '  # no stop and turn on the spot here: the real robot wanders 20 to 170 mm\n',
      '  # no stop and turn on the spot here: the real robot wanders 20 to 170 mm\n'),
     'delete-block: bottom."ガレージ前減速"'),
    ('L041', 'out_2010.aek',
     ('    until area rect (0 mm, 400 mm) .. (700 mm, 800 mm)\n',
      '    until area circle LOOP_STOP r 30 mm\n'),
     'area-from-previous: left_side."左直線": `rect (0 mm, 400 mm) .. (700 mm, 800 mm)` -> `circle '
     'LOOP_STOP r 30 mm`'),
    # swapped, the slope's trace runs over the marker first (L042), and the navigate that was
    # meant to cross the marker aims back at it from the top of the slope (L047)
    (('L042', 'L047'), 'out_2010.aek',
     ('  block "坂道前マーカー" navigate to (4600 mm, 1723 mm) {\n'
      '    speed 60\n'
      '    pd    0.8 10.0\n'
      '    until area rect (4500 mm, 1500 mm) .. (4670 mm, 1900 mm)  # the axle is on the ramp (i'
      'ts foot: 4680)\n'
      '  }\n'
      "  # on the ramps the reading follows the body's tilt from the floor: up the ramp the body leans\n"
      '  # about 13 deg into it (pitch 5.5 deg plus the 7.6 deg ramp), the sensor all but touches the\n'
      '  # floor and white reads about 353, black 609; down it the tilt is -13 deg, white about 608,\n'
      '  # black 767. The calibrated target (602) is at black on the way up and at white on the way\n'
      '  # down, so each part of the slope traces at a target of its own (RAMP_UP, RAMP_TOP)\n'
      '  block "坂道登り" trace right {\n'
      '    speed      60\n'
      "    target     RAMP_UP  # aek: ignore[L010] the flat's calibration does not hold up the ramp\n"
      '    pwm_offset 3\n'
      '    correct    R\n'
      '    until area rect (4300 mm, 1500 mm) .. (4395 mm, 1900 mm)  # the top of the ramp: x 4380\n',
      '  block "坂道登り" trace right {\n'
      '    speed      60\n'
      "    target     RAMP_UP  # aek: ignore[L010] the flat's calibration does not hold up the ramp\n"
      '    pwm_offset 3\n'
      '    correct    R\n'
      '    until area rect (4300 mm, 1500 mm) .. (4395 mm, 1900 mm)  # the top of the ramp: x 4380\n'
      '  }\n'
      "  # on the ramps the reading follows the body's tilt from the floor: up the ramp the body leans\n"
      '  # about 13 deg into it (pitch 5.5 deg plus the 7.6 deg ramp), the sensor all but touches the\n'
      '  # floor and white reads about 353, black 609; down it the tilt is -13 deg, white about 608,\n'
      '  # black 767. The calibrated target (602) is at black on the way up and at white on the way\n'
      '  # down, so each part of the slope traces at a target of its own (RAMP_UP, RAMP_TOP)\n'
      '  block "坂道前マーカー" navigate to (4600 mm, 1723 mm) {\n'
      '    speed 60\n'
      '    pd    0.8 10.0\n'
      '    until area rect (4500 mm, 1500 mm) .. (4670 mm, 1900 mm)  # the axle is on the ramp (i'
      'ts foot: 4680)\n'),
     'swap-blocks: garage: blocks "坂道前マーカー" and "坂道登り" swapped'),
    ('L030', 'in_2010.aek',
     ('  block "下直線" trace left {\n'
      '    speed   FAST\n'
      '    correct N, J\n'
      '    until {\n'
      '      area rect (4500 mm, 250 mm) .. (4700 mm, 800 mm)\n'
      '      # already on the curve, below K, when x is far short (a shortcut that\n'
      '      # joined below the I bands left it 500 mm short)\n'
      '      area rect (4300 mm, 650 mm) .. (5460 mm, 850 mm)\n'
      '      time 25 s -> abort "lost the line on the bottom"\n'
      '    }\n'
      '  }\n'
      '  block "Kカーブ" trace left {\n',
      '  block "Kカーブ" trace left {\n'),
     'delete-block: bottom."下直線": block `block "下直線" trace left { speed FAST correct N, …` deleted'),
    ('L044', 'out_2010.aek',
     ('  block "ループ脱出" turn to EXIT_HEADING {\n'
      '    speed     40\n'
      '    tolerance 3 deg\n'
      '    until time 4 s\n'
      '  }\n'
      '  block "ライン復帰" straight {\n',
      '  block "ライン復帰" straight {\n'),
     'delete-block: seesaw."ループ脱出"'),
    ('L042', 'out_2010.aek',
     ('  block "坂道前マーカー" navigate to (4600 mm, 1723 mm) {\n'
      '    speed 60\n'
      '    pd    0.8 10.0\n'
      '    until area rect (4500 mm, 1500 mm) .. (4670 mm, 1900 mm)  # the axle is on the ramp (i'
      'ts foot: 4680)\n'
      '  }\n'
      "  # on the ramps the reading follows the body's tilt from the floor: up the ramp the body leans\n",
      "  # on the ramps the reading follows the body's tilt from the floor: up the ramp the body leans\n"),
     'delete-block: garage."坂道前マーカー"'),
    ('L041', 'out_2010.aek',
     ('const LOOP_CENTER  = (207 mm, 3375 mm)\n',
      'const LOOP_CENTER  = (414 mm, 3375 mm)\n'),
     'number-length: const LOOP_CENTER: `207 mm` -> `414 mm` (x2)'),
    # the same, from the campaign's second sample (benchmarks/mutants.py --seed 2)
    ('L041', 'out_2010.aek',
     ('  block "ガレージ手前まで" trace right {\n'
      '    speed   40\n'
      '    correct E, N\n'
      '    until area rect (3580 mm, 1500 mm) .. (3620 mm, 1850 mm)\n'
      '  }\n'
      '  block "ガレージ前減速" trace right {\n'
      '    speed 20\n'
      '    until area rect (3510 mm, 1500 mm) .. (3550 mm, 1850 mm)\n',
      '  block "ガレージ前減速" trace right {\n'
      '    speed 20\n'
      '    until area rect (3510 mm, 1500 mm) .. (3550 mm, 1850 mm)\n'
      '  }\n'
      '  block "ガレージ手前まで" trace right {\n'
      '    speed   40\n'
      '    correct E, N\n'
      '    until area rect (3580 mm, 1500 mm) .. (3620 mm, 1850 mm)\n'),
     'swap-blocks: garage: blocks "ガレージ手前まで" and "ガレージ前減速" swapped'),
    ('L046', 'out_2010.aek',
     ('  block "ループ手前再捕捉" trace left {\n',
      '  block "ループ手前再捕捉" trace right {\n'),
     'method: seesaw."ループ手前再捕捉": `trace left` -> `trace right`'),
    ('L044', 'in_2010.aek',
     ('  block "南西へ向く" turn to 225 deg {\n'
      '    speed     60\n'
      '    pd        3.0 0.0\n'
      '    tolerance 3 deg\n'
      '    until time 3 s\n'
      '  }\n'
      '  block "G線へ" straight {\n'
      '    speed 20\n'
      '    until {\n'
      '      color black for 2\n'
      '      distance 350 mm -> recover\n'
      '    }\n',
      '  block "G線へ" straight {\n'
      '    speed 20\n'
      '    until {\n'
      '      color black for 2\n'
      '      distance 350 mm -> recover\n'
      '    }\n'
      '  }\n'
      '  block "南西へ向く" turn to 225 deg {\n'
      '    speed     60\n'
      '    pd        3.0 0.0\n'
      '    tolerance 3 deg\n'
      '    until time 3 s\n'),
     'swap-blocks: route_back: blocks "南西へ向く" and "G線へ" swapped'),
    ('L044', 'out_2010.aek',
     ('  block "ループ脱出" turn to EXIT_HEADING {\n'
      '    speed     40\n'
      '    tolerance 3 deg\n'
      '    until time 4 s\n'
      '  }\n'
      '  block "ライン復帰" straight {\n'
      '    speed REJOIN\n'
      '    until {\n'
      '      color black for 2\n'
      '      distance 700 mm -> recover\n'
      '    }\n',
      '  block "ライン復帰" straight {\n'
      '    speed REJOIN\n'
      '    until {\n'
      '      color black for 2\n'
      '      distance 700 mm -> recover\n'
      '    }\n'
      '  }\n'
      '  block "ループ脱出" turn to EXIT_HEADING {\n'
      '    speed     40\n'
      '    tolerance 3 deg\n'
      '    until time 4 s\n'),
     'swap-blocks: seesaw: blocks "ループ脱出" and "ライン復帰" swapped'),
    ('L047', 'out_2010.aek',
     ('  block "坂道降り" navigate to SLOPE_AIM {\n'
      '    speed 60\n'
      '    pd    0.8 10.0\n'
      '    until area rect (3700 mm, 1500 mm) .. (3860 mm, 1900 mm)'
      '  # off the down ramp (its foot: x 3880)\n'
      '  }\n'
      '  block "ガレージ手前まで" trace right {\n'
      '    speed   40\n'
      '    correct E, N\n'
      '    until area rect (3580 mm, 1500 mm) .. (3620 mm, 1850 mm)\n',
      '  block "ガレージ手前まで" trace right {\n'
      '    speed   40\n'
      '    correct E, N\n'
      '    until area rect (3580 mm, 1500 mm) .. (3620 mm, 1850 mm)\n'
      '  }\n'
      '  block "坂道降り" navigate to SLOPE_AIM {\n'
      '    speed 60\n'
      '    pd    0.8 10.0\n'
      '    until area rect (3700 mm, 1500 mm) .. (3860 mm, 1900 mm)'
      '  # off the down ramp (its foot: x 3880)\n'),
     'swap-blocks: garage: blocks "坂道降り" and "ガレージ手前まで" swapped'),
]


def _mutant(file: str, edit: tuple[str, str]):
    from aekrunner.dsl.load import load

    path = ROOT / "courses" / file
    text = path.read_text(encoding="utf-8")
    robot = ROOT / "courses" / "robot_2010.aek"  # the profiles and light that both import
    if edit[0] not in text:
        shared = robot.read_text(encoding="utf-8")
        assert shared.count(edit[0]) == 1, edit[0]
        return load(str(path), text, files={str(robot): shared.replace(edit[0], edit[1])})
    assert text.count(edit[0]) == 1, edit[0]
    return load(str(path), text.replace(edit[0], edit[1]))


@pytest.mark.parametrize(("code", "file", "edit", "what"), SILENT_MUTANTS,
                         ids=[f"{'+'.join(c) if isinstance(c, tuple) else c}-{w.split(':')[0]}"
                              for c, _, _, w in SILENT_MUTANTS])
def test_the_rule_catches_the_campaigns_silent_mutant_of_its_kind(code, file, edit, what):
    """Each of these edits passed `aek check` and `aek lint` and broke the lap of its dry run
    (benchmarks/mutants.py, seed 1); now its rule, and only its rule, reports it."""
    from aekrunner.dsl.load import load
    from aekrunner.run.dryrun import dry_run
    from aekrunner.run.mapfacts import map_facts

    original = load(str(ROOT / "courses" / file))
    loaded = _mutant(file, edit)
    assert loaded.ok, loaded.diagnostics
    facts, _ = map_facts(loaded.strategy, str(ROOT / "courses" / file))
    assert [d.code for d in lint_loaded(original, facts, robot=ROBOT)] == []
    codes = set(code) if isinstance(code, tuple) else {code}
    assert {d.code for d in lint_loaded(loaded, facts, robot=ROBOT)} == codes
    # the premise: the edit breaks the lap that the original finishes in the garage
    summary = dry_run(loaded, seed=1, disturbance="none").summary
    assert not (summary["result"] == "finished" and summary["in_garage"]), what
# ---- L027 / L028: an area that a line trace never reaches ------------------------------------

def _trace(name: str, area: str, guard: str = "time 5 s -> abort") -> str:
    """A trace block of three lines: its `area` is on the second, at column 13."""
    return f'  block "{name}" trace left {{ speed 50 pd 1 1\n    until {{ area {area}\n {guard} }} }}\n'


def _main(*blocks: str) -> str:
    """A strategy of one section: the k-th three-line block's area is on line 6 + 3 k."""
    return LIGHT + "section main {\n" + "".join(blocks) + "}"


def _messages(code: str, body: str, facts: MapFacts = FACTS) -> list[tuple[int, str, str | None]]:
    loaded = check_text(body)
    assert loaded.ok, loaded.diagnostics
    return [(d.span.line, d.summary, d.help) for d in lint_loaded(loaded, facts) if d.code == code]


def test_l027_says_how_far_the_line_passes_and_where():
    off = "rect (900 mm, 600 mm) .. (1100 mm, 700 mm)"
    [(line, message, help)] = _messages("L027", _main(_trace("b", off)))
    assert line == 6
    assert "passes 100 mm away, nearest at (900, 500)" in message
    assert "ends only on `time 5 s`" in message
    assert "(900 mm, 500 mm)" in help


def test_l027_checks_line_traces_only_and_leaves_fences_alone():
    off = "circle (1000 mm, 620 mm) r 20 mm"  # 100 mm off the line
    assert _only("L027", _main(_trace("b", off))) == [(6, 13)]
    assert _only("L027", _main(_trace("b", "circle (1000 mm, 620 mm) r 80 mm"))) == []  # 40 mm: near
    # through a constant
    assert _only("L027", "const SPOT = " + off + "\n" + _main(_trace("b", "SPOT"))) == [(7, 13)]
    # an area that aborts is a fence, meant never to hold
    assert _only("L027", _main(_trace("b", off + ' -> abort "left the line"', "time 5 s"))) == []
    # a navigate block drives off the line to its target (L002 checks its area)
    nav = ('section main {\n  block "n" navigate to (1000 mm, 620 mm) { speed 30 pd 1 1\n'
           f'    until {{ area {off}\n time 5 s -> abort }} }}\n}}')
    assert _only("L027", nav) == []
    # a map without the strategy's side: nothing to compare with
    loaded = check_text('strategy "t"\ncourse etrobo2010 in\n' + _main(_trace("b", off)), header=False)
    assert [d.code for d in lint_loaded(loaded, FACTS) if d.code == "L027"] == []


@settings(max_examples=200, deadline=None)
@given(x=st.integers(100, 1800), width=st.integers(1, 100), y1=st.integers(300, 700),
       y2=st.integers(300, 700))
def test_l027_warns_exactly_when_the_area_is_over_50_mm_from_the_line(x, width, y1, y2):
    if y1 == y2:
        return
    area = f"rect ({x} mm, {y1} mm) .. ({x + width} mm, {y2} mm)"
    far = min(y1, y2) > 550 or max(y1, y2) < 450  # the line is y = 500
    assert bool(_only("L027", _main(_trace("b", area)))) == far


FIRST = "rect (1200 mm, 400 mm) .. (1300 mm, 600 mm)"
BEHIND = "rect (500 mm, 400 mm) .. (600 mm, 600 mm)"


def test_l028_says_where_the_robot_is_and_how_far_behind():
    [(line, message, help)] = _messages("L028", _main(_trace("a", FIRST), _trace("b", BEHIND)))
    assert line == 9
    assert "reached the area of block `a`, at (1200, 500) on the `out` line" in message
    assert "passes this area 600 mm before that (last at (600, 500))" in message
    assert "never comes back to it" in message  # an open line
    assert "further on than the area of block `a`, at (1200, 500)" in help


def test_l028_the_blocks_that_keep_the_robots_place():
    def between(block: str) -> list[tuple[int, int]]:
        return _only("L028", _main(_trace("a", FIRST), block, _trace("b", BEHIND)))

    # a stop, a forward straight and a trace that ends on a distance leave the robot no further back
    assert between('  block "s" stop { until time 1 s }\n') == [(10, 13)]
    assert between('  block "s" straight { speed 30 until distance 100 mm }\n') == [(10, 13)]
    assert between('  block "s" trace left { speed 30 pd 1 1 until distance 100 mm }\n') == [(10, 13)]
    # a navigate, a turn and a reversing straight leave its place unknown: no claim
    assert between('  block "s" navigate to (500 mm, 500 mm) { speed 30 pd 1 1 until time 1 s }\n') == []
    assert between('  block "s" turn by 180 deg { speed 30 }\n') == []
    assert between('  block "s" straight { speed -30 until distance 100 mm }\n') == []
    # after a navigate, a trace that ends on an area says again where the robot is
    nav = '  block "n" navigate to (100 mm, 500 mm) { speed 30 pd 1 1 until time 1 s }\n'
    assert _only("L028", _main(nav, _trace("a", FIRST), _trace("b", BEHIND))) == [(10, 13)]


def test_l028_every_way_into_the_block_must_agree():
    body = _main(_trace("a", FIRST), _trace("b", BEHIND))
    # `a` may end on its time guard anywhere past the start, before its area
    assert _only("L028", body.replace("time 5 s -> abort", "time 5 s", 1)) == []
    # a recovery that turns and then goes on into `b`: the robot may be anywhere
    recover = '\nsection recover {\n  block "r" turn by 90 deg { speed 20 until time 2 s -> main."b" }\n}'
    assert _only("L028", body.replace("time 5 s -> abort", "time 5 s -> recover", 1) + recover) == []
    # a branch by name from a block whose area lies on the line leads into `b` with its place
    assert _only("L028", body.replace(f"area {FIRST}", f'area {FIRST} -> "b"')) == [(9, 13)]


def test_l028_areas_close_together_and_the_line_near_them():
    # 100 mm of slack between where the robot is at least and the area: 50 mm round each
    def ending_at(x: int) -> list[tuple[int, int]]:
        second = f"rect (1000 mm, 400 mm) .. ({x} mm, 600 mm)"
        return _only("L028", _main(_trace("a", FIRST), _trace("b", second)))

    assert ending_at(1099) == [(9, 13)]
    assert ending_at(1101) == []
    # an area the line never comes near is L027's, not this rule's
    far = "rect (500 mm, 700 mm) .. (600 mm, 800 mm)"
    assert [c for c, _, _ in findings(_main(_trace("a", FIRST), _trace("b", far))) if c in ("L027", "L028")] \
        == ["L027"]


# a lap of 4000 mm: a square from the start at (100, 100), anticlockwise
SQUARE = MapFacts("square", 1200, 1200, {}, courses={"out": CourseLine(
    ((0.0, 100.0, 100.0), (1000.0, 1100.0, 100.0), (2000.0, 1100.0, 1100.0), (3000.0, 100.0, 1100.0),
     (4000.0, 100.0, 100.0)), closed=True)})


def test_l028_on_a_lap_only_what_is_more_than_half_a_lap_on():
    def lint(second: str) -> list[tuple[int, str, str | None]]:
        first = "rect (50 mm, 550 mm) .. (150 mm, 650 mm)"  # 3450..3550 mm along the lap
        return _messages("L028", _main(_trace("a", first), _trace("b", second)), SQUARE)

    # 2450..2550 mm: 3000 mm on round the lap, more than half of it
    [(_, message, _)] = lint("rect (550 mm, 1050 mm) .. (650 mm, 1150 mm)")
    assert "reaches it again only round the lap, 3000 mm on" in message
    # 450..550 mm: 1000 mm on, past the start; a second lap's business, not claimed
    assert lint("rect (550 mm, 50 mm) .. (650 mm, 150 mm)") == []


@settings(max_examples=200, deadline=None)
@given(a=st.integers(0, 1900), a_len=st.integers(1, 100), b=st.integers(0, 1900), b_len=st.integers(1, 100))
def test_l028_warns_exactly_when_the_area_ends_over_100_mm_before_the_last(a, a_len, b, b_len):
    first = f"rect ({a} mm, 400 mm) .. ({a + a_len} mm, 600 mm)"
    second = f"rect ({b} mm, 400 mm) .. ({b + b_len} mm, 600 mm)"
    # the robot is at least where the line comes within 50 mm of the first area, and no
    # further back than the start; the second must end over 50 mm before that
    at = max(a - 50, 0)
    assert bool(_only("L028", _main(_trace("a", first), _trace("b", second)))) == (b + b_len + 50 < at)


def _swapped(path: Path, text: str, first: str, second: str) -> str:
    """The text with two blocks (named once each in the file) written in each other's place."""
    from aekrunner.dsl import ast as A
    from aekrunner.dsl.load import load

    loaded = load(str(path), text)
    assert loaded.strategy is not None
    spans = {b.name: b.span for sec in loaded.strategy.items if isinstance(sec, A.Section)
             for b in sec.items if isinstance(b, A.Block)}
    a, b = sorted((spans[first], spans[second]), key=lambda s: s.start_byte)
    data = text.encode("utf-8")
    return (data[:a.start_byte] + data[b.start_byte:b.end_byte] + data[a.end_byte:b.start_byte]
            + data[a.start_byte:a.end_byte] + data[b.end_byte:]).decode("utf-8")


def _edited(text: str, old: str, new: str) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


# The silent failures about `area` end conditions in the mutation campaign of
# benchmarks/mutants.py (seed 1, its first 400 mutants: the ids are that run's), made again from
# the shipped strategies: (id, file, kind of edit, its arguments, the rule, the area it reports).
# Four of that kind stay beyond what can be shown without the run, and are not here: M0060 (the
# left side's two blocks swapped: `左直線` is also entered from the recovery, after a turn, from
# anywhere), M0196 and M0294 (`左直線` given the loop's circle, `右下まで` the area before the
# stairs: the robot leaves the line on `navigate` blocks between), M0262 (`シーソー登り` given
# the area of `シーソー手前`, which may end on its `distance` before reaching that area).
CAMPAIGN = [
    ("M0004", "out", "edit", ("rect (4950 mm, 1300 mm)", "rect (9900 mm, 1300 mm)"),
     ("L003", "L027"), "rect (9900 mm, 1300 mm)"),  # 4440 mm past the field's edge: L003 too
    ("M0282", "in", "edit", ("rect (1550 mm, 1250 mm) .. (1900 mm, 1320 mm)", "circle I_EAST r 60 mm"),
     "L027", "area circle I_EAST r 60 mm\n      time 30 s"),
    ("M0344", "in", "edit", ("(4700 mm, 800 mm)", "(4700 mm, 400 mm)"), "L027", "(4700 mm, 400 mm)"),
    ("M0397", "out", "edit", ("(0 mm, 400 mm) .. (700 mm, 800 mm)", "(0 mm, 400 mm) .. (-700 mm, 800 mm)"),
     "L027", "(-700 mm, 800 mm)"),
    ("M0117", "in", "edit", ("(4300 mm, 3300 mm)", "(4300 mm, -3300 mm)"), ("L003", "L028"),
     "(4300 mm, -3300 mm)"),
    ("M0027", "out", "swap", ("右直線", "右上カーブ"), "L028", "rect (4950 mm, 1300 mm)"),
    ("M0141", "in", "swap", ("G線～バンプ手前", "バンプ"), "L028", "rect (1550 mm, 1250 mm)"),
    ("M0272", "in", "swap", ("坂道後", "ノッチ周回"), "L028", "rect (3200 mm, 900 mm)"),
    ("M0321", "out", "swap", ("左下カーブ", "下直線"), "L028", "rect (550 mm, 0 mm)"),
    ("M0335", "in", "swap", ("スタート～左上", "左直線"), "L028", "rect (900 mm, 2950 mm)"),
    ("M0366", "in", "swap", ("ガレージ手前まで", "ガレージ前減速"), "L028", "rect (4250 mm, 2950 mm)"),
]


# a swap moves the other block's area further on too: the guard of the block that now comes first
# fires before the robot can trace that far (L030, along the line)
SWAP_ALSO = {
    "M0335": ("L030", 'time 10 s -> abort "did not reach the partitions"'),
    "M0366": ("L030", 'time 8 s -> abort "lost the line before the garage"'),
    # the plan's ideal run: the bump's trace, now first, ends on its guard 4.5 m short of its area
    "M0141": ("L041", 'time 15 s -> abort "lost the line on the bump"'),
}


@pytest.mark.parametrize(("mid", "side", "kind", "args", "code", "at"), CAMPAIGN,
                         ids=[str(c[0]) for c in CAMPAIGN])
def test_l027_l028_catch_the_campaigns_silent_area_mutants(mid, side, kind, args, code, at):
    from aekrunner.dsl.load import load
    from aekrunner.run.mapfacts import map_facts

    path = ROOT / "courses" / f"{side}_2010.aek"
    text = path.read_text(encoding="utf-8")
    mutant = _edited(text, *args) if kind == "edit" else _swapped(path, text, *args)
    assert mutant.count(at) == 1, at
    line = mutant[:mutant.index(at)].count("\n") + 1
    loaded = load(str(path), mutant)
    facts, _ = map_facts(loaded.strategy, str(path))
    # the one finding, at the area: nothing else spoke of this mutant before
    codes = code if isinstance(code, tuple) else (code,)
    expected = [(c, line) for c in codes]
    if mid in SWAP_ALSO:
        also, where = SWAP_ALSO[mid]
        assert mutant.count(where) == 1, where
        expected = sorted([*expected, (also, mutant[:mutant.index(where)].count("\n") + 1)],
                          key=lambda f: f[1])
    assert [(d.code, d.span.line) for d in lint_loaded(loaded, facts)] == expected


@pytest.mark.parametrize("code", ["L027", "L028"])
def test_l027_l028_the_pages_runs_end_on_the_time_guard(code):
    """The rules' premise, on their pages' examples: the block whose area is reported runs until
    its time guard, and the run aborts as the page says."""
    import re

    from aekrunner.dsl.load import load
    from aekrunner.run.dryrun import dry_run

    page = (ROOT / "docs" / "rules" / f"{code}.md").read_text(encoding="utf-8")
    source = re.search(r"```aek-lint\n(.*?)```", page, re.S).group(1)
    run = dry_run(load(f"{code}.aek", source), seed=1, disturbance="none")
    blocks = run.summary["blocks"]
    assert blocks[-1]["fired"] == "time 10 s"
    assert f"`{run.summary['result']} ({run.summary['reason']})`" in page
    assert f"at x {run.robot.plant.x_mm:.0f} mm" in page


def test_l030_reports_a_guard_that_fires_before_the_robot_has_moved():
    body = LIGHT + ('section main {\n  block "b" trace left { speed 80 pd 1 1\n'
                    '    until { color black\n    time %s -> abort } }\n}')
    [(line, message, help)] = _messages("L030", body % "10 ms")
    assert line == 7
    assert "before the robot has moved" in message and "2.4 mm in 0.01 s" in message
    assert help == "write `time 10 s`: the limit is in milliseconds"
    assert _messages("L030", body % "100 ms") == []  # 24 mm: the robot has crossed the line
    assert _messages("L030", body.replace(" -> abort", "") % "10 ms") == []  # the block's own end


def test_l003_reports_an_area_that_reaches_far_beyond_the_field():
    body = ('section main {\n  block "b" trace left { speed 50 pd 1 1\n'
            '    until { area rect (%s, 400 mm) .. (1100 mm, 600 mm)\n    time 9 s -> abort } }\n}')
    [(line, message, _)] = _messages("L003", LIGHT + body % "4500 mm")  # the field is 2000 mm wide
    assert line == 6 and "reaches x 4500 mm, more than half the field's size" in message
    assert _messages("L003", LIGHT + body % "2900 mm") == []  # over the edge: "past this line"
    assert _messages("L003", LIGHT + body % "-900 mm") == []
    assert len(_messages("L003", LIGHT + body % "-1100 mm")) == 1


def test_l030_along_the_line_the_guard_fires_before_the_area_comes():
    """With the map, the way to a trace's area is measured along the line from the furthest the
    robot can be when the block starts: here from where `a` ends (by x 350: the line comes
    within 50 mm of its area at x 250, since `a` starts at the line's start, and the robot's own
    error may take it 100 mm further) to x 1750, 1400 mm, of which the 270 mm/s it comes in at
    carry it 180 mm; at speed 30 (90 mm/s) that is about 13.6 s."""
    body = ('section main {\n  block "a" trace left { speed 90 pd 1 1\n'
            '    until { area rect (300 mm, 450 mm) .. (400 mm, 550 mm)\n    time 9 s -> abort } }\n'
            '  block "b" trace left { speed 30 pd 1 1\n'
            '    until { area rect (1800 mm, 450 mm) .. (1900 mm, 550 mm)\n    time %s -> abort } }\n'
            '  block "c" stop { until time 1 s -> finish }\n}')
    [(line, message, fix)] = _messages("L030", LIGHT + body % "10 s")
    assert line == 10
    assert "needs about 13.6 s for the 1400 mm along the line from where the block starts after " \
           "`a` ends in its area" in message
    assert fix is not None and "give the block more time" in fix
    assert _messages("L030", LIGHT + body % "16 s") == []
    # where `a` ends is not known when it ends on time: nothing is claimed
    unknown = body.replace("area rect (300 mm, 450 mm) .. (400 mm, 550 mm)\n    time 9 s -> abort",
                           "time 2 s")
    assert _messages("L030", LIGHT + unknown % "10 s") == []


def test_l033_a_trace_that_ends_at_the_garage_door_still_finishes_outside():
    """An area that reaches into the garage is a run that means to park; a line trace ending in it
    stands on the line, which runs past the garage (y 500 against the garage's 600..800)."""
    body = (LIGHT + 'section main {\n  block "b" trace left { speed 30 pd 1 1\n'
            '    until { area rect (1850 mm, 450 mm) .. (1900 mm, 650 mm)\n    time 20 s -> abort } }\n'
            '%s  block "s" stop { until time 1 s -> finish }\n}')
    [(line, message, _)] = _messages("L033", body % "")
    assert line == 6 and "where the `out` line it traces runs outside the garage" in message
    parks = ('  block "p" navigate to (1875 mm, 700 mm) { speed 30 pd 1 1\n'
             '    until { area rect (1850 mm, 650 mm) .. (1900 mm, 750 mm)\n    time 9 s -> abort } }\n')
    assert _messages("L033", body % parks) == []
    # a navigate (not a trace) into the same area may stand inside the garage: quiet
    assert _messages("L033", body.replace('trace left', 'navigate to (1875 mm, 620 mm)') % "") == []


# an L: east along y = 500 to x 1000, then north up x = 1000
ELL = MapFacts("ell", 2000, 1200,
               {"out": [(float(x), 500.0, 0.0) for x in range(0, 1001, 20)]
                + [(1000.0, float(y), 90.0) for y in range(520, 1001, 20)]},
               courses={"out": CourseLine(((0.0, 0.0, 500.0), (1000.0, 1000.0, 500.0),
                                           (1500.0, 1000.0, 1000.0)), closed=False)})


def test_l012_a_correction_fires_where_the_trace_first_enters_its_area():
    """The values hold on the north leg, which the area takes in, so the first look is quiet; but
    the trace that arms it comes along the east leg and enters the area there first."""
    body = ('correction N { heading 90 deg  x 1000 mm  within rect (%s) }\n'
            'section main {\n  block "b" trace left { speed 30 pd 1 1 correct N\n'
            '    until { area rect (950 mm, 950 mm) .. (1050 mm, 1050 mm)\n    time 30 s -> abort } }\n'
            '  block "s" stop { until time 1 s -> finish }\n}')
    wide = "900 mm, 400 mm) .. (1100 mm, 1000 mm"
    [(line, message, _)] = _messages("L012", LIGHT + body % wide, ELL)
    assert line == 4
    assert message == ("correction `N` fires where block `b` first enters its area, at (900, 500) "
                       "on the `out` line, where the line runs at 0°, not its 90°")
    assert _messages("L012", LIGHT + body % "950 mm, 600 mm) .. (1050 mm, 1000 mm", ELL) == []


# a straight of 1000 mm with a 10 s guard: at an NXT balancer's speed (7.5 rad/s at command 100)
# speed 30 on 28.5 mm wheels covers at most 80 mm/s, so the guard must fire first; driven directly
# (about 18 rad/s at command 100) it covers 78..195 mm/s, and the guard need not fire
DIRECT = (LIGHT + '%s\nsection main {\n  block "n" straight { speed 30 until { distance 1000 mm\n'
          '    time 10 s -> abort } }\n  block "s" stop { until time 1 s -> finish }\n}')


def test_the_ideal_run_drives_a_direct_drive_robot_at_its_motors_speed():
    balancing = DIRECT % "profile r { wheel_radius 28.5 mm }"
    assert ("L041", 7, 5) in findings(balancing)
    for direct in ("profile r { wheel_radius 28.5 mm drive direct }",
                   "profile r extends spike_rehacks { }"):
        assert not [f for f in findings(DIRECT % direct) if f[0] == "L041"], direct
