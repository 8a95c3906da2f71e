"""docs/tutorial.md tells the truth: its files run as it says, and its excerpts are in the files.

Every figure the tutorial quotes is measured here from a run on the default plant (the real
robot), with the tutorial's files or the shipped OUT strategy with the change the text describes.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from shipped import standalone

from aekrunner.common import DEFAULT_PLANT
from aekrunner.dsl.lint import lint_loaded
from aekrunner.dsl.load import load
from aekrunner.run.dryrun import dry_run
from aekrunner.run.report import render_summary

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = (ROOT / "docs" / "tutorial.md").read_text(encoding="utf-8")
FLAT = " ".join(TUTORIAL.split())  # the text with its line breaks as spaces, to find phrases in
EXCERPTS = re.findall(r"^```aek-excerpt (\S+)\n(.*?)^```", TUTORIAL, re.M | re.S)
OUTPUTS = re.findall(r"^```text\n(.*?)^```", TUTORIAL, re.M | re.S)

OUT = ROOT / "courses" / "out_2010.aek"
SHIPPED = standalone("out_2010.aek")  # edited as one file: with its robot written in
PIVOT_X = 1000.0         # the seesaw's pivot (map.md)
LEFT_EDGE_TOP = 3395.0   # the top straight's line (y 3405, 20 mm wide): its left edge, traced
RIGHT_EDGE_NOTCH = 1723.0  # the notch's lower lane (y 1713): its right edge, traced towards -x
SENSOR_AHEAD_MM = 70.0   # the light sensor's spot ahead of the axle (sim.md §12)


def test_the_tutorial_runs_on_the_default_plant():
    assert DEFAULT_PLANT == "real" and "`--plant real`, the default" in FLAT


def test_the_tutorial_has_its_steps():
    assert len(EXCERPTS) >= 6
    assert "```aek\n" in TUTORIAL


@pytest.mark.parametrize(("path", "excerpt"), EXCERPTS, ids=[f"{p}:{e.splitlines()[0]}" for p, e in EXCERPTS])
def test_each_excerpt_is_in_its_file(path, excerpt):
    assert excerpt in (ROOT / path).read_text(encoding="utf-8")


# ---- helpers ------------------------------------------------------------------------------------


def _number(pattern: str) -> float:
    """The number the tutorial gives where `pattern` (a regex with one group) matches."""
    m = re.search(pattern, FLAT)
    assert m, pattern
    return float(m.group(1))


def _output(marker: str) -> list[str]:
    """The lines of the tutorial's ```text block that contains `marker`."""
    (block,) = [b for b in OUTPUTS if marker in b]
    return block.splitlines()


def _shown_as_printed(block: list[str], summary: dict) -> None:
    """Each line of an `aek run` output the tutorial shows is what `aek run` prints for this run,
    but for the machine's timings (wall time, tasks), the files written, and elisions."""
    printed = render_summary(summary).splitlines()
    for line in block:
        if line == "..." or line.startswith(("simulated ", "tasks: ", "wrote ")):
            continue
        assert line in printed, (line, printed)


def _run(text: str, **kw):
    loaded = load(str(OUT), text)
    assert loaded.ok, loaded.diagnostics
    return dry_run(loaded, **kw)


def _replaced(old: str, new: str, text: str = SHIPPED) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


def _block(text: str, name: str) -> str:
    start = text.index(f'  block "{name}"')
    return text[start:text.index("\n  }\n", start) + 5]


def _section(text: str, name: str) -> str:
    start = text.index(f"section {name} {{")
    return text[start:text.index("\n}\n", start) + 3]


def _span(run, block: str) -> tuple[int, int]:
    events = run.result.trace.events
    start = next(e["t_ms"] for e in events if e["type"] == "block_start" and e["block"] == block)
    end = next(e["t_ms"] for e in events if e["type"] == "block_end" and e["block"] == block)
    return start, end


