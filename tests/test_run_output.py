"""A run's output folder: checked before the run, written as one set, never a mix of two runs,
and a clear one-line error (exit 2) for every problem with it."""

from __future__ import annotations

import errno
import fcntl
import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aekrunner.cli import main

ROOT = Path(__file__).resolve().parents[1]
GARAGE = ROOT / "tests" / "data" / "garage.aek"  # a short strategy on a small map
FAST = ["--time-limit", "2", "--no-plots"]


def _digests(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def _run(capsys, *args: str) -> tuple[int, str, str]:
    status = main(["run", str(GARAGE), *args])
    out = capsys.readouterr()
    return status, out.out, out.err


@pytest.mark.parametrize("where", ["a file", "under a file", "/dev/null"])
def test_an_unusable_out_is_refused_before_the_run(where, tmp_path, capsys):
    afile = tmp_path / "notes.txt"
    afile.write_text("mine\n", encoding="utf-8")
    out = {"a file": afile, "under a file": afile / "run", "/dev/null": Path("/dev/null")}[where]
    status, stdout, err = _run(capsys, "--out", str(out), *FAST)
    assert status == 2 and "result:" not in stdout  # refused before any work
    assert err.startswith(f"aek run: {out}") and len(err.strip().splitlines()) == 1, err
    assert afile.read_text(encoding="utf-8") == "mine\n"


def test_a_second_run_into_the_same_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    fd = os.open(out, os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_EX)  # as a run that is writing there holds it
    try:
        status, _, err = _run(capsys, "--out", str(out), *FAST)
    finally:
        os.close(fd)
    assert status == 2 and "another aek run is writing there" in err


def test_a_full_disk_leaves_the_earlier_run_whole(tmp_path, capsys, monkeypatch):
    out = tmp_path / "run"
    assert _run(capsys, "--out", str(out), *FAST)[0] == 0
    before = _digests(out)
    from aekrunner.run import report

    real = report.atomic_write

    def full(path, text):
        if Path(path).name == "events.jsonl":
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        real(path, text)

    monkeypatch.setattr(report, "atomic_write", full)
    status, _, err = _run(capsys, "--out", str(out), "--seed", "7", *FAST)
    assert status == 2 and "No space left on device" in err and "keeps what it had" in err
    assert _digests(out) == before  # nothing of the second run, nothing left behind


def test_files_of_an_earlier_run_that_this_one_does_not_write_are_removed(tmp_path, capsys):
    out = tmp_path / "run"
    assert _run(capsys, "--out", str(out), "--time-limit", "2")[0] == 0
    assert (out / "trajectory.png").is_file()
    (out / "view.html").write_text("<p>the earlier run</p>", encoding="utf-8")
    (out / "mine.txt").write_text("not aek's", encoding="utf-8")
    assert _run(capsys, "--out", str(out), *FAST)[0] == 0
    assert sorted(p.name for p in out.iterdir()) == ["events.jsonl", "mine.txt", "summary.json",
                                                     "trace.csv"]


def test_sigterm_during_the_run_leaves_the_folder_as_it_was(tmp_path, capsys):
    out = tmp_path / "run"
    assert _run(capsys, "--out", str(out), *FAST)[0] == 0
    before = _digests(out)
    proc = subprocess.Popen([sys.executable, "-m", "aekrunner.cli", "run", str(GARAGE), "--out",
                             str(out), "--realtime", "1", "--time-limit", "30", "--no-plots"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not any(p.name.startswith(".aek-run-") for p in out.iterdir()):
        assert time.monotonic() < deadline and proc.poll() is None, "the run never started"
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 143
    assert "Traceback" not in proc.stderr.read()
    assert _digests(out) == before  # no staging folder, no temporary file, the earlier run whole


def test_a_folder_name_that_is_not_utf8_is_written_and_shown(tmp_path, capsys):
    out = Path(os.fsdecode(bytes(tmp_path) + b"/run-\xff"))
    status, stdout, _ = _run(capsys, "--out", str(out), *FAST)
    assert status == 0 and "run-\ufffd" in stdout
    assert (out / "summary.json").is_file()


@pytest.mark.parametrize("command", [("graph", "--format", "dot"), ("graph", "--format", "svg")])
def test_an_output_that_is_a_device_is_written_into_not_replaced(tmp_path, command):
    """`-o /dev/null` (or a FIFO) discards the output: a rename onto it would put a regular file
    in the device's place, for every program on the machine when run as root."""
    import stat
    import threading

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    garage = Path(__file__).resolve().parent / "data" / "garage.aek"
    r = subprocess.run([sys.executable, "-m", "aekrunner.cli", *command[:1], str(garage), *command[1:],
                        "-o", str(fifo)], capture_output=True, text=True, timeout=120)
    reader.join(60)
    assert r.returncode == 0, r.stderr
    assert stat.S_ISFIFO(fifo.stat().st_mode)  # still the pipe, not a file in its place
    assert got and got[0].strip()  # and the output went through it
    r = subprocess.run([sys.executable, "-m", "aekrunner.cli", *command[:1], str(garage), *command[1:],
                        "-o", "/dev/null"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_reader_that_goes_away_does_not_lose_the_run(tmp_path):
    """`aek run ... -o DIR | head -1`: the summary's reader closes the pipe before the files are
    written; the files are written all the same, and the run exits 0 without a traceback."""
    out = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-m", "aekrunner.cli", "run", str(GARAGE), "--out", str(out),
                          *FAST], stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT)
    assert p.stdout is not None and p.stderr is not None
    p.stdout.close()  # the reader is gone before the first line
    err = p.stderr.read().decode()
    assert p.wait(timeout=120) == 0, err
    assert "Traceback" not in err and "Exception ignored" not in err, err
    assert sorted(f.name for f in out.iterdir()) == ["events.jsonl", "summary.json", "trace.csv"]
