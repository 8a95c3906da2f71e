"""`aek check`, `aek ast`, `aek schema` as a user runs them: exit codes, formats, messages."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from aekrunner import __version__
from aekrunner.cli import main
from aekrunner.dsl import ast as A

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "courses" / "out_2010.aek"
IN = ROOT / "courses" / "in_2010.aek"


def aek(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aekrunner.cli", *args], capture_output=True,
                          text=True, input=stdin, cwd=ROOT, timeout=60)


def test_shipped_strategies_check_clean():
    r = aek("check", str(OUT), str(IN))
    assert r.returncode == 0, r.stderr
    assert "2 files checked: no problems" in r.stderr


def test_error_exit_code_and_caret(tmp_path):
    f = tmp_path / "bad.aek"
    f.write_text('strategy "x"\nsection main {\n  block "b" stop { until distance 5 }\n}\n', encoding="utf-8")
    r = aek("check", str(f), "--color", "never")
    assert r.returncode == 1
    lines = r.stderr.splitlines()
    assert lines[0] == "error[E303]: `distance` needs a unit: `mm`, `cm` or `m`"
    assert lines[1].endswith(f"{f}:3:35")
    assert lines[3] == '3 |   block "b" stop { until distance 5 }'
    assert lines[4] == "  |                                   ^"
    assert "Traceback" not in r.stderr


def test_carets_line_up_under_wide_characters(tmp_path):
    f = tmp_path / "wide.aek"
    f.write_text('strategy "x"\nsection main { block "シーソー" stop { until time 5 } }\n', encoding="utf-8")
    r = aek("check", str(f), "--color", "never")
    src, carets = [ln for ln in r.stderr.splitlines() if ln.startswith(("2 |", "  |"))][1:3]
    # the caret sits under `5`, counting each wide character as two columns
    assert carets.index("^") == src.index("5") + len("シーソー")


@pytest.mark.parametrize(("args", "code"), [
    (("check", "/no/such/file.aek"), 2),
    (("check", "."), 2),
    (("check",), 2),
    (("frobnicate",), 2),
    ((), 2),
])
def test_usage_and_read_errors_exit_2(args, code):
    r = aek(*args)
    assert r.returncode == code
    assert "Traceback" not in r.stderr


def test_unreadable_file_beats_errors(tmp_path):
    bad = tmp_path / "bad.aek"
    bad.write_text('strategy "x"\n', encoding="utf-8")  # no section: an error
    assert main(["check", "-q", str(bad), str(tmp_path / "missing.aek")]) == 2


def test_non_utf8_and_binary_exit_2(tmp_path):
    latin = tmp_path / "latin.aek"
    latin.write_bytes(b'strategy "caf\xe9"\n')
    binary = tmp_path / "blob.aek"
    binary.write_bytes(bytes(range(256)))
    for f, code in ((latin, "E003"), (binary, "E004")):
        r = aek("check", str(f))
        assert r.returncode == 2
        assert f"error[{code}]" in r.stderr


def test_json_format_is_terraform_shaped(tmp_path):
    f = tmp_path / "bad.aek"
    f.write_text('strategy "x"\nsection main {\n  block "スト" stop { until time 5 }\n}\n', encoding="utf-8")
    r = aek("check", "--format", "json", str(f))
    assert r.returncode == 1
    doc = json.loads(r.stdout)
    assert (doc["valid"], doc["error_count"], doc["warning_count"]) == (False, 1, 0)
    (d,) = doc["diagnostics"]
    assert d["code"] == "E303" and d["severity"] == "error"
    start, end = d["range"]["start"], d["range"]["end"]
    assert (start["line"], start["column"], end["column"]) == (3, 32, 33)
    # bytes count the two three-byte characters of the name
    assert start["byte"] == len('strategy "x"\nsection main {\n  block "スト" stop { until time '.encode())
    assert d["snippet"]["code"] == '  block "スト" stop { until time 5 }'
    ok = json.loads(aek("check", "--format", "json", str(OUT)).stdout)
    assert ok == {"format_version": "1.0", "valid": True, "error_count": 0, "warning_count": 0,
                  "diagnostics": []}


def test_github_format(tmp_path):
    f = tmp_path / "bad.aek"
    f.write_text('strategy "x"\nsection main { block "b" stop { until time 5 } }\n', encoding="utf-8")
    r = aek("check", "--format", "github", str(f))
    assert r.stdout.startswith(f"::error file={f},line=2,col=44,")
    assert "title=E303::" in r.stdout


def test_stdin():
    r = aek("check", "-", stdin='strategy "x"\nsection main { block "b" stop { until time 1 s } }\n')
    assert r.returncode == 0, r.stderr


def test_version_and_help():
    assert aek("--version").stdout.strip() == f"aek {__version__}"
    for sub in ("check", "ast", "schema"):
        r = aek(sub, "--help")
        assert r.returncode == 0 and r.stdout.startswith(f"usage: aek {sub}")


def test_ast_command_round_trips_through_the_model():
    r = aek("ast", str(IN))
    assert r.returncode == 0, r.stderr
    strategy = A.Strategy.model_validate_json(r.stdout)
    assert strategy.name == "AEK Runner IN 2010"


def test_schema_lists_every_node():
    schema = json.loads(aek("schema").stdout)
    assert {"Block", "Decision", "StepCond", "Span", "Import", "MapName", "Along"} <= set(schema["$defs"])
    assert {"to", "over"} <= set(schema["$defs"]["SpeedField"]["properties"])  # a ramp
    assert "rotated" in schema["$defs"]["Rect"]["properties"]


def test_run_of_a_missing_file_says_it_cannot_be_read():
    r = aek("run", "no/such/strategy.aek")
    assert r.returncode == 2
    assert "cannot read no/such/strategy.aek" in r.stderr
    assert "has errors" not in r.stderr and "Traceback" not in r.stderr
