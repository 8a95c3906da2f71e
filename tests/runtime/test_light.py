"""Moving average, normalisation and colour classification."""

import functools
import math
import operator

import pytest
from hypothesis import given
from hypothesis import strategies as st

from aekrunner.runtime.light import (
    BLACK,
    COLOR_CODES,
    GRAY,
    NXT_NOMINAL,
    WHITE,
    HueClasses,
    LightCalibration,
    MovingAverage,
    hsv,
    sum_in_order,
)


def test_moving_average_fills_then_slides():
    ma = MovingAverage(4)
    outs = [ma.add(v) for v in (400, 420, 440, 460, 480, 800)]
    assert outs == [400.0, 410.0, 420.0, 430.0, 450.0, pytest.approx((440 + 460 + 480 + 800) / 4)]
    assert ma.value == pytest.approx(545.0)


def test_moving_average_removes_a_flicker_period():
    # a lamp flicker that repeats every 4 samples averages out exactly with a window of 4
    ma = MovingAverage(4)
    wave = [500 + d for d in (30, 0, -30, 0)]
    outs = [ma.add(wave[k % 4]) for k in range(40)]
    assert all(o == pytest.approx(500.0) for o in outs[3:])


def test_moving_average_does_not_drift():
    ma = MovingAverage(7)
    for k in range(100_000):
        ma.add(400.0 + (k * 37 % 101) * 0.123456789)
    last = [400.0 + (k * 37 % 101) * 0.123456789 for k in range(100_000 - 7, 100_000)]
    assert ma.value == pytest.approx(sum(last) / 7, abs=1e-9)


def test_moving_average_window_one_and_reset():
    ma = MovingAverage(1)
    assert ma.add(3.0) == 3.0 and ma.add(5.0) == 5.0
    ma.reset()
    assert ma.value == 0.0 and ma.add(7.0) == 7.0
    with pytest.raises(ValueError):
        MovingAverage(0)


def test_normalise_nxt_and_ev3():
    nxt = LightCalibration(white=400, black=800)
    assert nxt.normalise(400) == 0.0 and nxt.normalise(800) == 1.0
    assert nxt.normalise(600) == pytest.approx(0.5)
    assert nxt.normalise(900) == pytest.approx(1.25)  # not clamped
    assert nxt.polarity == 1
    ev3 = LightCalibration(white=55, black=0)  # reflect mode falls with darkness
    assert ev3.normalise(55) == 0.0 and ev3.normalise(0) == 1.0
    assert ev3.normalise(11) == pytest.approx(0.8)
    assert ev3.polarity == -1


def test_classify_with_gray_thresholds_midway():
    cal = LightCalibration(white=420, black=780, gray=580)
    # raw thresholds midway: (420+580)/2 = 500 and (580+780)/2 = 680
    lo, hi = cal.thresholds
    assert lo == pytest.approx((500 - 420) / 360) and hi == pytest.approx((680 - 420) / 360)
    assert [cal.classify(v) for v in (420, 499, 500, 600, 679, 680, 780)] == [
        WHITE, WHITE, GRAY, GRAY, GRAY, BLACK, BLACK]


def test_classify_without_gray_is_white_or_black():
    cal = LightCalibration(white=400, black=800)
    assert cal.thresholds == (0.5, 0.5)
    got = [cal.classify(v) for v in (400, 599, 600, 601, 800)]
    assert got == [WHITE, WHITE, BLACK, BLACK, BLACK]
    assert not cal.has_gray


def test_classify_ev3_with_gray():
    cal = LightCalibration(white=55, black=5, gray=25)
    # raw thresholds 40 and 15
    assert [cal.classify(v) for v in (55, 41, 40, 16, 15, 5)] == [
        WHITE, WHITE, GRAY, GRAY, BLACK, BLACK]


def test_nominal_and_codes():
    assert (NXT_NOMINAL.white, NXT_NOMINAL.gray, NXT_NOMINAL.black) == (400.0, 600.0, 800.0)
    assert COLOR_CODES == {"white": WHITE, "gray": GRAY, "black": BLACK, "red": 3, "yellow": 4,
                           "green": 5, "blue": 6}


def test_calibration_errors():
    with pytest.raises(ValueError):
        LightCalibration(500, 500)
    with pytest.raises(ValueError):
        LightCalibration(400, 800, gray=900)


@given(st.lists(st.floats(-1e6, 1e6), max_size=64))
def test_sum_in_order_rounds_once_per_addition_on_every_python(values):
    """The moving average's sum after a lap is the plain left-to-right one (Python 3.12's `sum()`
    compensates; the runtime and the C runtime must not depend on it)."""
    assert sum_in_order(values) == functools.reduce(operator.add, values, 0.0)


def test_sum_in_order_does_not_compensate_and_the_mean_keeps_it():
    lap = [1e16, 1.0, -1e16]
    assert sum_in_order(lap) == 0.0 and math.fsum(lap) == 1.0
    avg = MovingAverage(3)
    for v in lap:
        mean = avg.add(v)
    assert mean == 0.0  # the lap's sum, recomputed in order: the 1.0 is rounded away


@pytest.mark.parametrize("rgb, hue", [((1000, 0, 0), 0.0), ((1000, 1000, 0), 60.0),
                                      ((0, 1000, 0), 120.0), ((0, 1000, 1000), 180.0),
                                      ((0, 0, 1000), 240.0), ((1000, 0, 1000), 300.0),
                                      ((1000, 0, 500), 330.0)])
def test_hsv_of_the_primaries_and_between(rgb, hue):
    h, s, v = hsv(*rgb)
    assert h == pytest.approx(hue)
    assert s == 100.0
    assert v == pytest.approx(1000 * 100 / 1024)


def test_hsv_of_greys_and_black():
    assert hsv(0, 0, 0) == (0.0, 0.0, 0.0)
    assert hsv(512, 512, 512) == (0.0, 0.0, 50.0)


@given(st.tuples(*[st.integers(0, 1024)] * 3))
def test_hsv_agrees_with_colorsys(rgb):
    import colorsys
    h, s, v = hsv(*map(float, rgb))
    H, S, V = colorsys.rgb_to_hsv(*(c / 1024 for c in rgb))
    assert 0.0 <= h < 360.0
    assert h == pytest.approx((H * 360.0) % 360.0, abs=1e-9) or abs(h - H * 360.0) == pytest.approx(360.0)
    assert s == pytest.approx(S * 100.0)
    assert v == pytest.approx(V * 100.0)


def test_hue_classes_pick_the_first_range_that_holds_and_wrap_through_red():
    classes = HueClasses([("red", 330.0, 20.0), ("yellow", 35.0, 75.0), ("blue", 180.0, 260.0)],
                         35.0, 10.0)
    assert classes.classify(350.0, 80.0, 50.0) == COLOR_CODES["red"]
    assert classes.classify(10.0, 80.0, 50.0) == COLOR_CODES["red"]
    assert classes.classify(50.0, 80.0, 50.0) == COLOR_CODES["yellow"]
    assert classes.classify(220.0, 80.0, 50.0) == COLOR_CODES["blue"]
    assert classes.classify(120.0, 80.0, 50.0) == -1  # no range holds it
    assert classes.classify(220.0, 20.0, 50.0) == -1  # too grey
    assert classes.classify(220.0, 80.0, 5.0) == -1   # too dark
