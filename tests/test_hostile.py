"""A hostile campaign against every command: bad numbers in strategies and maps, bad option
values, outputs that cannot be written, files that are not files, secrets that must not be
echoed, signals, and sizes.

Each case is one command line. Whatever it is, `aek` must end with a documented status (never 70,
"internal error"), print no traceback, end within a time bound, leave no staging or temporary
file behind and never print a secret planted in a file that is not a map or a run. The cases are
generated from tables, so a new kind of hostility is one row; `test_the_campaign_is_large_enough`
keeps the count at the issue's 300 or more.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from aekrunner.cli import main

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
GARAGE_TEXT = (DATA / "garage.aek").read_text(encoding="utf-8")
LOOP_TEXT = (DATA / "loop.toml").read_text(encoding="utf-8")
SECRET = "TOKEN-5ecret-0f-the-runner"
DOCUMENTED = {0, 1, 2, 3, 130, 143}  # docs/cli.md, "Exit codes"; 70 is the bug exit
BOUND_S = 30.0  # a case that takes longer has hung, as far as a team is concerned


class Hung(BaseException):
    """Raised by the alarm in a case that runs too long (not an Exception: main() would call it a
    bug and go on)."""


@dataclass(frozen=True)
class Case:
    kind: str
    name: str
    argv: tuple[str, ...]  # {d} is the case's folder, {run} a finished run's folder
    files: dict[str, str] = field(default_factory=dict, hash=False)  # written into {d} first
    subprocess: bool = False  # for what can block in the kernel (FIFOs, devices) or is a signal
    signal_after: tuple[int, str] | None = None  # (signal, a path whose existence starts the clock)
    statuses: frozenset[int] = frozenset(DOCUMENTED)
    writes: str | None = None  # a planted file that the command may replace (its -o FILE)
    fifos: tuple[str, ...] = ()  # FIFOs made in {d} under these names, besides {d}/fifo

    @property
    def id(self) -> str:
        return f"{self.kind}:{self.name}"


def _strategy(text: str, course: str | None = None) -> str:
    return text if course is None else text.replace('course "loop.toml" out', f'course "{course}" out')


CASES: list[Case] = []


def _add(*cases: Case) -> None:
    CASES.extend(cases)


# ---- hostile values in a strategy: every number of a small strategy replaced ----------------
HOSTILE_NUMBERS = ("1e999", "-1e999", "1e308", "-1e308", "1e-320", "0", "-0",
                   "123456789012345678901234567890")
_NUMBER = re.compile(r"(?<![\w.])\d+(?:\.\d+)?(?![\w.])")


def _number_spans(text: str) -> list[tuple[int, int]]:
    spans, start = [], 0
    for line in text.splitlines(keepends=True):
        code = line.split("#", 1)[0]
        for m in _NUMBER.finditer(code):
            if code.count('"', 0, m.start()) % 2 == 0:  # not inside a name
                spans.append((start + m.start(), start + m.end()))
        start += len(line)
    return spans


for n, (a, b) in enumerate(_number_spans(GARAGE_TEXT)):
    for value in HOSTILE_NUMBERS:
        text = GARAGE_TEXT[:a] + value + GARAGE_TEXT[b:]
        files = {"s.aek": text, "loop.toml": LOOP_TEXT}
        _add(Case("strategy-value", f"number{n}={value}", ("check", "{d}/s.aek"), files),
             Case("strategy-value", f"number{n}={value} run",
                  ("run", "{d}/s.aek", "--time-limit", "1", "-o", "{d}/out", "--no-plots"), files))

# ---- hostile values in a map --------------------------------------------------------------
for n, (a, b) in enumerate(_number_spans(LOOP_TEXT)):
    for value in ("1e999", "-1e999", "nan", "1e308", "-5", "0"):
        files = {"s.aek": GARAGE_TEXT, "loop.toml": LOOP_TEXT[:a] + value + LOOP_TEXT[b:]}
        _add(Case("map-value", f"number{n}={value}",
                  ("run", "{d}/s.aek", "--time-limit", "1", "--no-plots"), files))

# ---- hostile option values -----------------------------------------------------------------
BAD_VALUES = ("nan", "inf", "-inf", "1e999", "-1", "0", "", "abc", "1e-300",
              "18446744073709551616", "\x1b[31mred")
_RUN = ("run", str(DATA / "garage.aek"), "--no-plots")
_SWEEP = ("sweep", str(DATA / "garage.aek"), "--no-plots", "--no-progress", "-o", "{d}/sweep")
OPTIONS = {
    "run --seed": (*_RUN, "--time-limit", "1", "--seed"),
    "run --time-limit": (*_RUN, "--time-limit"),
    "run --realtime": (*_RUN, "--time-limit", "0.05", "--realtime"),
    "run --layout": (*_RUN, "--time-limit", "1", "--layout"),
    "run --set": (*_RUN, "--time-limit", "1", "--set"),
    "run --set SPEED=": (*_RUN, "--time-limit", "1", "--set", "SPEED="),
    "run --profile": (*_RUN, "--time-limit", "1", "--profile"),
    "run --map": (*_RUN, "--time-limit", "1", "--map"),
    "sweep --runs": (*_SWEEP, "--time-limit", "1", "-j", "1", "--runs"),
    "sweep -j": (*_SWEEP, "--time-limit", "1", "--runs", "1", "-j"),
    "sweep --seed": (*_SWEEP, "--time-limit", "1", "--runs", "1", "-j", "1", "--seed"),
    "sweep --time-limit": (*_SWEEP, "--runs", "1", "-j", "1", "--time-limit"),
    "sweep --fail-under": (*_SWEEP, "--time-limit", "1", "--runs", "1", "-j", "1", "--fail-under"),
    "sweep --vary": (*_SWEEP, "--time-limit", "1", "--runs", "1", "-j", "1", "--vary"),
    "sweep --vary SPEED=": (*_SWEEP, "--time-limit", "1", "--runs", "1", "-j", "1", "--vary",
                            "SPEED="),
    "calibrate odometry --heading-weight": ("calibrate", "odometry", "{run}", "--heading-weight"),
    "lint --select": ("lint", str(DATA / "garage.aek"), "--select"),
}
for option, argv in OPTIONS.items():
    for value in BAD_VALUES:
        if argv[-1].endswith("="):  # the value goes into the assignment
            full = (*argv[:-1], argv[-1] + value)
            if "--vary" in argv:
                full = (*argv[:-1], f"{argv[-1]}{value}:{value}:2")
        else:
            full = (*argv, value)
        _add(Case("option", f"{option} {value!r}", full))

# ---- outputs that cannot be written --------------------------------------------------------
_NOTES = {"notes.txt": "mine\n"}
OUT_TARGETS = {
    "a file": "{d}/notes.txt",
    "under a file": "{d}/notes.txt/x",
    "/dev/null": "/dev/null",
    "/proc": "/proc/self/nothing",
    "a name too long": "{d}/" + "n" * 300,
    "an escape in the name": "{d}/a\x1b[2Jb",
    "a newline in the name": "{d}/a\nb",
    "a folder of that name": "{d}",
}
OUT_COMMANDS = {
    "run": ("run", str(DATA / "garage.aek"), "--time-limit", "1", "--no-plots", "-o"),
    "sweep": ("sweep", str(DATA / "garage.aek"), "--runs", "1", "-j", "1", "--time-limit", "1",
              "--no-plots", "--no-progress", "-o"),
    "view": ("view", "{run}", "-o"),
    "graph": ("graph", str(DATA / "garage.aek"), "--format", "dot", "-o"),
    "graph svg": ("graph", str(DATA / "garage.aek"), "--format", "svg", "-o"),
}
for command, argv in OUT_COMMANDS.items():
    for target, path in OUT_TARGETS.items():
        replaces = "notes.txt" if target == "a file" and command in ("view", "graph", "graph svg") else None
        _add(Case("output", f"{command} -o {target}", (*argv, path), dict(_NOTES), writes=replaces))

# ---- files that are not files, or not what they should be ----------------------------------
INPUTS = {
    "/dev/zero": ("/dev/zero", {}, True),
    "a FIFO": ("{d}/fifo", {}, True),
    "a folder": ("{d}", {}, False),
    "missing": ("{d}/missing.aek", {}, False),
    "empty": ("{d}/empty", {"empty": ""}, False),
    "binary": ("{d}/bin", {"bin": "\x00\x01\x02\xff" * 64}, False),
    "UTF-16": ("{d}/u16", {"u16": "\ufeffstrategy"}, False),  # written as UTF-16 below
    "invalid UTF-8": ("{d}/bad", {"bad": "strategy \udcff"}, False),
    "a symlink loop": ("{d}/loop", {}, False),
    "too large": ("{d}/huge", {}, False),
    "a secret": ("{d}/creds.toml", {"creds.toml": f'token = "{SECRET}"\n'}, False),
}
INPUT_COMMANDS = {
    "check": ("check",),
    "lint": ("lint",),
    "fmt --check": ("fmt", "--check"),
    "run": ("run", "--time-limit", "1", "--no-plots"),
    "graph": ("graph",),
    "ast": ("ast",),
    "view": ("view",),
    "calibrate light": ("calibrate", "light"),
    "calibrate color": ("calibrate", "color"),
    "calibrate odometry": ("calibrate", "odometry"),
    "run --map": ("run", str(DATA / "garage.aek"), "--time-limit", "1", "--no-plots", "--map"),
}
for command, argv in INPUT_COMMANDS.items():
    for what, (path, files, blocking) in INPUTS.items():
        _add(Case("input", f"{command} {what}", (*argv, path), dict(files), subprocess=blocking))

# ---- a strategy whose map is not a map -----------------------------------------------------
COURSES = {
    "/dev/zero": "/dev/zero",
    "a FIFO": "fifo",
    "a folder": ".",
    "a secret": "creds.toml",
    "a secret outside the folder": "../creds.toml",
    "/etc/passwd": "/etc/passwd",
    "missing": "nowhere.toml",
    "a symlink loop": "loop",
    "too large": "huge",
}
for command in ("check", "lint", "run", "view"):
    for what, course in COURSES.items():
        files = {"s.aek": _strategy(GARAGE_TEXT, course), "creds.toml": f'token = "{SECRET}"\n'}
        argv = (command, "{d}/s.aek") + (("--time-limit", "1", "--no-plots") if command == "run"
                                         else ("-o", "{d}/v.html") if command == "view" else ())
        _add(Case("course", f"{command} course {what}", argv, files,
                  subprocess=what in ("/dev/zero", "a FIFO")))

# ---- a run folder that lies -----------------------------------------------------------------
SUMMARIES = {
    "a list": "[]",
    "null": "null",
    "a number": "1e999",
    "wrong types": '{"seed": "x", "result": 3, "strategy_file": 7}',
    "deep nesting": "[" * 100_000 + "]" * 100_000,
    "a secret file named": '{"strategy_file": "../creds.toml", "strategy_sha256": "00"}',
    "/etc/passwd named": '{"strategy_file": "/etc/passwd"}',
    "not JSON": "{",
    "invalid UTF-8": "{\udcff}",
}
for command in (("view",), ("calibrate", "light"), ("calibrate", "odometry")):
    for what, summary in SUMMARIES.items():
        files = {"r/summary.json": summary, "r/trace.csv": "t_ms,block\n", "r/events.jsonl": "",
                 "creds.toml": f'token = "{SECRET}"\n'}
        argv = (*command, "{d}/r") + (("-o", "{d}/v.html") if command == ("view",) else ())
        _add(Case("run-folder", f"{' '.join(command)} summary {what}", argv, files))
    for name in ("summary.json", "events.jsonl", "trace.csv"):
        files = {"r/summary.json": "{}", "r/trace.csv": "t_ms,block\n", "r/events.jsonl": ""}
        del files[f"r/{name}"]
        argv = (*command, "{d}/r") + (("-o", "{d}/v.html") if command == ("view",) else ())
        _add(Case("run-folder", f"{' '.join(command)} {name} a FIFO", argv, files,
                  subprocess=True, fifos=(f"r/{name}",)))

# ---- signals -------------------------------------------------------------------------------
for sig, status in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
    name = signal.Signals(sig).name
    _add(Case("signal", f"run {name}", ("run", str(DATA / "garage.aek"), "--realtime", "1",
                                          "--time-limit", "30", "--no-plots", "-o", "{d}/out"),
              subprocess=True, signal_after=(sig, "{d}/out"), statuses=frozenset({status})),
         Case("signal", f"sweep {name}", ("sweep", str(DATA / "garage.aek"), "--runs", "50",
                                            "-j", "2", "--time-limit", "5", "--no-plots",
                                            "--no-progress", "-o", "{d}/sw"),
              subprocess=True, signal_after=(sig, "{d}/sw"), statuses=frozenset({status})))

# ---- sizes ----------------------------------------------------------------------------------
SIZES = {
    "100,000 unclosed (": "(" * 100_000,
    "20,000 lines of syntax errors": "block ) ( }\n" * 20_000,
    "a 1 MB line": "#" + "x" * 1_000_000 + "\nstrategy",
    "5,000 nested braces": 'strategy "s"\n' + "{" * 5_000,
    "a chain of 3,000 constants": "".join(f"const C{i} = C{i + 1}\n" for i in range(3_000))
                                  + "const C3000 = 1\n",
    "3,000 profiles extending each other": "".join(
        f"profile p{i} extends p{i + 1} {{}}\n" for i in range(3_000)) + "profile p3000 {}\n",
    "a flat chain of 300 or": 'strategy "s"\nsection a { block "b" stop { until '
                              + " or ".join(["time 1 s"] * 300) + " } }\n",
}
for what, text in SIZES.items():
    for command in ("check", "lint", "fmt --check", "graph"):
        _add(Case("size", f"{command} {what}", (*command.split(), "{d}/big.aek"), {"big.aek": text}))


# ---- running a case -------------------------------------------------------------------------
def _prepare(case: Case, d: Path) -> None:
    for name, text in case.files.items():
        path = d / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if name == "u16":
            path.write_bytes(text.encode("utf-16"))
        else:
            path.write_bytes(text.encode("utf-8", "surrogateescape"))
    os.mkfifo(d / "fifo")
    for name in case.fifos:
        (d / name).parent.mkdir(parents=True, exist_ok=True)
        os.mkfifo(d / name)
    os.symlink("loop", d / "loop")
    with open(d / "huge", "wb") as f:  # sparse: 200 MB that take no room
        f.truncate(200 * 2**20)


def _argv(case: Case, d: Path, run_dir: Path) -> list[str]:
    return [a.replace("{d}", str(d)).replace("{run}", str(run_dir)) for a in case.argv]


def _in_process(argv: list[str], capsys) -> tuple[int, str]:
    def alarm(signum, frame):
        raise Hung

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, BOUND_S)
    try:
        try:
            status = main(argv)
        except SystemExit as exc:  # argparse's usage errors
            status = exc.code if isinstance(exc.code, int) else 2
    except Hung:
        pytest.fail(f"no answer within {BOUND_S:g} s")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    out = capsys.readouterr()
    return status, out.out + out.err


def _in_subprocess(case: Case, argv: list[str], d: Path) -> tuple[int, str]:
    proc = subprocess.Popen([sys.executable, "-m", "aekrunner.cli", *argv], cwd=d,
                            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, start_new_session=True)
    try:
        if case.signal_after is not None:
            sig, path = case.signal_after
            started = Path(path.replace("{d}", str(d)))
            deadline = time.monotonic() + BOUND_S
            while not started.exists():
                assert time.monotonic() < deadline and proc.poll() is None, "never started"
                time.sleep(0.05)
            time.sleep(0.5)
            os.killpg(proc.pid, sig) if sig == signal.SIGINT else proc.send_signal(sig)
        out, _ = proc.communicate(timeout=BOUND_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"no answer within {BOUND_S:g} s")
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return proc.returncode, out.decode("utf-8", "replace")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    """A finished run's folder, for the commands that read one."""
    d = tmp_path_factory.mktemp("run")
    assert main(["run", str(DATA / "garage.aek"), "--time-limit", "2", "-o", str(d / "r")]) == 0
    return d / "r"


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_a_hostile_case_gets_a_clear_answer(case, tmp_path, run_dir, capsys):
    d = tmp_path / "case"
    d.mkdir()
    _prepare(case, d)
    before = {p: p.read_bytes() for p in d.rglob("*") if p.is_file() and not p.is_symlink()
              and p.stat().st_size < 2**20}
    argv = _argv(case, d, run_dir)
    status, said = (_in_subprocess(case, argv, d) if case.subprocess
                    else _in_process(argv, capsys))
    assert status in case.statuses, f"exit {status}:\n{said}"
    assert "Traceback" not in said and "internal error" not in said, said
    if case.kind in ("course", "run-folder"):  # a file named by another: never echoed
        assert SECRET not in said, said
    if status != 0:
        assert said.strip(), "a failure with nothing said"
    assert "\x1b[2J" not in said and "\x1b[31m" not in said, "a control sequence printed raw"
    left = [p.name for p in d.rglob("*") if p.name.startswith(".aek-") or p.name.endswith(".tmp")]
    assert left == [], f"left behind: {left}"
    for path, data in before.items():  # inputs are read, never changed
        assert path.name == case.writes or path.read_bytes() == data, f"{path.name} was changed"


def test_the_campaign_is_large_enough():
    kinds = {c.kind for c in CASES}
    assert len(CASES) >= 300 and len({c.id for c in CASES}) == len(CASES)
    assert kinds == {"strategy-value", "map-value", "option", "output", "input", "course",
                     "run-folder", "signal", "size"}
