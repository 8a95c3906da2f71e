"""The compiled build (aekrunner/native.py): in use where installed, the same traces as plain
Python bit for bit, and never stale: an edited source falls back to plain Python."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import aekrunner
from aekrunner import native

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = Path(aekrunner.__file__).resolve().parent

STATUS = """
import json, sys
import aekrunner.run.dryrun, aekrunner.sim.robot, aekrunner.sim.diffdrive, aekrunner.runtime.interpret
from aekrunner import native
files = {m: sys.modules[m].__file__ for m in native.COMPILED if m in sys.modules}
print(json.dumps({"status": native.status(), "files": files}))
"""


def _env(pure: bool) -> dict:
    env = {k: v for k, v in os.environ.items() if k != native.PURE_ENV}
    if pure:
        env[native.PURE_ENV] = "1"
    return env


def _status(pure: bool, pythonpath: Path | None = None) -> tuple[dict, str]:
    env = _env(pure)
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    r = subprocess.run([sys.executable, "-c", STATUS], capture_output=True, text=True, env=env,
                       cwd=pythonpath or ROOT, timeout=120, check=True)
    return json.loads(r.stdout), r.stderr


def test_the_installed_build_runs_compiled_modules():
    """The README's install compiles; if this fails, reinstall (`pip install -e .`)."""
    got, err = _status(pure=False)
    assert got["status"] == "compiled with mypyc", (got["status"], err)
    assert got["files"] and not any(f.endswith(".py") for f in got["files"].values())


def test_pure_python_on_request():
    got, _ = _status(pure=True)
    assert native.PURE_ENV in got["status"]
    assert got["files"] and all(f.endswith(".py") for f in got["files"].values())


CASES = [  # (strategy, seed, disturbance, plant): the disturbed runs take every sensor and fault
    # path, the real plant every imperfection's (delays, winding, play, friction, battery, light)
    ("out_2010.aek", 2, "default", "real"),
    ("in_2010.aek", 5, "default", "real"),
    ("out_2010.aek", 3, "harsh", "real"),
    ("in_2010.aek", 1, "none", "ideal"),
    ("out_2010.aek", 4, "default", "ideal"),
    # the differential-drive robot: colour sensor, IMU heading, gear play, grip
    ("spike_sample.aek", 2, "default", "real"),
    ("spike_sample.aek", 3, "harsh", "real"),
]


def _run(tmp: Path, pure: bool, strategy: str, seed: int, disturbance: str, plant: str) -> Path:
    out = tmp / f"{'pure' if pure else 'compiled'}-{Path(strategy).name}-{seed}-{disturbance}-{plant}"
    r = subprocess.run([sys.executable, "-m", "aekrunner.cli", "run", str(ROOT / "courses" / strategy),
                        "--seed", str(seed), "--disturb", disturbance, "--plant", plant,
                        "--out", str(out), "--no-plots"],
                       capture_output=True, text=True, cwd=ROOT, env=_env(pure), timeout=600)
    assert r.returncode in (0, 1), r.stderr
    assert "Traceback" not in r.stderr
    return out


@pytest.mark.parametrize(("strategy", "seed", "disturbance", "plant"), CASES)
def test_compiled_and_plain_python_give_the_same_trace_bytes(tmp_path, strategy, seed, disturbance,
                                                             plant):
    compiled = _run(tmp_path, False, strategy, seed, disturbance, plant)
    pure = _run(tmp_path, True, strategy, seed, disturbance, plant)
    for name in ("trace.csv", "events.jsonl"):
        assert (compiled / name).read_bytes() == (pure / name).read_bytes(), name
    a, b = (json.loads((d / "summary.json").read_text(encoding="utf-8")) for d in (compiled, pure))
    for volatile in ("wall_time_s", "realtime_factor", "task_stats"):
        a.pop(volatile), b.pop(volatile)
    assert a == b


def test_an_edited_source_falls_back_to_plain_python(tmp_path):
    """A copy of the installed package, compiled modules and all, with one source edited."""
    copy = tmp_path / "site"
    shutil.copytree(PACKAGE, copy / "aekrunner", ignore=shutil.ignore_patterns("__pycache__"))
    for lib in PACKAGE.parent.glob("aekrunner__mypyc*"):  # mypyc's shared library sits beside
        shutil.copy2(lib, copy / lib.name)
    got, err = _status(pure=False, pythonpath=copy)
    assert got["status"] == "compiled with mypyc", err  # the copy itself runs compiled
    assert all(f.startswith(str(copy)) for f in got["files"].values())
    seesaw = copy / "aekrunner" / "sim" / "seesaw.py"
    seesaw.write_text(seesaw.read_text(encoding="utf-8") + "\n# edited\n", encoding="utf-8")
    got, err = _status(pure=False, pythonpath=copy)
    assert "seesaw.py changed since it was compiled" in got["status"]
    assert "seesaw.py changed since it was compiled" in err  # said once, on stderr
    assert all(f.endswith(".py") for f in got["files"].values())  # all of them, not only seesaw


def _fake_package(tmp_path: Path) -> Path:
    pkg = tmp_path / "aekrunner"
    for m in native.COMPILED:
        path = native.source_path(m, pkg)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(f"# {m}\n", encoding="utf-8")
    return pkg


def test_decide_reads_the_record_and_the_environment(tmp_path):
    pkg = _fake_package(tmp_path)
    assert native.decide(pkg, {}) == (False, "plain Python (installed without compiling)")
    native.write_record(pkg)
    assert native.decide(pkg, {}) == (True, "compiled with mypyc")
    assert native.decide(pkg, {native.PURE_ENV: "0"})[0] is True
    use, why = native.decide(pkg, {native.PURE_ENV: "1"})
    assert not use and native.PURE_ENV in why
    robot = native.source_path("aekrunner.sim.robot", pkg)
    robot.write_text("# edited\n", encoding="utf-8")
    use, why = native.decide(pkg, {})
    assert not use and "robot.py changed since it was compiled" in why
    native.write_record(pkg)
    record = pkg / native.RECORD
    lines = record.read_text(encoding="utf-8").splitlines()
    record.write_text("\n".join(lines[1:]) + "\n", encoding="utf-8")  # a module added since
    use, why = native.decide(pkg, {})
    assert not use and "is not in the build" in why


def test_every_compiled_module_exists_and_nothing_else_is_listed():
    for m in native.COMPILED:
        assert native.source_path(m).is_file(), m
    assert len(set(native.COMPILED)) == len(native.COMPILED)
    # interfaces that tests replace or subclass stay plain Python
    assert "aekrunner.runtime.hal" not in native.COMPILED
    assert "aekrunner.runtime.fakes" not in native.COMPILED
