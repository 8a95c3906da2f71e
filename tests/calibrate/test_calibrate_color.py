"""`aek calibrate color`: hue ranges, least saturation and brightness, the snippet, bad logs."""

from __future__ import annotations

import csv
import json
import math
import random
import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aekrunner.calibrate.color import COLOURS, calibrate, read_samples, snippet
from aekrunner.calibrate.logs import LogError
from aekrunner.cli import main
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.fmt import format_strategy
from aekrunner.dsl.load import load
from aekrunner.runtime.light import COLOR_CODES, HueClasses, hsv

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "calibrate.md"

# a colour of the given hue (deg), saturation and brightness (0..1), as the sensor's raw counts
def rgb(hue: float, sat: float, val: float) -> tuple[float, float, float]:
    c = val * sat
    x = c * (1 - abs((hue / 60) % 2 - 1))
    m = val - c
    k = int(hue // 60) % 6
    r, g, b = [(c, x, 0), (x, c, 0), (0, c, x), (0, x, c), (x, 0, c), (c, 0, x)][k]
    return tuple(round(1024 * (v + m), 1) for v in (r, g, b))


HALL = {"red": 355.0, "yellow": 52.0, "green": 130.0, "blue": 222.0}  # hues under one hall's lamps


def sensor(surface: str, n: int, rng: random.Random, hue_sd: float = 2.0) -> list[tuple[float, ...]]:
    if surface == "white":
        return [rgb(rng.uniform(0, 360), rng.uniform(0.0, 0.08), rng.uniform(0.85, 0.95)) for _ in range(n)]
    return [rgb((HALL[surface] + rng.gauss(0, hue_sd)) % 360, rng.uniform(0.6, 0.85),
                rng.uniform(0.35, 0.6)) for _ in range(n)]


def write_rgb(path: Path, samples: dict[str, list[tuple[float, ...]]]) -> Path:
    lines = ["t_ms,surface,r,g,b"] + [f"{4 * k},{s},{r:g},{g:g},{b:g}"
                                       for s, xs in samples.items() for k, (r, g, b) in enumerate(xs)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_hsv(path: Path, samples: dict[str, list[tuple[float, ...]]]) -> Path:
    lines = ["surface,hue,saturation,brightness"] + [
        f"{s},{h!r},{sat!r},{v!r}" for s, xs in samples.items() for h, sat, v in (hsv(*x) for x in xs)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


STRATEGY = '''strategy "colour calibration"
course lr_practice l

profile spike extends spike_rehacks { }

light {
  white 94
  black 6
}

section start {
  block "青まで" trace left {
    speed 30
    pd    0.6 3.0
    until {
      color blue for 2
      distance 600 mm -> abort "missed the blue circle"
    }
  }
  block "中へ" straight {
    speed 30
    until distance 40 mm
  }
  block "青" stop {
    until time 1 s
  }
  block "旋回" turn by 90 deg {
    speed 40
  }
  block "帯へ" straight {
    speed 30
    until distance 80 mm
  }
  block "白" stop {
    until time 1 s
  }
}

section again {
  block "白" stop {
    until time 500 ms -> finish
  }
}
'''


def pasted(text: str, strategy: str = STRATEGY) -> str:
    """``strategy`` with the snippet's keys put in its `light { }` block."""
    keys = text.split("light {\n", 1)[1].rsplit("\n}", 1)[0]
    return strategy.replace("  black 6\n}", f"  black 6\n{keys}\n}}", 1)


def classes_of(source: str) -> HueClasses:
    """The runtime's colour classes of a strategy, as `aek run` compiles them."""
    item = load("pasted.aek", source)
    assert item.ok, item.diagnostics
    light = compile_plan(item.checked).light
    return HueClasses([(h.name, h.lo_deg, h.hi_deg) for h in light.hues], light.saturation_pct,
                      light.brightness_pct)


def assert_classified(classes: HueClasses, samples: dict[str, list[tuple[float, float, float]]]) -> None:
    for s, xs in samples.items():
        want = COLOR_CODES[s] if s in COLOURS else -1
        assert [classes.classify(*x) for x in xs] == [want] * len(xs), s


# ---- CSV logs ------------------------------------------------------------------------------------


def test_rgb_csv_gives_ranges_that_read_every_sample_as_its_colour(tmp_path, capsys):
    rng = random.Random(7)
    samples = {s: sensor(s, 40, rng) for s in ("red", "yellow", "green", "blue", "white")}
    path = write_rgb(tmp_path / "colour.csv", samples)
    assert main(["calibrate", "color", str(path)]) == 0
    out = capsys.readouterr().out
    assert "# colour calibration from colour.csv: red hue" in out
    keys = re.findall(r"^  (\w+) ", out, re.M)
    assert keys == ["red", "yellow", "green", "blue", "saturation", "brightness"]
    red = re.search(r"^  red +([\d.]+) deg \.\. ([\d.]+) deg", out, re.M)
    assert float(red.group(1)) > 300 and float(red.group(2)) < 30  # through 0
    got = read_samples(path)
    assert_classified(classes_of(pasted(out)), got)
    assert all(len(got[s]) == 40 for s in samples)


def test_the_two_csv_forms_agree(tmp_path):
    rng = random.Random(3)
    samples = {s: sensor(s, 30, rng) for s in ("blue", "white")}
    a = read_samples(write_rgb(tmp_path / "a.csv", samples))
    b = read_samples(write_hsv(tmp_path / "b.csv", samples))
    assert a.keys() == b.keys() == {"blue", "white"}
    for s in a:
        assert [pytest.approx(x) for x in a[s]] == b[s]
    assert snippet(calibrate(a), "x") == snippet(calibrate(b), "x")


def test_one_colour_keeps_the_others_defaults_and_white_bounds_the_saturation(tmp_path, capsys):
    rng = random.Random(5)
    samples = {"blue": sensor("blue", 20, rng), "white": sensor("white", 20, rng)}
    cal = calibrate(read_samples(write_rgb(tmp_path / "c.csv", samples)))
    text = snippet(cal, "c.csv")
    assert list(cal.ranges) == ["blue"] and not cal.problems
    assert "# red, yellow and green keep their defaults: red 330 deg .. 20 deg" in text
    white_most = cal.spreads["white"].saturation[1]
    blue_least = cal.spreads["blue"].saturation[0]
    assert white_most < cal.saturation < blue_least
    assert cal.saturation == pytest.approx((white_most + blue_least) / 2, abs=0.1)
    assert 0 < cal.brightness < cal.spreads["blue"].brightness[0]
    # the margin: 10 deg beyond the samples' span, or 3 sd when that is wider
    sp = cal.spreads["blue"]
    lo, hi = cal.ranges["blue"]
    assert lo == pytest.approx((sp.centre + sp.low - 10) % 360, abs=0.06)
    assert hi == pytest.approx((sp.centre + sp.high + 10) % 360, abs=0.06)
    wide = calibrate({"blue": [(222.0 + 8 * math.sin(k), 70.0, 50.0) for k in range(30)]})
    assert wide.spreads["blue"].margin == pytest.approx(3 * wide.spreads["blue"].sd)
    assert wide.spreads["blue"].margin > 10


def test_the_printed_block_is_formatted_and_checks(tmp_path):
    rng = random.Random(11)
    samples = {s: sensor(s, 25, rng) for s in ("red", "green", "white")}
    text = snippet(calibrate(read_samples(write_rgb(tmp_path / "c.csv", samples))), "c.csv")
    block = text[text.index("light {"):]
    source = ('strategy "s"\n\n' + block + "\n\nsection start {\n  block \"b\" stop {\n"
              "    until color red -> finish\n  }\n}\n")
    item = load("s.aek", source)
    assert [d.code for d in item.diagnostics] == []
    assert format_strategy(item.strategy) == source  # `aek fmt` leaves it as printed
    whole = text + "\n\nsection start {\n  block \"b\" stop {\n    until color red -> finish\n  }\n}\n"
    item = load("w.aek", 'strategy "s"\n' + whole)  # the comment lines paste too
    assert item.ok, item.diagnostics


# ---- problems: exit 1, the snippet still printed -------------------------------------------------


def test_overlapping_ranges_are_split_and_a_sample_beyond_the_split_is_a_problem(capsys):
    # red (358..2) and yellow (20..24) widened by 10 deg overlap from 10 to 12 deg: they are
    # split at 11 deg, midway between their centres 0 and 22 deg
    red = [(h, 70.0, 50.0) for h in (0.0, 2.0, 358.0, 1.0, 359.0)]
    yellow = [(h, 70.0, 50.0) for h in (20.0, 22.0, 24.0, 21.0, 23.0)]
    cal = calibrate({"red": red, "yellow": yellow})
    assert not cal.problems
    assert cal.ranges["red"] == (348.0, 11.0) and cal.ranges["yellow"] == (11.0, 34.0)
    assert any("red|yellow" in n and "split at 11 deg" in n for n in cal.notes)
    assert "# red|yellow: the widened ranges overlapped; split at 11 deg" in snippet(cal, "x")
    # a yellow sample at 5 deg falls on red's side of the split (now at about 10 deg)
    cal = calibrate({"red": red, "yellow": [*yellow, (5.0, 70.0, 50.0)]})
    assert 5 < cal.ranges["yellow"][0] < 11
    assert any("1 of the 6 yellow samples would not read as yellow" in p and "1 as red" in p
               for p in cal.problems)


def test_a_range_stops_at_the_default_of_a_colour_not_measured():
    # yellow measured at 70..74 deg: widened, it would run into the default green 80..170
    cal = calibrate({"yellow": [(h, 70.0, 50.0) for h in (70.0, 72.0, 74.0, 73.0, 71.0)]})
    assert cal.ranges["yellow"][1] == 80.0 and not cal.problems
    assert any("stops at the default green range" in n for n in cal.notes)
    inside = calibrate({"yellow": [(h, 70.0, 50.0) for h in (100.0, 102.0, 101.0, 99.0, 100.0)]})
    assert any("lies in the default green range; measure green too" in p for p in inside.problems)


def test_white_as_saturated_as_the_colour_is_a_problem(tmp_path, capsys):
    path = tmp_path / "c.csv"
    path.write_text("surface,hue,saturation,brightness\n" + "blue,220,30,50\n" * 5
                    + "white,0,40,90\n" * 5, encoding="utf-8")
    assert main(["calibrate", "color", str(path)]) == 1
    captured = capsys.readouterr()
    assert "light {" in captured.out
    assert "the white samples are as saturated as the colours'" in captured.err


def test_a_dark_or_grey_colour_is_a_problem():
    cal = calibrate({"blue": [(220.0, 5.0, 4.0)] * 6})
    assert any("can hardly be told from white" in p for p in cal.problems)
    assert any("too dark to tell its hue" in p for p in cal.problems)


# ---- a calibration run of `aek run` --------------------------------------------------------------


@pytest.fixture(scope="module")
def colour_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("colour")
    (root / "colour.aek").write_text(STRATEGY, encoding="utf-8")
    assert main(["run", str(root / "colour.aek"), "--out", str(root / "run"), "--no-plots",
                 "--time-limit", "15", "--disturb", "default"]) == 0
    return root / "run"


def _rows_of(run: Path, name: str) -> list[dict]:
    """The trace rows of the (first) block called ``name``, by its block_start events."""
    starts = [e for e in map(json.loads, (run / "events.jsonl").read_text(encoding="utf-8").splitlines())
              if e["type"] == "block_start"]
    k = next(i for i, e in enumerate(starts) if e["block"] == name)
    t0, t1 = starts[k]["t_ms"], starts[k + 1]["t_ms"] if k + 1 < len(starts) else math.inf
    with (run / "trace.csv").open(encoding="utf-8") as fh:
        return [r for r in csv.DictReader(fh) if t0 <= float(r["t_ms"]) < t1]


def test_the_calibration_run_stood_where_its_blocks_say(colour_run):
    blue, white = _rows_of(colour_run, "青"), _rows_of(colour_run, "白")
    assert len(blue) >= 90 and len(white) >= 90
    # the runtime read blue over the circle and white (code 0) on the band, saturated and grey
    assert {r["color"] for r in blue} == {str(COLOR_CODES["blue"])}
    assert {r["color"] for r in white} == {"0"}
    assert all(200 < float(r["hue"]) < 245 and float(r["saturation"]) > 60 for r in blue)
    assert all(float(r["saturation"]) < 15 and float(r["brightness"]) > 80 for r in white)
    assert all(math.hypot(float(r["true_x"]) - 1500, float(r["true_y"]) - 700) < 60 for r in blue)


def test_a_run_directory_calibrates_and_the_snippet_runs(colour_run, tmp_path, capsys):
    capsys.readouterr()
    assert main(["calibrate", "color", str(colour_run), "--blue", "青", "--white", 'start."白"']) == 0
    out = capsys.readouterr().out
    assert re.findall(r"^  (\w+) ", out, re.M) == ["blue", "saturation", "brightness"]
    assert "(n 100, sd " in out
    samples = read_samples(colour_run, {"blue": "青", "white": "start.白"})
    assert len(samples["blue"]) == len(samples["white"]) == 100
    source = pasted(out)
    assert_classified(classes_of(source), samples)
    # the calibrated strategy still stops on the blue circle
    (tmp_path / "cal.aek").write_text(source, encoding="utf-8")
    assert main(["check", str(tmp_path / "cal.aek")]) == 0
    assert main(["run", str(tmp_path / "cal.aek"), "--out", str(tmp_path / "run"), "--no-plots",
                 "--time-limit", "15"]) == 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))
    assert summary["result"] == "finished"
    assert summary["blocks"][0]["fired"] == "color blue for 2"
    # the trace itself, given as a file, resolves through the events beside it
    assert main(["calibrate", "color", str(colour_run / "trace.csv"), "--blue", "青",
                 "--white", 'again."白"']) == 0


def test_a_name_in_two_sections_is_ambiguous_and_an_unknown_one_suggests(colour_run, capsys):
    capsys.readouterr()
    assert main(["calibrate", "color", str(colour_run), "--blue", "青", "--white", "白"]) == 2
    err = capsys.readouterr().err
    assert "block `白` is in more than one section of the run" in err
    assert '`again."白"`, `start."白"`' in err
    assert main(["calibrate", "color", str(colour_run), "--blue", "青色", "--white", "start.白"]) == 2
    err = capsys.readouterr().err
    assert "the run has no block `青色`" in err and "did you mean `青`?" in err
    assert "(its blocks: " in err and "Traceback" not in err
    # without names the run has no block `red` .. `blue`
    assert main(["calibrate", "color", str(colour_run)]) == 2
    err = capsys.readouterr().err
    assert "no sample was taken over a colour" in err and "`青`" in err
    # one block for two surfaces
    assert main(["calibrate", "color", str(colour_run), "--blue", "青", "--white", "青"]) == 2
    assert "is named for both blue and white" in capsys.readouterr().err


def test_a_trace_without_the_colour_sensor_says_what_to_do(tmp_path, capsys):
    rows = ["t_ms,block,light_raw"] + [f"{10 * k},青,{50 + k % 2}" for k in range(10)]
    (tmp_path / "trace.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    assert main(["calibrate", "color", str(tmp_path / "trace.csv"), "--blue", "青"]) == 2
    err = capsys.readouterr().err
    assert "the trace has no `hue`, `saturation`, `brightness` column" in err
    assert "names a colour in a `color` end" in err


def test_a_hand_made_trace_is_matched_by_block_name(tmp_path):
    rows = ["t_ms,block,hue,saturation,brightness"] + \
           [f"{10 * k},青,{220 + k % 3},70,50" for k in range(8)] + \
           [f"{100 + 10 * k},白,0,3,90" for k in range(8)] + ["200,他,100,90,90"]
    (tmp_path / "trace.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    got = read_samples(tmp_path / "trace.csv", {"blue": "青", "white": "白"})
    assert {s: len(x) for s, x in got.items()} == {"blue": 8, "white": 8}
    with pytest.raises(LogError, match=r"0 samples over red \(block `赤`\)"):
        read_samples(tmp_path / "trace.csv", {"blue": "青", "red": "赤"})


# ---- bad logs: exit 2, the file, line and column named -------------------------------------------


@pytest.mark.parametrize(("text", "message"), [
    ("", "the file is empty"),
    ("colour,r,g,b\nblue,1,2,3\n", "the header has no column `surface`"),
    ("surface,r,g\nblue,1,2\n", "the header has no column `b`"),
    ("surface,r,g,b\n" + "blue,10,20,300\n" * 2 + "blue,10,x,300\n",
     r"c.csv:4: column 3 \(`g`\): `x` is not valid; expected a raw count from 0 to 1024"),
    ("surface,r,g,b\nblue,10,20,2000\n", r"c.csv:2: column 4 \(`b`\): `2000` is not valid"),
    ("surface,hue,saturation,brightness\nblue,400,50,50\n",
     r"c.csv:2: column 2 \(`hue`\): `400` is not valid; expected a hue from 0 to 360 degrees"),
    ("surface,hue,saturation,brightness\nblue,200,150,50\n",
     r"column 3 \(`saturation`\): `150` is not valid; expected a percentage from 0 to 100"),
    ("surface,r,g,b\npurple,1,2,3\n", r"column 1 \(`surface`\): `purple` is not valid; expected one of "
                                     "`red`, `yellow`, `green`, `blue`, `white`"),
    ("surface,r,g,b\n" + "blue,10,20,300\n" * 3, "3 samples over blue; at least 5"),
    ("surface,r,g,b\n" + "blue,10,20,300\n" * 5 + "white,900,900,900\n" * 2, "2 samples over white"),
    ("surface,r,g,b\n" + "white,900,900,900\n" * 6, "no sample over a colour"),
])
def test_bad_logs_are_exit_2(tmp_path, text, message, capsys):
    path = tmp_path / "c.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(LogError, match=message):
        read_samples(path)
    assert main(["calibrate", "color", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("aek calibrate: ") and "Traceback" not in err


def test_a_missing_log_or_a_directory_that_is_not_a_run_is_exit_2(tmp_path, capsys):
    assert main(["calibrate", "color", str(tmp_path / "nope.csv")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["calibrate", "color", str(tmp_path)]) == 2
    assert "not a run directory of `aek run --out`" in capsys.readouterr().err


# ---- the docs' example -------------------------------------------------------------------------


def test_the_docs_example_calibrates_from_a_real_run(tmp_path, monkeypatch, capsys):
    import shlex

    text = DOC.read_text(encoding="utf-8")
    part = text.split("### From a colour calibration run", 1)[1].split("\n### ", 1)[0]
    strategy = re.search(r"^```aek\n(.*?)^```", part, re.M | re.S).group(1)
    commands = re.search(r"^```sh\n(.*?)^```", part, re.M | re.S).group(1).splitlines()
    shown = re.search(r"^```text\n(.*?)^```", part, re.M | re.S).group(1)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "colour.aek").write_text(strategy, encoding="utf-8")
    assert [c.split()[:2] for c in commands] == [["aek", "run"], ["aek", "calibrate"]]
    assert main(shlex.split(commands[0])[1:]) == 0
    capsys.readouterr()
    assert main(shlex.split(commands[1])[1:]) == 0
    out = capsys.readouterr().out
    assert shown == f"$ {commands[1]}\n{out}"  # the docs show what it prints


# ---- property ------------------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(st.sets(st.sampled_from(COLOURS), min_size=1),
       st.lists(st.floats(-6, 6), min_size=4, max_size=4), st.floats(0, 6), st.integers(5, 30),
       st.booleans(), st.integers(0, 2 ** 32 - 1))
def test_calibrated_ranges_read_every_sample_as_its_colour(colours, shifts, hue_sd, n, white, seed):
    rng = random.Random(seed)
    centre = {"red": 355.0, "yellow": 55.0, "green": 125.0, "blue": 220.0}
    samples: dict[str, list[tuple[float, float, float]]] = {
        c: [((centre[c] + shift + rng.gauss(0, hue_sd)) % 360, rng.uniform(45, 90), rng.uniform(25, 80))
            for _ in range(n)]
        for c, shift in zip(COLOURS, shifts) if c in colours}
    if white:
        samples["white"] = [(rng.uniform(0, 360), rng.uniform(0, 12), rng.uniform(80, 95)) for _ in range(n)]
    cal = calibrate(samples)
    assert not cal.problems, cal.problems
    text = snippet(cal, "p.csv")
    source = pasted(text, 'strategy "p"\n\nlight {\n  black 6\n}\n\nsection start {\n'
                          '  block "b" stop {\n    until time 1 s -> finish\n  }\n}\n')
    assert_classified(classes_of(source), samples)
    # no two measured ranges share more than their boundary
    measured = [(lo, hi) for c, (lo, hi) in cal.ranges.items()]
    for k in range(3600):
        h = k / 10 + 0.05
        inside = [lo < h < hi if lo <= hi else (h > lo or h < hi) for lo, hi in measured]
        assert sum(inside) <= 1, h


# ---- hostile logs: a clear error (exit 2), never a hang or an internal error --------------------


def _hostile(tmp_path: Path, kind: str) -> Path:
    import os

    path = tmp_path / "log.csv"
    if kind == "device":
        return Path("/dev/zero")
    if kind == "fifo":
        os.mkfifo(path)  # opening it for reading would wait for a writer for ever
    elif kind == "utf16":
        path.write_text("surface,r,g,b\nblue,1,2,3\n", encoding="utf-16")
    elif kind == "loop":
        path.symlink_to(path)
    elif kind == "summary":
        (tmp_path / "r").mkdir()
        (tmp_path / "r" / "summary.json").write_text("[" * 100_000, encoding="utf-8")
        (tmp_path / "r" / "trace.csv").write_text("t_ms,block\n", encoding="utf-8")
        (tmp_path / "r" / "events.jsonl").write_text("", encoding="utf-8")
        return tmp_path / "r"
    return path


@pytest.mark.parametrize(("kind", "message"), [
    ("device", "not a regular file"), ("fifo", "not a regular file"),
    ("utf16", "it looks like UTF-16: save it as UTF-8"), ("loop", "cannot be read"),
    ("summary", "cannot be read as JSON"),
])
def test_a_hostile_log_is_a_clear_exit_2(tmp_path, kind, message, capsys):
    assert main(["calibrate", "color", str(_hostile(tmp_path, kind))]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
