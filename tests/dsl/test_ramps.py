"""Speed ramps: `speed A to B over D` changes a block's speed linearly along its length or time.

What is checked: the text round-trips through fmt, the plan holds the ramp in mm or ms, the
validator refuses what cannot ramp, the runtime's speed follows the ramp exactly (the trace's
forward command, and a property of the controller alone), lint reads the ramp's end speed and
the ramps that never get through their length, and the viewer and the graph show it.
"""

from __future__ import annotations

import pytest
from dsl_helpers import check_text, codes
from hypothesis import given
from hypothesis import strategies as st

from aekrunner import plan as P
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.fmt import format_strategy
from aekrunner.dsl.lint import lint_loaded
from aekrunner.runtime.controllers import Ramped, Straight, Turn
from aekrunner.runtime.state import SharedState

LIGHT = "light {\n  white 420\n  black 780\n}\n"


def ramp_of(speed_line: str, method: str = "straight", until: str = "distance 1500 mm") -> P.Block:
    loaded = check_text(f'section s {{\n  block "a" {method} {{\n    {speed_line}\n'
                        f"    until {until} -> finish\n  }}\n}}\n")
    assert loaded.ok, loaded.diagnostics
    block = compile_plan(loaded.checked).items[0]
    assert isinstance(block, P.Block)
    return block


def test_a_ramp_over_a_length_and_over_a_time_in_the_plan():
    b = ramp_of("speed 20 to 80 over 1 m")
    assert b.method.speed == 20 and b.ramp == P.SpeedRamp(to=80, over=1000.0, by="distance")
    b = ramp_of("speed 60 to 10 over 1500 ms")
    assert b.ramp == P.SpeedRamp(to=10, over=1500.0, by="time")
    assert ramp_of("speed 60").ramp is None


def test_a_ramp_round_trips_through_fmt():
    text = ('strategy "t"\n\nconst FAST = 80\n\nsection s {\n  block "a" straight {\n'
            "    speed 20 to FAST over 300 mm\n    until distance 1 m -> finish\n  }\n}\n")
    loaded = check_text(text, header=False)
    assert loaded.ok, loaded.diagnostics
    assert format_strategy(loaded.strategy) == text
    messy = text.replace("speed 20 to FAST over 300 mm", "speed   20   to FAST   over 300 mm")
    assert format_strategy(check_text(messy, header=False).strategy) == text


@pytest.mark.parametrize(("line", "method", "code", "message"), [
    ("speed 20 to 180 over 1 m", "straight", "E401", "the ramp's end speed"),
    ("speed 20 to 80 over 0 mm", "straight", "E401", "a ramp's `over` must be above 0"),
    ("speed 20 to 80 over 30 deg", "straight", "E301", "the ramp's `over`"),
    ("speed 20 to 80 mm over 1 m", "straight", "E304", ""),
    ("speed 10 to 40 over 300 mm", "turn by 90 deg", "E503", "a ramp over a length does not apply"),
    ("speed 10 to 40 over 300 mm", "scan left", "E503", "a ramp over a length does not apply"),
])
def test_what_cannot_ramp_is_refused_at_its_place(line, method, code, message):
    loaded = check_text(f'section s {{\n  block "a" {method} {{\n    {line}\n'
                        "    until time 3 s -> finish\n  }\n}\n")
    found = [d for d in loaded.diagnostics if d.is_error]
    assert [d.code for d in found] == [code], found
    assert message in found[0].summary
    assert found[0].span.line == 5  # the header's 2 lines, the section's and the block's


def test_a_ramp_over_a_time_turns_on_the_spot():
    b = ramp_of("speed 10 to 40 over 1 s", method="turn by 90 deg", until="time 3 s")
    assert b.ramp == P.SpeedRamp(to=40, over=1000.0, by="time")


def _state(distance: float = 0.0, time_ms: int = 0) -> SharedState:
    s = SharedState()
    s.distance, s.time_ms = distance, time_ms
    return s


@given(start=st.floats(-100, 100), to=st.floats(-100, 100), over=st.floats(1.0, 5000.0),
       done=st.floats(-2.0, 3.0))
