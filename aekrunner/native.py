"""The compiled build: which modules mypyc compiles, and whether this process runs them.

Why: a dry run spends its time in the per-tick Python of the runtime (balancer, tasks, conditions,
interpreter) and the simulator (plant, sensors, pymunk glue). `pip install` compiles those modules
with mypyc into C extensions, which makes a lap about three times faster. They do the same float
operations in the same order as plain Python (and are built with `-ffp-contract=off`, so no fused
multiply-add creeps in), so a trace is bit-identical either way; tests/test_native.py checks it.

The build writes `native-build.txt` beside this file: the SHA-256 of every compiled source. The
first import of a compiled module asks `use_compiled()`, which says no, and so loads the plain
Python sources of *all* of them, when
- `AEK_PURE_PYTHON=1` is set (profiling, debugging, the equivalence test);
- there is no build record (installed with `AEK_PURE_PYTHON=1`, or no C compiler);
- a compiled module's source changed since the build (an editable checkout being edited; run
  `pip install -e .` again to compile). All of them, as compiled modules call each other directly
  and would keep running the old code. A note on stderr says so.

This module uses the standard library only: setup.py reads `COMPILED` from it before aekrunner's
dependencies are installed.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from collections.abc import Mapping
from importlib.machinery import ModuleSpec
from pathlib import Path

# per-tick code only: parsing, maps, rasters, reports and the CLI stay plain Python
COMPILED = (
    "aekrunner.runtime.balancer",
    "aekrunner.runtime.conditions",
    "aekrunner.runtime.controllers",
    "aekrunner.runtime.correction",
    "aekrunner.runtime.geometry",
    "aekrunner.runtime.interpret",
    "aekrunner.runtime.light",
    "aekrunner.runtime.odometry",
    "aekrunner.runtime.partition",
    "aekrunner.runtime.scheduler",
    "aekrunner.runtime.state",
    "aekrunner.runtime.tasks",
    "aekrunner.runtime.trace",
    "aekrunner.sim.diffdrive",
    "aekrunner.sim.diffparams",
    "aekrunner.sim.dynamics",
    "aekrunner.sim.heights",
    "aekrunner.sim.params",
    "aekrunner.sim.robot",
    "aekrunner.sim.seesaw",
    "aekrunner.sim.sensors",
    "aekrunner.sim.spot",
    "aekrunner.sim.world",
)
RECORD = "native-build.txt"
PURE_ENV = "AEK_PURE_PYTHON"
PACKAGE_DIR = Path(__file__).resolve().parent


def source_path(module: str, package_dir: Path = PACKAGE_DIR) -> Path:
    """The .py file of a compiled module, e.g. aekrunner.sim.robot -> <package>/sim/robot.py."""
    return package_dir.joinpath(*module.split(".")[1:]).with_suffix(".py")


def digest(path: Path) -> str:
    import hashlib  # only when a compiled module is first imported

    return hashlib.sha256(path.read_bytes()).hexdigest()


def write_record(package_dir: Path, sources: Path | None = None) -> Path:
    """Record the sources' digests in `package_dir` (the build does this after compiling)."""
    sources = sources or package_dir
    lines = [f"{digest(source_path(m, sources))}  {m}\n" for m in COMPILED]
    out = package_dir / RECORD
    out.write_text("".join(lines), encoding="utf-8")
    return out


def decide(package_dir: Path = PACKAGE_DIR,
           environ: Mapping[str, str] | None = None) -> tuple[bool, str]:
    """(whether to run the compiled modules, why) for the package in `package_dir`."""
    env = os.environ if environ is None else environ
    if env.get(PURE_ENV, "") not in ("", "0"):
        return False, f"plain Python ({PURE_ENV} is set)"
    try:
        text = (package_dir / RECORD).read_text(encoding="utf-8")
    except OSError:
        return False, "plain Python (installed without compiling)"
    recorded = {module: sha for sha, module in (line.split() for line in text.splitlines() if line.strip())}
    for module in COMPILED:
        try:
            now = digest(source_path(module, package_dir))
        except OSError:
            return False, f"plain Python ({module} has no source)"
        if recorded.get(module) != now:
            what = "changed since it was compiled" if module in recorded else "is not in the build"
            return False, (f"plain Python ({source_path(module, package_dir).name} {what}; "
                           "`pip install -e .` compiles it again)")
    return True, "compiled with mypyc"


class _Chooser:
    """Finder placed first on `sys.meta_path`: decides once, at the first compiled module
    imported, and then hands out the plain sources if the compiled build is not to be used."""

    def __init__(self) -> None:
        self.compiled: bool | None = None
        self.reason = "undecided: no compiled module imported yet"

    def find_spec(self, fullname: str, path=None, target=None) -> ModuleSpec | None:
        if fullname not in COMPILED:
            return None
        if self.compiled is None:
            self.compiled, self.reason = decide()
            if not self.compiled and "compiles it again" in self.reason:
                print(f"aekrunner: {self.reason}", file=sys.stderr)
        if self.compiled:
            return None  # the normal finders load the extension module
        return importlib.util.spec_from_file_location(fullname, source_path(fullname))


CHOOSER = _Chooser()


def install() -> None:
    if CHOOSER not in sys.meta_path:
        sys.meta_path.insert(0, CHOOSER)


def status() -> str:
    """How this process runs the per-tick modules, after they are imported."""
    loaded = [sys.modules[m] for m in COMPILED if m in sys.modules]
    if not loaded:
        return CHOOSER.reason
    native = [m for m in loaded if not str(getattr(m, "__file__", "")).endswith(".py")]
    if len(native) == len(loaded):
        return "compiled with mypyc"
    if not native:
        return CHOOSER.reason if not CHOOSER.compiled else "plain Python (no compiled modules found)"
    return f"mixed: {len(native)} of {len(loaded)} modules compiled"
