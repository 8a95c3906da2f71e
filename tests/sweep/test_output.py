"""A sweep's output folder, as a run's: checked before the first run, written as one set, never a
mix of two sweeps, and one line (exit 2) for every problem with it."""

from __future__ import annotations

import errno
import fcntl
import hashlib
import os
from pathlib import Path

import pytest

from aekrunner.cli import main

ROOT = Path(__file__).resolve().parents[2]
GARAGE = ROOT / "tests" / "data" / "garage.aek"
FAST = ["--runs", "2", "-j", "1", "--time-limit", "1", "--no-progress"]


def _digests(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def _sweep(capsys, *args: str) -> tuple[int, str, str]:
    status = main(["sweep", str(GARAGE), *FAST, *args])
    out = capsys.readouterr()
    return status, out.out, out.err


@pytest.fixture
def counted_runs(monkeypatch) -> list[int]:
    """The seeds of the runs the sweep made (the serial executor runs them in this process)."""
    from aekrunner.run import dryrun

    seeds: list[int] = []
    real = dryrun.dry_run

    def counting(item, **kw):
        seeds.append(kw["seed"])
        return real(item, **kw)

    monkeypatch.setattr(dryrun, "dry_run", counting)
    return seeds


@pytest.mark.parametrize("where", ["a file", "under a file", "/dev/null"])
def test_an_unusable_out_is_refused_before_any_run(where, tmp_path, capsys, counted_runs):
    afile = tmp_path / "notes.txt"
    afile.write_text("mine\n", encoding="utf-8")
    out = {"a file": afile, "under a file": afile / "sweep", "/dev/null": Path("/dev/null")}[where]
    status, stdout, err = _sweep(capsys, "-o", str(out))
    assert status == 2 and counted_runs == [] and stdout == ""
    assert err.startswith(f"aek sweep: {out}") and len(err.strip().splitlines()) == 1, err
    assert afile.read_text(encoding="utf-8") == "mine\n"


def test_a_second_sweep_into_the_same_folder_is_refused(tmp_path, capsys, counted_runs):
    out = tmp_path / "sweep"
    out.mkdir()
    fd = os.open(out, os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_EX)  # as a sweep that is writing there holds it
    try:
        status, _, err = _sweep(capsys, "-o", str(out))
    finally:
        os.close(fd)
    assert status == 2 and counted_runs == []
    assert "another aek sweep is writing there; give each sweep its own --out" in err


def test_a_full_disk_leaves_the_earlier_sweep_whole(tmp_path, capsys, monkeypatch):
    out = tmp_path / "sweep"
    assert _sweep(capsys, "-o", str(out), "--no-plots")[0] == 0
    before = _digests(out)
    from aekrunner.sweep import report

    real = report.atomic_write

    def full(path, text):
        if Path(path).name == "junit.xml":  # the last of the three: two are written already
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        real(path, text)

    monkeypatch.setattr(report, "atomic_write", full)
    status, stdout, err = _sweep(capsys, "-o", str(out), "--no-plots", "--seed", "9")
    assert status == 2 and "wrote" not in stdout
    assert "junit.xml (No space left on device); the folder keeps what it had" in err
    assert _digests(out) == before  # nothing of the second sweep, no staging folder left


def test_plots_of_an_earlier_sweep_are_removed_when_this_one_has_none(tmp_path, capsys):
    out = tmp_path / "sweep"
    assert _sweep(capsys, "-o", str(out))[0] == 0
    assert {"success.png", "lap_times.png", "failures.png"} <= {p.name for p in out.iterdir()}
    (out / "mine.txt").write_text("not aek's", encoding="utf-8")
    status, stdout, _ = _sweep(capsys, "-o", str(out), "--no-plots")
    assert status == 0
    assert sorted(p.name for p in out.iterdir()) == ["junit.xml", "mine.txt", "summary.json",
                                                     "sweep.csv"]
    assert stdout.rstrip().endswith(f"wrote {out / 'sweep.csv'}, {out / 'summary.json'}, "
                                    f"{out / 'junit.xml'}")


def test_a_new_folder_is_not_left_behind_when_the_sweep_is_refused(tmp_path, capsys):
    out = tmp_path / "new" / "sweep"
    status, _, err = _sweep(capsys, "-o", str(out), "--vary", "NOPE=1:2:2")
    assert status == 2 and "NOPE" in err
    assert not out.exists()
