"""End conditions and the condition collection, tick by tick."""

import math
import statistics

import pytest

from aekrunner.runtime.conditions import (
    CONDITIONS,
    AreaCondition,
    ColorCondition,
    ConditionSet,
    DistanceCondition,
    PitchCondition,
    SonarCondition,
    StepCondition,
    TimeCondition,
    TurnedCondition,
)
from aekrunner.runtime.light import BLACK, GRAY, WHITE
from aekrunner.runtime.state import SharedState


def feed(cond, state, rows):
    out = []
    for row in rows:
        for k, v in row.items():
            setattr(state, k, v)
        out.append(cond.check(state))
    return out


def test_registry_keys():
    assert set(CONDITIONS) == {"area", "distance", "time", "color", "step", "turned", "sonar",
                               "pitch"}
    assert all(CONDITIONS[k].kind == k for k in CONDITIONS)


def test_area_rect_and_circle():
    s = SharedState()
    rect = AreaCondition.rect(1150, 2650, 1250, 2750)
    assert feed(rect, s, [{"x": 1100, "y": 2700}, {"x": 1150, "y": 2700}, {"x": 1251, "y": 2700}]) \
        == [False, True, False]
    circle = AreaCondition.circle(1200, 2700, 50)
    assert feed(circle, s, [{"x": 1240, "y": 2731}, {"x": 1240, "y": 2730}]) == [False, True]


def test_distance_since_block_start():
    s = SharedState()
    s.distance = 1000.0
    c = DistanceCondition(200.0)
    c.start(s)
    assert feed(c, s, [{"distance": 1100.0}, {"distance": 1199.9}, {"distance": 1200.0}]) \
        == [False, False, True]
    c.start(s)  # backing up 200 mm from 1200 also counts
    assert feed(c, s, [{"distance": 1050.0}, {"distance": 1000.0}]) == [False, True]


def test_pitch_either_way_held_for_a_duration():
    s = SharedState()
    c = PitchCondition(5.0, hold_ms=8)
    c.start(s)
    rows = [(0, 4.0), (4, 5.5), (8, 6.0), (12, -7.0), (16, 3.0), (20, -5.5), (24, -6.0), (28, -9.0)]
    # over 5 deg from 4 ms on, held 8 ms at 12 ms; the dip at 16 ms starts the count again
    assert feed(c, s, [{"time_ms": t, "pitch": p} for t, p in rows]) \
        == [False, False, False, True, False, False, False, True]
    instant = PitchCondition(5.0)
    instant.start(s)
    assert feed(instant, s, [{"time_ms": 0, "pitch": 5.0}, {"time_ms": 4, "pitch": -5.01}]) \
        == [False, True]


def test_time_since_block_start():
    s = SharedState()
    s.time_ms = 12_000
    c = TimeCondition(5000)
    c.start(s)
    assert feed(c, s, [{"time_ms": 16_996}, {"time_ms": 17_000}]) == [False, True]


def test_color_held_for_consecutive_samples():
    s = SharedState()
    c = ColorCondition("black", samples=3)
    c.start(s)
    seq = [BLACK, BLACK, GRAY, BLACK, BLACK, BLACK, BLACK]
    assert feed(c, s, [{"color": v} for v in seq]) == [False] * 5 + [True, True]
    g = ColorCondition(GRAY)
    g.start(s)
    assert feed(g, s, [{"color": WHITE}, {"color": GRAY}]) == [False, True]
    assert ColorCondition("blue").color == 6  # a hue's colour, from the colour sensor
    with pytest.raises(ValueError):
        ColorCondition("purple")


def test_step_standard_deviation_over_window():
    s = SharedState()
    c = StepCondition(threshold=5.0, window=4)
    c.start(s)
    samples = [600, 600, 600, 600, 602, 598, 600, 610, 590, 600]
    got = feed(c, s, [{"gyro": v} for v in samples])
    stds = [statistics.pstdev(samples[max(0, i - 3):i + 1]) if i >= 3 else 0.0
            for i in range(len(samples))]
    # windows: ... [600,602,598,600] -> 1.414; [602,598,600,610] -> 4.555; [598,600,610,590] -> 7.12
    assert stds[5] == pytest.approx(math.sqrt(2.0))
    assert stds[7] == pytest.approx(4.5552, abs=1e-4)
    assert stds[8] == pytest.approx(7.1239, abs=1e-4)
    assert got == [std > 5.0 for std in stds]
    assert got == [False] * 8 + [True, True]
    assert c.last_std == pytest.approx(stds[-1])


def test_step_window_restarts_at_block_start_and_stays_exact():
    s = SharedState()
    c = StepCondition(threshold=1.0, window=5)
    c.start(s)
    for k in range(10_000):
        s.gyro = 600.0 + (k % 7) * 0.5
        c.check(s)
    window = [600.0 + (k % 7) * 0.5 for k in range(9_995, 10_000)]
    assert c.last_std == pytest.approx(statistics.pstdev(window), abs=1e-9)
    c.start(s)
    s.gyro = 900.0
    assert [c.check(s) for _ in range(4)] == [False] * 4  # not full yet
    assert c.check(s) is False and c.last_std == 0.0  # five equal samples


def test_turned_angle_either_way():
    s = SharedState(heading=90.0)
    c = TurnedCondition(45.0)
    c.start(s)
    assert feed(c, s, [{"heading": 120.0}, {"heading": 135.0}]) == [False, True]
    c.start(s)  # from 135
    assert feed(c, s, [{"heading": 100.0}, {"heading": 90.0}]) == [False, True]
    full = TurnedCondition(360.0)
    full.start(s)
    assert feed(full, s, [{"heading": 440.0}, {"heading": 450.0}]) == [False, True]


def test_sonar_below():
    s = SharedState()
    c = SonarCondition(300.0)
    assert feed(c, s, [{"sonar_mm": math.inf}, {"sonar_mm": 300.0}, {"sonar_mm": 299.0}]) \
        == [False, False, True]


def test_condition_set_first_in_declaration_order_and_all_evaluated():
    s = SharedState()
    s.time_ms = 0
    black = ColorCondition("black", samples=2)
    timeout = TimeCondition(5000)
    cs = ConditionSet([black, timeout])
    cs.start(s)
    assert cs.reads == ("color", "time_ms")
    s.color = BLACK
    assert cs.check(s) == -1  # one black sample so far
    s.time_ms = 5000
    assert cs.check(s) == 0  # both hold now; the first declared wins
    s.color = WHITE
    assert cs.check(s) == 1
    # the colour counter advanced even while another condition was being reported
    cs2 = ConditionSet([TimeCondition(0), ColorCondition("black", samples=2)])
    cs2.start(s)
    s.color = BLACK
    assert cs2.check(s) == 0
    assert cs2.conditions[1]._run == 1
    assert cs2.check(s) == 0 and cs2.conditions[1].check(s)
    assert ConditionSet().check(s) == -1
