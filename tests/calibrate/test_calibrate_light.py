"""`aek calibrate light`: levels, thresholds, window, snippet, and bad logs."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aekrunner.calibrate.light import calibrate, read_samples, snippet
from aekrunner.calibrate.logs import LogError
from aekrunner.cli import main
from aekrunner.dsl.load import load

ROOT = Path(__file__).resolve().parents[2]


def flicker(level: float, n: int, amp: float, phase: float = 0.0) -> list[float]:
    """Samples every 4 ms under a lamp flickering at 100 Hz."""
    return [level + amp * math.sin(2 * math.pi * 100 * 0.004 * k + phase) for k in range(n)]


def write(tmp_path, samples: dict[str, list[float]]) -> Path:
    path = tmp_path / "light.csv"
    lines = ["surface,raw"] + [f"{s},{v:.2f}" for s, xs in samples.items() for v in xs]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_levels_thresholds_target_and_window(tmp_path):
    path = write(tmp_path, {"white": flicker(420, 60, 40), "black": flicker(780, 60, 40),
                            "gray": flicker(600, 60, 40, 1.0)})
    cal = calibrate(read_samples(path))
    assert cal.white == pytest.approx(420, abs=1.5) and cal.black == pytest.approx(780, abs=1.5)
    assert cal.gray == pytest.approx(600, abs=1.5)
    t = cal.thresholds
    assert t["white|gray"] == pytest.approx(510, abs=1.5) and t["gray|black"] == pytest.approx(690, abs=1.5)
    assert cal.target == pytest.approx(600, abs=1.5)
    assert cal.window > 1 and cal.smoothed_sd <= 0.1 * 180 and not cal.problems
    # without flicker no smoothing is needed
    quiet = calibrate(read_samples(write(tmp_path, {"white": [420.0] * 10, "black": [780.0] * 10})))
    assert quiet.window == 1 and list(quiet.thresholds) == ["white|black"]


@settings(max_examples=60, deadline=None)
@given(st.floats(0, 300), st.floats(5, 300), st.floats(5, 300), st.floats(0, 3),
       st.booleans())
def test_thresholds_are_ordered_between_the_levels(low, gap1, gap2, noise, nxt):
    # EV3 polarity: white > gray > black; the NXT sensor reads higher on black
    black, gray, white = low, low + gap1, low + gap1 + gap2
    if nxt:
        white, black = black, white
    samples = {s: [v + noise * ((k % 3) - 1) for k in range(8)]
               for s, v in (("white", white), ("gray", gray), ("black", black))}
    cal = calibrate(samples)
    lo, hi = sorted([cal.white, cal.black])
    t = sorted(cal.thresholds.values())
    assert lo < t[0] < cal.gray < t[1] < hi
    assert min(cal.white, cal.black) < cal.target < max(cal.white, cal.black)


def test_snippet_pastes_into_a_shipped_strategy(tmp_path):
    path = write(tmp_path, {"white": flicker(411, 40, 9), "black": flicker(790, 40, 9),
                            "gray": flicker(603, 40, 9)})
    text = snippet(calibrate(read_samples(path)), path.name)
    robot = ROOT / "courses" / "robot_2010.aek"  # where the shipped strategies keep their light
    source = robot.read_text(encoding="utf-8")
    pasted = re.sub(r"light \{.*?\n\}", lambda _: text, source, count=1, flags=re.S)
    assert pasted != source
    item = load(str(ROOT / "courses" / "out_2010.aek"), files={str(robot): pasted})
    assert item.ok, item.diagnostics
    light = next(i for i in item.checked.strategy.items if i.kind == "light")
    assert {f.key for f in light.fields} == {"white", "black", "gray", "smoothing"}


def test_cli_prints_the_snippet_and_flags_a_gray_outside(tmp_path, capsys):
    good = write(tmp_path, {"white": [420.0, 421.0] * 5, "black": [780.0, 779.0] * 5})
    assert main(["calibrate", "light", str(good)]) == 0
    assert "light {" in capsys.readouterr().out
    bad = write(tmp_path, {"white": [420.0] * 6, "black": [780.0] * 6, "gray": [900.0] * 6})
    assert main(["calibrate", "light", str(bad)]) == 1
    assert "gray does not read between white and black" in capsys.readouterr().err


def test_samples_from_an_aek_run_trace_by_block(tmp_path):
    rows = ["t_ms,block,light_raw"] + [f"{4 * k},白,{420 + k % 2}" for k in range(10)] + \
           [f"{40 + 4 * k},黒,{780 - k % 2}" for k in range(10)] + [f"{80},other,100"]
    (tmp_path / "trace.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    got = read_samples(tmp_path / "trace.csv", {"white": "白", "black": "黒", "gray": "灰"})
    assert len(got["white"]) == len(got["black"]) == 10 and "gray" not in got
    with pytest.raises(LogError, match="no sample was taken in a block named"):
        read_samples(tmp_path / "trace.csv")


@pytest.mark.parametrize(("text", "message"), [
    ("", "the file is empty"),
    ("colour,raw\nwhite,1\n", "the header has no column `surface`"),
    ("surface,raw\nwhite,1\nwhite,abc\n",
     r"light.csv:3: column 2 \(`raw`\): `abc` is not valid; expected a raw reading from 0 to 1023"),
    ("surface,raw\nblue,1\n",
     r"light.csv:2: column 1 \(`surface`\): `blue` is not valid; expected one of `white`, `gray`, `black`"),
    ("surface,raw\nwhite,\n", r"light.csv:2: column 2 \(`raw`\): is empty"),
    ("surface,raw\nwhite,1\nblack,2\n", "1 samples over white; at least 5"),
])
def test_bad_logs_name_file_line_and_column(tmp_path, text, message, capsys):
    path = tmp_path / "light.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(LogError, match=message):
        read_samples(path)
    assert main(["calibrate", "light", str(path)]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_a_missing_log_is_exit_2(tmp_path, capsys):
    assert main(["calibrate", "light", str(tmp_path / "nope.csv")]) == 2
    assert "no such file" in capsys.readouterr().err


DOC = ROOT / "docs" / "calibrate.md"

TWO_SECTIONS = '''strategy "light calibration, two sections"
course etrobo2010 out

light {
  white 415
  black 785
}

section start {
  block "line" stop {
    until time 1 s
  }
  block "turn" turn by 90 deg {
    speed 60
  }
  block "off" straight {
    speed 30
    until distance 150 mm
  }
  block "floor" stop {
    until time 1 s
  }
}

section again {
  block "floor" stop {
    until time 1 s
  }
}
'''


def _doc_example() -> tuple[str, list[str]]:
    """The calibration strategy and the commands of docs/calibrate.md, "From a calibration run"."""
    text = DOC.read_text(encoding="utf-8")
    part = text.split("### From a calibration run", 1)[1].split("\n### ", 1)[0]
    strategy = re.search(r"^```aek\n(.*?)^```", part, re.M | re.S).group(1)
    commands = re.search(r"^```sh\n(.*?)^```", part, re.M | re.S).group(1).splitlines()
    return strategy, commands


def test_the_docs_example_calibrates_from_a_real_run(tmp_path, monkeypatch, capsys):
    import shlex

    strategy, commands = _doc_example()
    monkeypatch.chdir(tmp_path)
    (tmp_path / "light.aek").write_text(strategy, encoding="utf-8")
    assert [c.split()[:2] for c in commands] == [["aek", "run"], ["aek", "calibrate"]]
    assert main(shlex.split(commands[0])[1:]) == 0
    capsys.readouterr()
    assert main(shlex.split(commands[1])[1:]) == 0
    out = capsys.readouterr().out
    white = float(re.search(r"^  white\s+([\d.]+)$", out, re.M).group(1))
    black = float(re.search(r"^  black\s+([\d.]+)$", out, re.M).group(1))
    assert "gray" not in out.split("light {")[1]
    # the NXT raw reading is higher on black; the figures are the trace's own samples
    assert 300 < white < black < 900 and black - white > 150
    assert f"white {white:g}" in DOC.read_text(encoding="utf-8")
    assert f"black {black:g}" in DOC.read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def two_sections(tmp_path_factory):
    root = tmp_path_factory.mktemp("light")
    (root / "two.aek").write_text(TWO_SECTIONS, encoding="utf-8")
    assert main(["run", str(root / "two.aek"), "--out", str(root / "run"), "--no-plots",
                 "--time-limit", "15"]) == 0
    return root / "run"


def test_a_name_in_two_sections_is_ambiguous(two_sections, capsys):
    capsys.readouterr()
    assert main(["calibrate", "light", str(two_sections), "--white", "floor", "--black", "line"]) == 2
    err = capsys.readouterr().err
    assert "block `floor` is in more than one section of the run" in err
    assert '`again."floor"`, `start."floor"`' in err
    outputs = []
    for spec in ('start."floor"', "start.floor"):
        assert main(["calibrate", "light", str(two_sections), "--white", spec, "--black", "line"]) == 0
        outputs.append(capsys.readouterr().out)
    assert outputs[0] == outputs[1]
    white = float(re.search(r"^  white\s+([\d.]+)$", outputs[0], re.M).group(1))
    assert 450 < white < 560  # the floor's reading on the real plant (about 500), not the line's
    # the trace itself, given as a file, resolves through the events beside it
    assert main(["calibrate", "light", str(two_sections / "trace.csv"), "--white", "again.floor",
                 "--black", "line"]) == 0


def test_an_unknown_name_suggests_and_lists_the_run_blocks(two_sections, capsys):
    capsys.readouterr()
    assert main(["calibrate", "light", str(two_sections), "--white", "flor", "--black", "line"]) == 2
    err = capsys.readouterr().err
    assert "the run has no block `flor`; did you mean `floor`?" in err
    assert "(its blocks: `floor`, `line`, `off`, `turn`)" in err
    assert "Traceback" not in err
    # the defaults name blocks `white` and `black`, which this run does not have
    assert main(["calibrate", "light", str(two_sections)]) == 2
    assert "the run has no block `white`" in capsys.readouterr().err
    # an explicit gray must exist; the default one need not
    assert main(["calibrate", "light", str(two_sections), "--white", "start.floor", "--black", "line",
                 "--gray", "grey"]) == 2
    assert "the run has no block `grey`" in capsys.readouterr().err


def test_block_indices_without_events_are_a_clear_error(two_sections, tmp_path, capsys):
    (tmp_path / "trace.csv").write_bytes((two_sections / "trace.csv").read_bytes())
    assert main(["calibrate", "light", str(tmp_path / "trace.csv"), "--white", "floor"]) == 2
    assert "no events.jsonl beside it" in capsys.readouterr().err


# ---- hostile logs: a clear error (exit 2), never a hang or an internal error --------------


def _calibrate(capsys, *args: str) -> tuple[int, str]:
    from aekrunner.cli import main

    status = main(["calibrate", "light", *args])
    return status, capsys.readouterr().err


def test_a_device_is_refused_before_it_is_read(capsys):
    status, err = _calibrate(capsys, "/dev/zero")
    assert status == 2 and "/dev/zero: not a regular file" in err


def test_a_pipe_is_refused_before_it_is_opened(tmp_path, capsys):
    import os

    fifo = tmp_path / "log.csv"
    os.mkfifo(fifo)  # opening it for reading would wait for a writer for ever
    status, err = _calibrate(capsys, str(fifo))
    assert status == 2 and "not a regular file" in err


def test_a_utf16_log_says_what_it_is(tmp_path, capsys):
    log = tmp_path / "log.csv"
    log.write_text("surface,raw\nwhite,500\n", encoding="utf-16")
    status, err = _calibrate(capsys, str(log))
    assert status == 2 and "it looks like UTF-16: save it as UTF-8" in err


def test_a_reading_beyond_the_converter_is_refused_at_its_cell(tmp_path, capsys):
    log = tmp_path / "log.csv"
    log.write_text("surface,raw\n" + "white,1e300\n" * 5 + "black,700\n" * 5, encoding="utf-8")
    status, err = _calibrate(capsys, str(log))
    assert status == 2 and f"{log}:2: column 2 (`raw`): `1e300` is not valid" in err
    assert "from 0 to 1023" in err