def _during(run, block: str, field: str) -> list[float]:
    """One column of the trace while ``block`` ran."""
    start, end = _span(run, block)
    cols = run.result.trace.columns
    return [v for t, v in zip(cols["t_ms"], cols[field]) if start <= t < end]


def _sensor(run, block: str) -> list[tuple[float, float, float]]:
    """(x, y) of the light sensor's spot and the raw reading, every 10 ms while ``block`` ran."""
    xs, ys, hs, light = (_during(run, block, f) for f in ("true_x", "true_y", "true_heading", "light_raw"))
    out = []
    for x, y, h, v in zip(xs, ys, hs, light):
        a = math.radians(h)
        out.append((x + SENSOR_AHEAD_MM * math.cos(a), y + SENSOR_AHEAD_MM * math.sin(a), v))
    return out


def _const(name: str) -> str:
    return re.search(rf"^const {name}\s+= (.+?)(?:\s+#.*)?$", SHIPPED, re.M).group(1)


def _point(name: str) -> tuple[float, float]:
    x, y = re.match(r"\((\S+) mm, (\S+) mm\)", _const(name)).groups()
    return float(x), float(y)


@pytest.fixture(scope="module")
def shipped():
    """The shipped OUT strategy, seed 1, no disturbances."""
    return _run(SHIPPED, seed=1)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """The shipped OUT strategy over the first 20 seeds under `default`, as `aek sweep` runs it."""
    import csv
    import json

    from aekrunner.cli import main

    out = tmp_path_factory.mktemp("sweep")
    assert main(["sweep", str(OUT), "--runs", "20", "--no-plots", "--no-progress", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    rows = {int(r["seed"]): r for r in csv.DictReader((out / "sweep.csv").open(encoding="utf-8"))}
    return summary, rows


# ---- steps 1 and 2: an empty file, the header and the first block -------------------------------


def test_an_empty_file_is_reported_as_shown(tmp_path, monkeypatch, capsys):
    from aekrunner.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "my_out.aek").write_text("", encoding="utf-8")
    assert main(["check", "my_out.aek", "--color", "never"]) == 1
    captured = capsys.readouterr()
    printed = [ln.rstrip() for ln in (captured.err + captured.out).splitlines()]
    shown = _output("error[E103]")
    assert [ln for ln in printed if ln] == [ln for ln in shown if ln]


FIRST = re.search(r"^```aek\n(.*?)^```", TUTORIAL, re.M | re.S).group(1)
K_F_LINES = re.search(r"^  # .*\n  k_f .*\n", FIRST, re.M).group(0)


def test_the_first_strategy_runs_as_shown():
    loaded = load("my_out.aek", FIRST)
    assert loaded.ok and lint_loaded(loaded, None) == []
    summary = dry_run(loaded, seed=1).summary
    assert summary["plant"] == "real"
    assert summary["result"] == "finished" and not summary["in_garage"]
    assert [b["name"] for b in summary["blocks"]] == ["スタート～シーソー"]
    assert summary["blocks"][0]["fired"].startswith("area rect")
    _shown_as_printed(_output("My OUT run on"), summary)
    assert summary["pwm_saturation_pct"] == 0.0
    assert f"saturates in none and is {summary['max_localisation_error_mm']:.1f} mm off" in FLAT
    # the team's gains are the rcx preset's with the pitch-rate gain at 60 %, as the text says
    from aekrunner.runtime.balancer import PRESETS

    rcx = list(PRESETS["rcx"].k_f)
    team = [float(v) for v in re.search(r"k_f\s+(.*)", FIRST).group(1).split()]
    assert team[:3] == rcx[:3] and team[3] == pytest.approx(0.6 * rcx[3], abs=1e-6)
    assert f"cut from {rcx[3]:.5f} to 60 %".replace("-", "−") in FLAT
    assert K_F_LINES.splitlines()[1] in SHIPPED  # the shipped profile's gains


def test_the_preset_s_full_pitch_rate_gain_rattles_and_slips():
    team = dry_run(load("my_out.aek", FIRST), seed=1)
    rcx = dry_run(load("my_out.aek", FIRST.replace(K_F_LINES, "  gains        rcx\n")), seed=1)
    s = rcx.summary
    assert f"saturates in {s['pwm_saturation_pct']:.2f} % of the balancer's ticks" in FLAT
    assert f"estimate is {s['max_localisation_error_mm']:.0f} mm off by the seesaw" in FLAT
    assert s["max_localisation_error_mm"] > 20 * team.summary["max_localisation_error_mm"]
    # the estimate runs ahead of the robot (towards -x): the encoders counted more than it rolled
    cols = rcx.result.trace.columns
    assert cols["true_x"][-1] - cols["x"][-1] > 0.5 * s["max_localisation_error_mm"]


# ---- step 3: defaults and the seesaw --------------------------------------------------------------


def test_the_seed_s_pd_gains_steer_with_the_pitch():
    assert re.search(r"^  pd     1\.0 5\.0  # was 0\.6/15", SHIPPED, re.M)
    ours = dry_run(load("my_out.aek", FIRST), seed=1).summary
    old = dry_run(load("my_out.aek", _replaced("    pd     1.0 5.0\n", "    pd     0.6 15.0\n", FIRST)),
                  seed=1).summary
    assert old["pwm_saturation_pct"] > 0.0 == ours["pwm_saturation_pct"]
    assert (f"with 0.6 / 15 in the block of step 2 the PWM saturates in {old['pwm_saturation_pct']:.2f} % "
            f"of the balancer's ticks, and the estimate is {old['max_localisation_error_mm']:.1f} mm off by "
            f"the seesaw, against none and {ours['max_localisation_error_mm']:.1f} mm with 1.0 / 5.0") in FLAT


def test_the_slow_block_over_the_pivot_runs_as_the_tutorial_says(shipped):
    assert int(_const("SEE_SLOW")) == 10 and _const("SEE_D3") == "160 mm" and int(_const("SEE_CLIMB")) == 40
    assert "drives 160 mm at speed 10" in FLAT and "`const SEE_CLIMB = 40`" in FLAT
    assert re.search(r'block "シーソー降り" navigate to BOARD_AIM \{\n    speed 30\n', SHIPPED)
    (slow,) = [b for b in shipped.summary["blocks"] if b["name"] == "反転直前減速"]
    assert f"from {slow['start']:.1f} s to {slow['end']:.1f} s" in FLAT
    speeds = _during(shipped, "反転直前減速", "speed_mm_s")
    assert speeds.index(max(speeds)) < speeds.index(min(speeds))
    assert f"comes off the climb at {max(speeds):.0f} mm/s and slows to {min(speeds):.0f} mm/s" in FLAT
    x = _during(shipped, "反転直前減速", "true_x")
    assert (f"{x[0] - PIVOT_X:.0f} mm before the pivot (x 1000), "
            f"and ends {x[-1] - PIVOT_X:.0f} mm before it") in FLAT
    # over the pivot in the next block, which is still running when the board tips
    cols = shipped.result.trace.columns
    start, end = _span(shipped, "シーソー降り")
    k = next(i for i, t in enumerate(cols["t_ms"]) if t >= start and cols["true_x"][i] <= PIVOT_X)
    assert cols["t_ms"][k] < end
    assert f"takes it over the pivot at {cols['speed_mm_s'][k]:.0f} mm/s" in FLAT
    (tipped,) = shipped.result.trace.of_type("seesaw_tipped")
    assert start <= tipped["t_ms"] < end and f"at {tipped['t_ms'] / 1000:.2f} s)" in FLAT
    down = max(_during(shipped, "シーソー降り", "speed_mm_s"))
    assert f"comes down the board at up to {down:.0f} mm/s. Driving down gently pays" in FLAT
    climbing = ("マーカー通過", "シーソー登り", "シーソー板上")
    climb = [p for b in climbing for p in _during(shipped, b, "pitch_deg")]
    assert f"by up to {max(climb):.0f} degrees in this run" in FLAT


def test_driving_down_the_board_faster_comes_down_faster(shipped):
    old = '  block "シーソー降り" navigate to BOARD_AIM {\n    speed 30\n'
    fast = _run(_replaced(old, old.replace("30", "60")), seed=1, time_limit_s=25)
    down = [max(_during(r, "シーソー降り", "speed_mm_s")) for r in (fast, shipped)]
    assert down[0] > down[1] + 50
    assert f"instead of 30, the robot comes down the board at up to {down[0]:.0f} mm/s" in FLAT


def test_the_rising_board_is_traced_at_a_target_of_its_own(shipped):
    white, black = (int(re.search(rf"^  {k}\s+(\d+)", SHIPPED, re.M).group(1)) for k in ("white", "black"))
    assert (white + black) / 2 == 602 and "reads the target 602 on the flat" in FLAT
    assert int(_const("BOARD_UP")) == 480 and "`BOARD_UP` (480)" in FLAT
    # traced at BOARD_UP the sensor runs on the edge, and the edge reads far less than 602 there
    spots = _sensor(shipped, "シーソー板上") + _sensor(shipped, "反転直前減速")
    assert abs(sum(y for _, y, _ in spots) / len(spots) - LEFT_EDGE_TOP) < 1.0
    assert sum(v for _, _, v in spots) / len(spots) < 602 - 50
    # at the flat's 50 % it runs inside the line
    lines = re.findall(r"^    target +BOARD_UP .*\n", SHIPPED, re.M)
    assert len(lines) == 2
    flat = SHIPPED
    for line in lines:
        flat = flat.replace(line, "")
    run = _run(flat, seed=1, time_limit_s=20)
    spots = _sensor(run, "シーソー板上") + _sensor(run, "反転直前減速")
    inside = sum(y for _, y, _ in spots) / len(spots) - LEFT_EDGE_TOP
    assert inside > 2.0 and f"the sensor runs {inside:.0f} mm inside the line in this run" in FLAT


def _edge_strikes(run, until_ms: int) -> list[dict]:
    return [e for e in run.result.trace.of_type("step_up") if e["t_ms"] < until_ms and 1400 <= e["x"] <= 1450]


def test_the_board_s_edge_needs_full_speed(shipped):
    assert int(_const("SEE_APP")) == 100
    assert len(_edge_strikes(shipped, 20000)) == 1 and "the wheels meet the edge once" in FLAT
    slower = _run(_replaced("const SEE_APP    = 100", "const SEE_APP    = 80"), seed=1, time_limit_s=20)
    strikes = _edge_strikes(slower, 20000)
    assert len(strikes) > 1 and f"they strike it {len(strikes)} times before they climb" in FLAT
    pitch = _during(slower, "マーカー通過", "pitch_deg") + _during(slower, "シーソー登り", "pitch_deg")
    assert f"the body leans to {max(pitch):.0f}°" in FLAT


MARKER = ('  block "マーカー通過" navigate to BOARD_AIM {\n'
          "    speed SEE_APP  # aek: ignore[L007] the board's edge needs it\n"
          "    pd    0.8 10.0\n")
TRACED = ('  block "マーカー通過" trace left {\n'
          "    speed SEE_APP  # aek: ignore[L007] the board's edge needs it\n")
GRAY = (1450.0, 1550.0)  # the marker before the seesaw: 100 mm along the line, centred on x 1500


def test_a_trace_over_the_marker_holds_its_course_only_on_the_gray_s_level(shipped):
    inner = [v for x, _, v in _sensor(shipped, "マーカー通過") if GRAY[0] + 10 <= x <= GRAY[1] - 10]
    assert len(inner) > 10
    assert f"the gray reads {min(inner):.0f} to {max(inner):.0f} as the robot crosses it" in FLAT
    trace = _run(_replaced(MARKER, TRACED), seed=1)
    assert trace.summary["result"] == "finished" and trace.summary["in_garage"]
    laps = (trace.summary["lap_time_s"], shipped.summary["lap_time_s"])
    assert "in {:.2f} s instead of {:.2f} s".format(*laps) in FLAT
    away = _run(_replaced(MARKER, TRACED + "    target 70 %\n"), seed=1, time_limit_s=30)
    assert away.summary["result"] != "finished" and "drove off the field" in away.summary["reason"]
    # the heading when the sensor last is over the marker
    spots = _sensor(away, "マーカー通過")
    last = max(k for k, (x, _, _) in enumerate(spots) if x >= GRAY[0])
    off = 180 - _during(away, "マーカー通過", "true_heading")[last]
    assert abs(off - _number(r"heads about (\d+)° off the line")) <= 1.0


# ---- step 4: coordinate corrections ---------------------------------------------------------------


def test_the_correction_points_listed_are_the_file_s():
    listed = re.search(r"many more points than the seed's table, (.*?)\. Their comments", FLAT).group(1)
    names = re.findall(r"`(\w+)`", listed)
    declared = set(re.findall(r"^correction (\w+) ", SHIPPED, re.M))
    assert len(names) >= 8 and set(names) <= declared
    assert re.search(r"^correction O \{ heading 180 deg  y 3395 mm ", SHIPPED, re.M)
    assert re.search(r"correct T1, T2\n", _block(SHIPPED, "スタート～シーソー"))


def test_without_its_corrections_the_run_misses_the_loop(sweep):
    bare, n = re.subn(r"^\s+correct\s.*\n", "", SHIPPED, flags=re.M)
    assert n >= 10
    run = _run(bare, seed=1, disturbance="default")
    s = run.summary
    assert s["reason"] == "could not find the line"
    assert f"the run ends `{s['result']} ({s['reason']})`" in FLAT

    def error_at_end(block):
        x, y, ex, ey = (_during(run, block, f)[-1] for f in ("true_x", "true_y", "x", "y"))
        return math.hypot(x - ex, y - ey), x, y

    assert f"the estimate is already {error_at_end('スタート～シーソー')[0]:.0f} mm off by the seesaw" in FLAT
    _, x, y = error_at_end("ループ内停止")
    rest = math.hypot(x - _point("LOOP_CENTER")[0], y - _point("LOOP_CENTER")[1])
    assert rest > 100 and f"comes to rest {rest:.0f} mm from the loop's centre, outside the loop" in FLAT
    assert [b["name"] for b in s["blocks"]][-2:] == ["ライン復帰", "その場で探索"]
    # with them, the same seed and faults: into the garage
    _, rows = sweep
    assert rows[1]["result"] == "finished" and rows[1]["in_garage"] == "true"
    assert "With the corrections the same run finishes in the garage" in FLAT


# ---- step 5: the loop; copying the sections it names, the placeholder garage and the L020 fix ---


def test_the_loop_stop_rolls_into_the_loop(shipped):
    centre, stop = _point("LOOP_CENTER"), _point("LOOP_STOP")
    assert "`const LOOP_CENTER = (207 mm, 3375 mm)`" in FLAT and centre == (207.0, 3375.0)
    assert f"a point {math.dist(centre, stop):.0f} mm before it" in FLAT
    x, y = _during(shipped, "ループ内停止", "true_x"), _during(shipped, "ループ内停止", "true_y")
    roll = math.hypot(x[-1] - x[0], y[-1] - y[0])
    rest = math.hypot(x[-1] - centre[0], y[-1] - centre[1])
    assert rest < 100  # the loop's circle is 100 mm in radius (the map)
    assert (f"by {roll:.0f} mm in this run, and it comes to rest inside the loop, "
            f"{rest:.0f} mm from its centre") in FLAT


def _without_unused_declarations(text: str) -> str:
    """Drops the `const` and `correction` lines whose name nothing else in the text uses."""
    lines = text.splitlines(keepends=True)
    out = []
    for line in lines:
        m = re.match(r"(?:const|correction) (\w+)", line)
        rest = text.replace(line, "")
        if m and not re.search(rf"\b{m.group(1)}\b", rest):
            continue
        out.append(line)
    return "".join(out)


def _before_step5() -> str:
    """The file when step 5 begins: the shipped one up to the seesaw, with what that part uses."""
    text = SHIPPED
    for name in ("left_side", "stairs", "garage", "recover"):
        text = text.replace(_section(text, name), "")
    return _without_unused_declarations(text)


def test_step5_works_as_written():
    pasted = "".join(_section(SHIPPED, n) for n in ("left_side", "stairs", "recover"))
    text = _before_step5() + "\n" + pasted
    # aek check names what the pasted blocks use and the file does not declare: names step 5 lists
    diags = load(str(OUT), text).diagnostics
    unknown = {re.search(r"`(\w+)`", d.summary).group(1): d.code for d in diags}
    listed = set(re.findall(r"`(\w+)`", re.search(r"may not declare yet: (.*?)\. `aek check`",
                                                 FLAT).group(1)))
    assert unknown and set(unknown) <= listed
    assert all(re.search(rf"\b{n}\b", pasted) for n in listed)
    assert unknown.get("garage") == "E204" and set(unknown.values()) <= {"E201", "E207", "E204"}
    decls = [ln for ln in SHIPPED.splitlines(keepends=True)
             if re.match(rf"(?:const|correction) (?:{'|'.join(unknown)})\b", ln)]
    at = text.index("\ndefaults {") + 1  # with the other declarations, above the sections
    text = text[:at] + "".join(decls) + text[at:]
    # the placeholder garage, before recover
    (place, stub), = re.findall(r"^```aek-insert before (section \S+)\n(.*?)^```", TUTORIAL, re.M | re.S)
    assert place == "section recover"
    at = text.index(place + " {")
    text = text[:at] + stub + "\n" + text[at:]
    loaded = load(str(OUT), text)
    assert loaded.ok, loaded.diagnostics
    found = [(d.code, d.summary) for d in lint_loaded(loaded, None)]
    assert [c for c, _ in found] == ["L035", "L020"]
    assert "`停止`" in found[1][1] and "`garage`" in found[1][1]  # and hence no way to finish
    run = dry_run(loaded, seed=1).summary
    blocks = run["blocks"]
    assert [b["name"] for b in blocks][-4:] == ["階段後ライン探索", "停止", "その場で探索", "左直線"]
    search, last = blocks[-2], blocks[-1]
    assert search["fired"].startswith("color black") and search["end"] - search["start"] < 0.5  # at once
    assert last["fired"] == "time 30 s" and "The shared guard fires after 30 s" in FLAT
    assert f"ends `{run['result']} ({run['reason']})`" in FLAT
    # the edit step 5 shows: the block ends the run, lint is quiet, and the run finishes
    (edit,) = re.findall(r"^```aek-edit\n(.*?)^```", TUTORIAL, re.M | re.S)
    name = re.match(r'  block "([^"]+)"', edit).group(1)
    assert edit == _block(SHIPPED, name)  # the last block of the shipped garage
    start = text.index(f'  block "{name}"')
    end = text.index("\n  }\n", start) + 5
    fixed = load(str(OUT), text[:start] + edit + text[end:])
    assert fixed.ok and lint_loaded(fixed, None) == []
    run = dry_run(fixed, seed=1).summary
    assert f"`{run['result']} ({run['reason']}), not in the garage, lap {run['lap_time_s']:.2f} s`" \
        in FLAT
    assert not run["in_garage"]


# ---- step 6: a block that fails, the stairs -------------------------------------------------------

REPLACES = re.findall(r"^```aek-replace (\S+) section (\S+)\n(.*?)^```", TUTORIAL, re.M | re.S)
FIRST_RISER, SECOND_RISER, STAIRS_END = 2600.0, 2900.0, 3200.0  # map.md


@pytest.fixture(scope="module")
def naive():
    (path, section, block), = REPLACES
    assert (ROOT / path) == OUT and section == "stairs"
    return SHIPPED.replace(_section(SHIPPED, section), block)


def test_the_naive_stairs_get_over_on_the_easy_run(naive):
    s = _run(naive, seed=1).summary
    assert s["result"] == "finished" and s["in_garage"]
    assert f"the lap even finishes, in {s['lap_time_s']:.2f} s" in FLAT


def test_the_naive_stairs_fall_where_the_tutorial_says(naive, sweep):
    run = _run(naive, seed=5, disturbance="default")
    s = run.summary
    assert s["result"] == "fell"
    last = s["blocks"][-1]
    assert (last["section"], last["name"]) == ("stairs", "一段目")
    _shown_as_printed(_output("seed 5, disturbances default"), s)
    (fell,) = run.result.trace.of_type("fell")
    assert SECOND_RISER < fell["x"] < STAIRS_END  # near the far end of the second step
    steps = run.result.trace.of_type("step_up")
    first = [e for e in steps if FIRST_RISER - 100 < e["x"] < FIRST_RISER]
    second = [e for e in steps if FIRST_RISER < e["x"] < SECOND_RISER]
    assert len(second) == 1 and len(first) > 1
    assert {round(e["x"]) for e in first} == {round(first[0]["x"])}
    assert f"{len(first)} times at x {first[0]['x']:.0f} mm as the robot rocks against the first riser, " \
           f"once at {second[0]['x']:.0f} mm; then the `fell` event" in FLAT
    world = ("step_up", "step_down", "airborne", "landed", "fell")
    later = [e["type"] for e in run.result.trace.events
             if e["t_ms"] > second[0]["t_ms"] and e["type"] in world]
    assert later[0] == "fell"
    assert round(first[0]["t_ms"] / 1000) == _number(r"from about (\d+) s the speed panel")
    cols = run.result.trace.columns

    def window(field, t0, t1):
        return [v for t, v in zip(cols["t_ms"], cols[field]) if t0 <= t <= t1]

    rocking = window("speed_mm_s", first[0]["t_ms"], first[-1]["t_ms"])
    assert min(rocking) < 0  # it rolls back off the riser
    lean = max(window("pitch_deg", first[0]["t_ms"], second[0]["t_ms"]))
    assert f"leaning forward further and further, to {lean:.0f}°" in FLAT
    rush = max(window("speed_mm_s", first[-1]["t_ms"], second[0]["t_ms"]))
    assert rush > _number(r"rushes forward at over (\d+) mm/s")
    # the shipped stairs take the same seed and faults into the garage
    _, rows = sweep
    assert rows[5]["result"] == "finished" and rows[5]["in_garage"] == "true"


def test_the_naive_stairs_come_down_beside_the_line(naive, sweep):
    run = _run(naive, seed=1, disturbance="default")
    s = run.summary
    assert f"the run ends `{s['result']} ({s['reason']})`, 15 s late, in {s['lap_time_s']:.2f} s" in FLAT
    lost = next(b for b in s["blocks"] if b["name"] == "右下まで")
    assert f"wanders for {lost['end'] - lost['start']:.1f} s before it finds the line again" in FLAT
    assert lost["end"] - lost["start"] > 15.0  # against 3 s without disturbances
    first = [e for e in run.result.trace.of_type("step_up") if FIRST_RISER - 100 < e["x"] < FIRST_RISER]
    assert len(first) > 1  # rocking at the first riser too
    y = _during(run, "二段目", "true_y")[-1]
    assert 241 + 5 <= y <= 241 + 15  # down on the line's north edge (y 251)
    heading = _during(run, "ライン再捕捉", "true_heading")
    assert max(heading) - 360 > 20  # the trace right turns north, away from the line
    _, rows = sweep
    assert rows[1]["result"] == "finished" and rows[1]["in_garage"] == "true"


def test_the_shipped_stairs_aim_south_and_search():
    south = _number(r"\(3600, 145\), (\d+) mm south of the line's centre")
    assert _point("STAIRS_AIM") == (3600.0, 241.0 - south)
    names = re.findall(r'block "([^"]+)"', _section(SHIPPED, "stairs"))
    assert names[names.index("階段降り") + 1:] == ["階段後ライン探索", "北側からライン探索", "ライン横断"]


# ---- step 7: the garage ---------------------------------------------------------------------------

SLOPE = re.findall(r"^```aek-replace (\S+) blocks (\S+) (\S+)\n(.*?)^```", TUTORIAL, re.M | re.S)
UP_RAMP, DOWN_RAMP = (4380.0, 4680.0), (3880.0, 4180.0)  # the OUT slope's ramps, along x (map.md)


def test_the_slope_traced_in_one_block_follows_the_tilt(shipped):
    (path, first, last, block), = SLOPE
    assert (ROOT / path) == OUT
    start = SHIPPED.index(f'  block "{first}"')
    end = SHIPPED.index(_block(SHIPPED, last)) + len(_block(SHIPPED, last))
    run = _run(SHIPPED[:start] + block + SHIPPED[end:], seed=1)
    s = run.summary
    assert s["result"] == "finished" and f"finishes (in {s['lap_time_s']:.2f} s)" in FLAT
    (name,) = re.findall(r'block "([^"]+)"', block)
    spots = _sensor(run, name)
    xs = _during(run, name, "true_x")
    up = [(y, v) for (_, y, v), x in zip(spots, xs) if UP_RAMP[0] <= x <= UP_RAMP[1]]
    down = [(y, v) for (_, y, v), x in zip(spots, xs) if DOWN_RAMP[0] <= x <= DOWN_RAMP[1]]
    # up the ramp: along the middle of the line, which reads far lighter than black on the flat
    inside = RIGHT_EDGE_NOTCH - sum(y for y, _ in up) / len(up)
    assert abs(inside - _number(r"about (\d+) mm inside its edge")) <= 1.5
    assert max(v for _, v in up) < 699 - 50
    # down the ramp: onto the white, which reads darker than the target
    white = [v for y, v in down if y > RIGHT_EDGE_NOTCH + 10]
    assert min(white) > 602
    assert f"reads {min(white):.0f} to {max(white):.0f}, darker than the target 602" in FLAT
    beyond = max(y for y, _ in down) - RIGHT_EDGE_NOTCH
    assert f"the sensor is {beyond:.0f} mm beyond the edge by the foot of the ramp" in FLAT
    # the shipped parts keep the sensor on the edge up the ramp
    held = [y for (_, y, _), x in zip(_sensor(shipped, first), _during(shipped, first, "true_x"))
            if UP_RAMP[0] <= x <= UP_RAMP[1]]
    assert max(abs(y - RIGHT_EDGE_NOTCH) for y in held) < 5.0


def test_the_finished_strategy_reaches_the_garage_with_the_lap_shown(shipped):
    summary = shipped.summary
    assert summary["result"] == "finished" and summary["in_garage"]
    assert f"in the garage, lap {summary['lap_time_s']:.2f} s" in TUTORIAL
    _shown_as_printed(_output("AEK Runner OUT 2010 on etrobo2010 OUT, seed 1,"), summary)


# ---- step 8: robust --------------------------------------------------------------------------------


def test_the_shipped_file_survives_the_first_20_seeds(sweep):
    summary, rows = sweep
    assert summary["runs"] == 20 and summary["disturbances"] == "default"
    assert summary["successes"] == 20 and all(r["in_garage"] == "true" for r in rows.values())
    assert "finishes in the garage on all of the first 20 seeds under `default`" in FLAT
    laps = summary["lap_time_s"]
    assert f"with laps from {laps['min']:.2f} s to {laps['max']:.2f} s" in FLAT
