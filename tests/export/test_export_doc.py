"""docs/export.md's console sessions, run as written: each `$ ` command in a shell, in one folder
for the whole page (the first session's export is what the later ones build on), and its
printed lines compared with the page's.

A few commands need what no test machine has (nxtOSEK and an NXT, SPIKE-RT and a SPIKE hub,
clang); they are listed in NOT_HERE and only those are left out. A session that ends its output
with `...` shows its first lines only. The session "on a machine without a C compiler" runs with
a PATH that holds the Python and `aek` and nothing else.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from c_helpers import require_compiler
from doc_sessions import sessions as page_sessions
from doc_sessions import shown

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "export.md"
NOT_HERE = ("NXTOSEK_ROOT=", "cd build/out/nxtosek", "rxeflash", "CC=clang", "aek sweep",
            "sdk/workspace", "make img=", "make upload")
NO_COMPILER = "# on a machine without a C compiler"


def sessions() -> list[list[tuple[str, list[str]]]]:
    return page_sessions(PAGE.read_text(encoding="utf-8"))


def test_the_page_has_its_sessions() -> None:
    found = sessions()
    assert len(found) >= 8
    commands = [c for s in found for c, _ in s]
    assert any(c.startswith("aek export") for c in commands)
    assert any("stand_still" in c for c in commands)


def test_every_session_prints_what_the_page_says(tmp_path: Path) -> None:
    require_compiler()
    (tmp_path / "courses").symlink_to(ROOT / "courses")
    bindir = str(Path(sys.executable).parent)
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""))
    ran, status = 0, 0
    for steps in sessions():
        for command, expected in steps:
            if any(marker in command for marker in NOT_HERE):
                continue
            here = env
            if NO_COMPILER in command:
                here = {k: v for k, v in env.items() if k != "CC"}
                here["PATH"] = bindir
            if command == "echo $?":  # the status of the command before
                assert [str(status)] == expected, f"the status was {status}"
                continue
            done = subprocess.run(["/bin/sh", "-c", command], cwd=tmp_path, env=here, text=True,
                                  capture_output=True, timeout=600)
            printed = (done.stdout + done.stderr).splitlines()
            printed = shown(printed, expected)
            assert printed == expected, f"{command!r} printed {printed!r}"
            status = done.returncode
            ran += 1
    assert ran >= 15
