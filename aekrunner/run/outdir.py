"""The folder a run's (or a sweep's) files go to: checked before the work starts, written as one set.

Why: the files of a run (trace.csv, events.jsonl, summary.json and the plots) only mean something
together. Written one by one into the folder, a full disk, a Ctrl-C or a second run into the same
folder used to leave a mix of two runs, and a bad `--out` was found only after the whole run.
So the folder is checked (and locked) first; the files are written into a hidden staging folder
inside it; then they are moved into place with the signals that would stop us held back, and
files of an earlier run that this run does not write are removed. Whatever happens before that,
the folder keeps the earlier run whole, and the staging folder is removed.
"""

from __future__ import annotations

import fcntl
import os
import shutil
import signal
import tempfile
from pathlib import Path

RUN_FILES = ("trace.csv", "events.jsonl", "summary.json", "trajectory.png", "signals.png",
             "view.html")
"""Every file that belongs to one run (`aek view DIR` adds view.html)."""

SWEEP_FILES = ("sweep.csv", "summary.json", "junit.xml", "success.png", "lap_times.png",
               "failures.png")
"""Every file that belongs to one sweep."""


class OutputError(Exception):
    """The output folder cannot be used: one line naming the path and the cause."""


def _why(exc: OSError) -> str:
    return exc.strerror or str(exc)


class RunOutput:
    """A run's output folder, from `open()` (before the run) to `commit()` (after it).
    ``files`` are the names that make up one set (an earlier set's extra files are removed),
    ``command`` the command named when another one is writing there."""

    def __init__(self, out: Path, files: tuple[str, ...] = RUN_FILES, command: str = "run") -> None:
        self.out = out
        self.files = files
        self.command = command
        self.staging: Path | None = None
        self._lock: int | None = None
        self._created = False

    def open(self) -> RunOutput:
        """Check the folder, create it if need be, lock it and make the staging folder."""
        out = self.out
        try:
            exists = out.exists()  # a name too long, say, raises even here
        except OSError as exc:
            raise OutputError(f"{out}: cannot be used ({_why(exc)})") from None
        if exists and not out.is_dir():
            raise OutputError(f"{out}: exists and is not a folder")
        try:
            self._created = not exists
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"{out}: cannot create the folder ({_why(exc)})") from None
        try:
            self._lock = os.open(out, os.O_RDONLY)
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self.close()
            raise OutputError(f"{out}: another aek {self.command} is writing there; give each "
                              f"{self.command} its own --out") from None
        except OSError as exc:
            self.close()
            raise OutputError(f"{out}: cannot be used ({_why(exc)})") from None
        try:
            self.staging = Path(tempfile.mkdtemp(dir=out, prefix=".aek-run-"))
        except OSError as exc:
            self.close()
            raise OutputError(f"{out}: cannot write there ({_why(exc)})") from None
        return self

    def write_failed(self, exc: OSError) -> OutputError:
        """The error for an OS error while the files were staged: the folder is untouched."""
        name = Path(exc.filename or "").name or "the files"
        return OutputError(f"{self.out}: cannot write {name} ({_why(exc)}); the folder keeps what "
                           "it had")

    def commit(self, written: list[Path]) -> list[Path]:
        """Move the staged files into the folder as one set; returns where they now are."""
        assert self.staging is not None, "open() first"
        names = [p.name for p in written]
        held = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}
        old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
        try:
            for name in self.files:
                if name not in names:
                    try:
                        (self.out / name).unlink()  # an earlier run's, which would now mislead
                    except FileNotFoundError:
                        pass
            for name in names:
                os.replace(self.staging / name, self.out / name)
        except OSError as exc:
            raise OutputError(f"{self.out}: cannot move the files into place ({_why(exc)})") from None
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
        return [self.out / name for name in names]

    def close(self) -> None:
        """Remove the staging folder (and the folder itself if this run made it and wrote
        nothing), and release the lock."""
        if self.staging is not None:
            shutil.rmtree(self.staging, ignore_errors=True)
            self.staging = None
        if self._created:
            try:
                self.out.rmdir()  # only when empty: the run failed before its files were in
            except OSError:
                pass
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None

    def __enter__(self) -> RunOutput:
        return self.open()

    def __exit__(self, *exc) -> None:
        self.close()
