"""docs/tutorial-spike.md tells the truth: its console sessions print what it shows, its
excerpts are in the shipped sample, its figures are the runs', and its links lead somewhere.

The sessions run as written, in one folder for the whole page (the first writes `my_spike.aek`),
with `aek` on the PATH. A `simulated ...` line is compared up to its wall time, which is the
machine's; a session that ends its output with `...` shows its first lines only.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

from doc_sessions import sessions, shown

ROOT = Path(__file__).resolve().parents[1]
PAGE = (ROOT / "docs" / "tutorial-spike.md").read_text(encoding="utf-8")
EXCERPTS = re.findall(r"^```aek-excerpt (\S+)\n(.*?)^```", PAGE, re.M | re.S)
WALL = re.compile(r"^(simulated [\d.]+ s) in .*$")


def _machine_free(lines: list[str]) -> list[str]:
    return [WALL.sub(r"\1", line) for line in lines]


def test_the_page_has_its_sessions_and_excerpts():
    commands = [c for s in sessions(PAGE) for c, _ in s]
    assert len(commands) >= 8
    assert any("--course r" in c for c in commands) and any(c.startswith("aek sweep") for c in commands)
    assert len(EXCERPTS) >= 3


def test_each_excerpt_is_in_the_sample():
    for path, excerpt in EXCERPTS:
        assert excerpt in (ROOT / path).read_text(encoding="utf-8"), excerpt.splitlines()[0]


def test_every_session_prints_what_the_page_says(tmp_path: Path) -> None:
    (tmp_path / "courses").symlink_to(ROOT / "courses")
    bindir = str(Path(sys.executable).parent)
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""))
    ran = 0
    for steps in sessions(PAGE):
        for command, expected in steps:
            done = subprocess.run(["/bin/sh", "-c", command], cwd=tmp_path, env=env, text=True,
                                  capture_output=True, timeout=600)
            printed = shown((done.stdout + done.stderr).splitlines(), expected)
            assert _machine_free(printed) == _machine_free(expected), f"{command!r} printed {printed!r}"
            ran += 1
    assert ran >= 8


def test_the_pages_links_lead_to_files_and_headings():
    for target in re.findall(r"\]\(([^)#\s]+\.md)(#[^)]+)?\)", PAGE):
        path, anchor = target
        doc = ROOT / "docs" / path
        assert doc.exists(), path
        if anchor:
            headings = re.findall(r"^#+ (.+)$", doc.read_text(encoding="utf-8"), re.M)
            slugs = {re.sub(r"[^\w\- ]", "", h.lower()).replace(" ", "-") for h in headings}
            assert anchor[1:] in slugs, (path, anchor)


def test_the_typo_that_lint_catches_is_the_run_that_aborts():
    from aekrunner.dsl.load import load
    from aekrunner.run.dryrun import dry_run

    sample = (ROOT / "courses" / "spike_sample.aek").read_text(encoding="utf-8")
    typo = load(str(ROOT / "courses" / "typo.aek"), sample.replace("color red for 2", "color green for 2"))
    run = dry_run(typo, seed=1)
    said = re.search(r"`aek run typo.aek` agrees: `(\w+) \(([^)]+)\)`", PAGE)
    assert said is not None
    assert (run.result.result, run.result.reason) == (said.group(1), said.group(2))
