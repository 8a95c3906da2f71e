"""The `aek` program (`cli.program`): the quick exit after check, lint and fmt loses nothing.

It skips the interpreter's teardown, so these tests run it as the console script does, in a
process of its own, and look at what arrives: the whole output through a pipe, the exit code,
files written whole, a temporary folder still removed, other commands exiting the usual way.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "courses" / "out_2010.aek"
PROGRAM = "import sys; from aekrunner.cli import program; sys.exit(program())"


def aek(*args: str, code: str = PROGRAM, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          cwd=ROOT, env={**os.environ, **env}, timeout=120, check=False)


def test_check_sends_its_whole_json_report_through_a_pipe_and_its_exit_code(tmp_path):
    bad = tmp_path / "bad.aek"
    bad.write_text(SHIPPED.read_text(encoding="utf-8").replace("-> ", "-> nowhere_", 1),
                   encoding="utf-8")
    r = aek("check", "--format", "json", str(SHIPPED), str(bad))
    assert r.returncode == 1
    report = json.loads(r.stdout)  # the whole document arrived
    assert report["error_count"] >= 1
    assert aek("check", "-q", str(SHIPPED)).returncode == 0
    assert aek("check", str(tmp_path / "missing.aek")).returncode == 2


def test_the_text_report_on_stderr_arrives_whole():
    r = aek("check", "--color", "never", str(SHIPPED), str(SHIPPED))
    assert r.returncode == 0
    assert r.stderr.strip().endswith("2 files checked: no problems")


def test_fmt_writes_the_file_whole_before_the_quick_exit(tmp_path):
    messy = tmp_path / "messy.aek"
    text = SHIPPED.read_text(encoding="utf-8")
    messy.write_text(text.replace("\n  ", "\n      "), encoding="utf-8")
    assert aek("fmt", str(messy)).returncode == 0
    assert messy.read_text(encoding="utf-8") == text


def test_a_temporary_cache_folder_is_still_removed_at_exit():
    code = ("import sys; from aekrunner import fsutil; from aekrunner.cli import program; "
            "print(fsutil._fresh_temp_dir(), flush=True); sys.exit(program())")
    r = aek("check", "-q", str(SHIPPED), code=code)
    assert r.returncode == 0
    folder = Path(r.stdout.splitlines()[0])
    assert folder.name.startswith("aekrunner-") and not folder.exists()


@pytest.mark.parametrize("columns", ["50", "200"])
def test_help_fits_the_width_in_columns(columns):
    r = aek("check", "--help", COLUMNS=columns)
    assert r.returncode == 0
    widths = [len(line) for line in r.stdout.splitlines()]
    assert max(widths) <= int(columns) - 2
    assert int(columns) > 100 or max(widths) > 40  # the text is laid out to the width, not 80


def test_a_command_outside_the_quick_exit_exits_the_usual_way():
    code = ("import atexit, sys; atexit.register(print, 'teardown ran'); "
            "from aekrunner.cli import program; sys.exit(program())")
    r = aek("graph", str(SHIPPED), "--format", "mermaid", code=code)
    assert r.returncode == 0 and r.stdout.rstrip().endswith("teardown ran")
    r = aek("check", "-q", str(SHIPPED), code=code)
    assert r.returncode == 0 and "teardown ran" not in r.stdout
