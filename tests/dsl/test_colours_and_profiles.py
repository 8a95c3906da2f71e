"""Colours told by hue (the `light` block's hue ranges), the IMU heading and the built-in profiles."""

from __future__ import annotations

import pytest
from dsl_helpers import check_text, codes
from hypothesis import given
from hypothesis import strategies as st

from aekrunner import plan as P
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.fmt import format_strategy
from aekrunner.dsl.load import load


def plan_of(body: str) -> P.Plan:
    loaded = check_text(body)
    assert loaded.ok, loaded.diagnostics
    return compile_plan(loaded.checked)


STOP = 'section main { block "a" stop { until time 1 s } }\n'


def test_a_strategy_without_hue_colours_reads_no_colour_sensor():
    p = plan_of('section main { block "a" stop { until color gray } }\n')
    assert p.light.rgb is False
    assert p.light.hues == P.DEFAULT_HUES


def test_naming_a_hue_colour_in_a_condition_turns_the_colour_sensor_on():
    p = plan_of('section main { block "a" stop { until color blue for 3 -> finish } }\n')
    assert p.light.rgb is True
    (end,) = p.items[0].conditions
    assert (end.color, end.samples) == ("blue", 3)


def test_hue_ranges_saturation_and_brightness_compile():
    p = plan_of('''
        light {
          white      94
          black      6
          red        340 deg .. 15 deg
          blue       3.3 rad .. 4.4 rad
          saturation 30 %
          brightness 12
        }
    ''' + STOP)
    light = p.light
    assert light.rgb and (light.white, light.black) == (94, 6)
    assert [h.name for h in light.hues] == ["red", "yellow", "green", "blue"]
    red, yellow, _, blue = light.hues
    assert (red.lo_deg, red.hi_deg) == (340, 15)
    assert yellow == P.DEFAULT_HUES[1]
    assert blue.lo_deg == pytest.approx(189.076, abs=1e-3) and blue.hi_deg == pytest.approx(252.1, abs=0.1)
    assert (light.saturation_pct, light.brightness_pct) == (30, 12)


@pytest.mark.parametrize(("field", "code", "words"), [
    ("red 20 deg", "E402", "takes a hue range"),
    ("white 94 .. 96", "E402", "takes one value, not a range"),
    ("blue 180 deg .. 400 deg", "E401", "a hue is from 0 deg to 360 deg"),
    ("green 80 .. 170", "E303", "needs a unit"),
    ("saturation 120 %", "E401", "from 0 % to 100 %"),
    ("brightness -1", "E401", "from 0 % to 100 %"),
])
def test_bad_colour_fields_are_reported_where_they_are(field, code, words):
    loaded = check_text(f"light {{\n  {field}\n}}\n" + STOP)
    assert codes(loaded)[:1] == [code], loaded.diagnostics
    d = loaded.diagnostics[0]
    assert words in d.summary
    assert d.span.line == 4  # the field's line, after the two-line header and `light {`


def test_a_colour_named_twice_is_e208_like_any_light_key():
    loaded = check_text("light {\n  red 330 deg .. 20 deg\n  red 340 deg .. 10 deg\n}\n" + STOP)
    assert "E211" in codes(loaded) or "E208" in codes(loaded), loaded.diagnostics


@given(lo=st.integers(0, 360), hi=st.integers(0, 360))
def test_any_hue_range_formats_to_itself(lo, hi):
    text = (f'strategy "s"\n\nlight {{\n  blue {lo} deg .. {hi} deg\n}}\n\nsection main {{\n'
            '  block "a" stop {\n    until time 1 s\n  }\n}\n')
    loaded = load("t.aek", text)
    assert loaded.ok, loaded.diagnostics
    assert format_strategy(loaded.strategy) == text
    assert plan_of(f"light {{ blue {lo} deg .. {hi} deg }}\n" + STOP).light.hues[3] == \
        P.Hue("blue", lo, hi)


def test_the_builtin_spike_profile_is_extended_and_overridden():
    p = plan_of('profile robot extends spike_rehacks { wheel_radius 28 mm }\n' + STOP)
    prof = p.profiles["robot"]
    assert (prof.wheel_radius_mm, prof.half_tread_mm, prof.drive, prof.heading) == \
        (28.0, 56.0, "direct", "imu")


def test_a_chain_ending_in_a_builtin_takes_its_fields():
    p = plan_of('profile a extends spike_rehacks { }\nprofile b extends a { heading odometry }\n'
                + STOP)
    assert p.profiles["a"] == P.Profile(name="a", wheel_radius_mm=28.5, half_tread_mm=56.0,
                                        drive="direct", heading="imu")
    assert p.profiles["b"].heading == "odometry" and p.profiles["b"].drive == "direct"


def test_a_declared_profile_of_a_builtins_name_is_the_strategys_own():
    p = plan_of('profile spike_rehacks { wheel_radius 30 mm }\n' + STOP)
    assert p.profiles["spike_rehacks"] == P.Profile(name="spike_rehacks", wheel_radius_mm=30.0)


def test_an_unknown_base_suggests_the_builtins_too():
    loaded = check_text('profile robot extends spike_rehack { }\n' + STOP)
    assert codes(loaded) == ["E210"]
    assert "spike_rehacks" in (loaded.diagnostics[0].help or "")


def test_heading_takes_odometry_or_imu():
    assert plan_of('profile r { heading imu }\n' + STOP).profiles["r"].heading == "imu"
    loaded = check_text('profile r { heading gyro }\n' + STOP)
    assert codes(loaded) == ["E507"], loaded.diagnostics