def test_the_speed_is_linear_along_the_ramp_and_holds_after_it(start, to, over, done):
    ramped = Ramped(Straight(start), start, to, over, by_distance=True)
    state = _state(distance=1000.0)
    ramped.start(state)
    state.distance = 1000.0 + done * over
    ramped.update(state)
    part = min(abs(done), 1.0)  # backing up counts as driven, as `distance` counts it
    assert state.forward == pytest.approx(start + (to - start) * part, abs=1e-9)


def test_a_ramped_turn_still_ends_on_its_heading_and_turns_at_the_ramped_rate():
    inner = Turn(90.0, 10.0, relative=True, p=100.0)
    ramped = Ramped(inner, 10.0, 40.0, 1000.0, by_distance=False)
    state = _state(time_ms=0)
    ramped.start(state)
    state.time_ms = 500
    ramped.update(state)
    assert abs(state.turn) == pytest.approx(25.0)  # saturated at the ramp's 25 after half of it
    state.heading = 90.0
    ramped.update(state)
    assert ramped.finished


def test_a_dry_run_drives_the_ramp():
    from aekrunner.run.dryrun import dry_run

    loaded = check_text(LIGHT + 'section s {\n  block "加速" trace left {\n'
                        "    speed 20 to 80 over 1000 mm\n    pd    1.0 5.0\n"
                        "    until distance 1500 mm -> finish\n  }\n}\n")
    run = dry_run(loaded, seed=1, disturbance="none", time_limit_s=20)
    cols = run.result.trace.columns
    pairs = list(zip(cols["distance"], cols["forward"]))[:-1]  # the last: after the finish
    assert len(pairs) > 100, "no trace"
    for d, forward in pairs:  # sampled after the drive task set it from the odometer
        assert forward == pytest.approx(20.0 + 60.0 * min(abs(d), 1000.0) / 1000.0, abs=0.5)
    assert pairs[-1] > (1000.0, 80.0 - 1e-9)  # past the ramp's length, at its end speed


@pytest.mark.parametrize(("line", "method", "code", "at"), [
    ("speed 40 to 95 over 1 m", "straight", "L007", "95"),
    ("speed 30 to -10 over 1 s", "navigate to (100 mm, 100 mm)", "L022", "-10"),
    ("speed 0 to 40 over 300 mm", "straight", "L031", "speed"),
    ("speed 40 to 0 over 300 mm", "straight", "L031", "speed"),
])
def test_lint_reads_the_ramp(line, method, code, at):
    gains = "    pd 1.0 1.0\n" if method.startswith("navigate") else ""
    loaded = check_text(f'section s {{\n  block "a" {method} {{\n    {line}\n{gains}'
                        "    until distance 500 mm -> finish\n  }\n}\n")
    assert loaded.ok, loaded.diagnostics
    found = [d for d in lint_loaded(loaded) if d.code == code]
    assert len(found) == 1, codes(loaded)
    text = loaded.text.encode()[found[0].span.start_byte:found[0].span.end_byte].decode()
    assert text.startswith(at)


def test_lint_is_quiet_for_ramps_over_a_time_to_0():
    loaded = check_text('section s {\n  block "a" straight {\n    speed 40 to 0 over 2 s\n'
                        "    until time 3 s -> finish\n  }\n}\n")
    assert not [d for d in lint_loaded(loaded) if d.code in ("L007", "L022", "L031")]


def test_the_viewer_and_the_graph_show_the_ramp():
    from aekrunner.viewer.graph import build_graph, node_text
    from aekrunner.viewer.tables import tables_html

    loaded = check_text('section s {\n  block "a" straight {\n    speed 20 to 80 over 1 m\n'
                        "    until distance 1500 mm -> finish\n  }\n}\n")
    plan = compile_plan(loaded.checked)
    assert node_text(plan.items[0]) == "straight, speed 20 → 80 over 1000 mm"
    assert any(n.sub == "straight, speed 20 → 80 over 1000 mm" for n in build_graph(plan).nodes.values())
    assert "20 → 80 over 1000 mm" in tables_html(plan, None)
