"""Numbers a run could not survive are refused by `aek check`, at the number, with the range.

`1e999` is infinity to a float and `1e308` overflows once multiplied by a gain: before, such
strategies checked clean and then crashed `aek run` with an internal error.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from dsl_helpers import check_text, codes
from hypothesis import given, settings
from hypothesis import strategies as st
from shipped import standalone

from aekrunner.dsl.load import load
from aekrunner.dsl.units import LIMITS, UNITS

ROOT = Path(__file__).resolve().parents[2]
OUT = standalone("out_2010.aek")  # with its robot written in: the cases edit the profiles too


def _errors(text: str):
    return [d for d in load("t.aek", text).diagnostics if d.is_error]


def _line_col(text: str, needle: str) -> tuple[int, int]:
    at = text.index(needle)
    return text.count("\n", 0, at) + 1, at - text.rfind("\n", 0, at)


# (what a team might write, the text put into OUT, the number flagged, the message's range)
CASES = [
    ("huge PD gains", ("    speed 40\n", "    speed 40\n    pd 1e308 1e308\n"), "1e308", "±1000000"),
    ("infinite time", ("time 3 s", "time 1e999 s"), "1e999 s", "±86400 s"),
    ("infinite smoothing", ("smoothing 4 ", "smoothing 1e999 "), "1e999", "±1000000"),
    ("infinite profile gain", ("  gains        rcx  #", "  k_f 1e999 1 1 1 #"), "1e999", "±1000000"),
    ("huge wheel", ("wheel_radius 40.8 mm", "wheel_radius 1e999 mm"), "1e999 mm", "±100 m"),
    ("correction far off", ("x 187 mm", "x 1e9 mm"), "1e9 mm", "±100 m"),
    ("infinite turn", ("turn to 90 deg", "turn to 1e999 deg"), "1e999 deg", "±36000 deg"),
    ("huge constant", ("const FAST       = 80", "const FAST       = 9e99"), "9e99", "±1000000"),
]


@pytest.mark.parametrize("name,edit,number,limit", CASES, ids=[c[0] for c in CASES])
def test_a_number_beyond_its_limit_is_an_error_at_the_number(name, edit, number, limit):
    old, new = edit
    assert old in OUT, f"{name}: the shipped strategy no longer has {old!r}"
    text = OUT.replace(old, new, 1)
    errors = _errors(text)
    assert errors, f"{name}: checks clean"
    first = errors[0]
    assert first.code == "E401"
    assert (first.span.line, first.span.column) == _line_col(text, number)
    assert f"`{number}` is too large" in first.summary and limit in first.summary


def test_the_limits_themselves_are_allowed():
    text = OUT.replace("time 3 s", "time 86400 s").replace("x 187 mm", "x 100 m")
    text = text.replace("const FAST       = 80", "const FAST       = 80\nconst HUGE = -1000000")
    assert not _errors(text)


@settings(max_examples=60, deadline=None)
@given(unit=st.sampled_from([None, *UNITS]), value=st.floats(allow_nan=False, allow_infinity=False))
def test_a_constant_is_refused_exactly_when_beyond_its_dimension(unit, value):
    written = repr(value)
    dim, scale = UNITS[unit] if unit else ("none", 1.0)
    canonical = float(written) * scale
    loaded = check_text(f"const X = {written}{' ' + unit if unit else ''}\nsection s {{ }}\n")
    refused = any(d.code == "E401" and "too large" in d.summary for d in loaded.diagnostics)
    assert refused == (not math.isfinite(canonical) or abs(canonical) > LIMITS[dim][0])


def test_a_long_chain_of_constants_written_backwards_resolves():
    chain = [f"const C{i} = C{i + 1}" for i in range(2000)] + ["const C2000 = 10 mm"]
    text = OUT.replace("const FAST", "\n".join(chain) + "\nconst FAST", 1)
    text = text.replace("distance 250 mm -> next", "distance C0 -> next", 1)
    assert not _errors(text)


def test_a_long_cycle_of_constants_is_reported_not_a_crash():
    chain = [f"const C{i} = C{i + 1}" for i in range(1500)] + ["const C1500 = C0"]
    loaded = check_text("\n".join(chain) + "\nsection s { }\n")
    assert "E212" in codes(loaded)
    assert all(c in ("E212", "E506") for c in codes(loaded))


def test_values_at_the_limits_run_without_an_internal_error(tmp_path):
    """What check lets through, run survives: the largest gains, a huge correction."""
    from aekrunner.cli import main

    text = re.sub(r"^    pd +[\d.]+ +[\d.]+", "    pid 999999 999999 999999", OUT, count=1, flags=re.M)
    text = text.replace("x 187 mm", "x 99999 mm")
    text = re.sub(r"gyro_offset\s+598", "gyro_offset 999999", text)
    path = tmp_path / "extreme.aek"
    path.write_text(text, encoding="utf-8")
    assert not _errors(text)
    for profile in ("sim", "実機1号"):
        status = main(["run", str(path), "--profile", profile, "--time-limit", "40",
                       "-o", str(tmp_path / profile), "--no-plots"])
        assert status in (0, 1), f"profile {profile}: exit {status}"
        assert (tmp_path / profile / "summary.json").is_file()
