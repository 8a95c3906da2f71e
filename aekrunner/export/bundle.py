"""What `aek export --target c` writes: a folder that builds on its own, and how it is written.

Why a module of its own: the folder's contents (the plan's tables, the sizes fitted to the plan,
a copy of the runtime, the build files, the nxtOSEK and SPIKE-RT glue) are one product that a team copies to
its robot project, and `aek export` must never leave half of it, nor overwrite a folder it did
not write. So the files are made in memory, written into a staging folder beside the target,
and swapped in; a folder is replaced only when it holds the marker file of an earlier export.

The sizes: the runtime's fixed arrays have maxima for the host (aek_*.h's defaults), far more than
one plan needs and than the NXT's 64 KB of RAM holds. `aek_config.h` sets each maximum to what
this plan uses, so that the robot build is as small as the plan allows, and the runtime's own
checks (aek_runtime_init refuses a table beyond a maximum) still hold.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

from .. import __version__
from .. import plan as P
from ..runtime.geometry import Region
from .cbuild import RUNTIME_DIR
from .csource import HEADER, SOURCE, plan_source

PACKAGE_C = Path(__file__).resolve().parent / "c"
MARKER = ".aek-export"
"""The file that marks a folder written by `aek export` (the only kind it replaces)."""
CONFIG = "aek_config.h"
TARGETS = ("c",)
PLATFORMS = ("nxtosek", "spike")
"""The platform applications every export carries, each a folder of aekrunner/export/c copied as
it is: the NXT under nxtOSEK, and the SPIKE Prime hub under SPIKE-RT."""

ROBOT_EVENTS = 32
"""Events the robot build keeps between drains (the host's 256 serve the simulator's trace)."""


class ExportError(Exception):
    """The folder cannot be written: one line naming the path and the cause."""


def _expr_depth(e: P.Expr) -> int:
    """The most values the postfix evaluator holds at once for `e`."""
    if isinstance(e, P.Obs):
        return 1
    if isinstance(e, P.Not):
        return _expr_depth(e.operand)
    assert isinstance(e, P.And | P.Or)
    return max(_expr_depth(e.left), 1 + _expr_depth(e.right))


def sizes(plan: P.Plan) -> dict[str, int]:
    """Each maximum of the runtime's headers, fitted to `plan` (at least 1, or the least the
    runtime accepts)."""
    blocks = [it for it in plan.items if isinstance(it, P.Block)]
    ends = [e for b in blocks for e in b.conditions]
    scans = [b.method for b in blocks if isinstance(b.method, P.Scan)]
    corners = [len(Region(c.area).xs) for c in plan.corrections.values()]
    corners += [len(e.area.points) for e in ends
                if isinstance(e, P.AreaEnd) and isinstance(e.area, P.PolygonArea)]
    windows = [max(2, int(round(e.over_ms / 4))) for e in ends if isinstance(e, P.StepEnd)]
    depths = [_expr_depth(c.when) for it in plan.items if isinstance(it, P.Decision) for c in it.cases]
    obs = {w.name for m in scans for w in m.detect}
    return {
        "AEK_CONDITIONS_MAX": max([1, *(len(b.conditions) for b in blocks)]),
        "AEK_STEP_WINDOW_MAX": max([2, *windows]),
        "AEK_CORRECTIONS_MAX": max([1, *(len(b.corrections) for b in blocks)]),
        "AEK_CORRECTION_EVENTS_MAX": 8,
        "AEK_POLYGON_MAX": max([3, *corners]),
        "AEK_PARTITION_WINDOWS_MAX": max([1, *(len(m.detect) for m in scans)]),
        "AEK_PARTITION_HITS_MAX": 256 if scans else 1,
        "AEK_EXPR_STACK_MAX": max([1, *depths]),
        "AEK_EVENTS_MAX": ROBOT_EVENTS,
        "AEK_HOST_TASKS_MAX": 1,
        "AEK_RUNTIME_ITEMS_MAX": max(1, len(plan.items)),
        "AEK_OBS_MAX": max(1, len(obs)),
        "AEK_MOVING_AVERAGE_MAX_WINDOW": max(1, plan.light.smoothing),
    }


def config_header(plan: P.Plan) -> str:
    rows = "".join(f"#define {name} {value}\n" for name, value in sizes(plan).items())
    return ("/* The runtime's maxima fitted to this plan (written by `aek export`). Built with\n"
            " * -DAEK_USE_CONFIG, every runtime header takes these instead of its host defaults. */\n"
            "#ifndef AEK_CONFIG_H\n#define AEK_CONFIG_H\n\n" + rows + "\n#endif\n")


RUNTIME_SOURCES = tuple(sorted(p.name for p in RUNTIME_DIR.glob("*.c")))


def makefile() -> str:
    objs = " ".join(f"runtime/{n[:-2]}.o" for n in RUNTIME_SOURCES)
    return f"""\
# The strategy's program for a host with a C99 compiler: the portable runtime and the plan's
# tables as one static library, libaek.a (the robot builds are nxtosek/Makefile and
# spike/Makefile.inc). `make check`
# builds it as the tests do: C99, every warning an error.
CC ?= cc
AR ?= ar
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Werror -pedantic
CPPFLAGS += -DAEK_USE_CONFIG -Istrategy -Iruntime
OBJS = {objs} strategy/aek_strategy.o

libaek.a: $(OBJS)
\t$(AR) rcs $@ $(OBJS)

.c.o:
\t$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

check: libaek.a

clean:
\trm -f $(OBJS) libaek.a

.PHONY: check clean
"""


def readme(plan: P.Plan, profile: str, origin: str) -> str:
    return f"""\
# {plan.name}: the exported program

Written by `aek export` (aekrunner {__version__}) from `{origin}`, profile `{profile}`.
Edit the strategy and export again; do not edit these files.

- `strategy/aek_strategy.c`, `strategy/aek_strategy.h`: the plan as constant tables
  (`aek_strategy_plan`), with each block's name in a comment.
- `strategy/aek_config.h`: the runtime's maxima fitted to this plan (built with `-DAEK_USE_CONFIG`).
- `runtime/`: the portable C runtime (C99, no heap, no I/O); `aek_runtime.h` is its interface.
- `Makefile`: `make` builds `libaek.a` with the host's compiler.
- `nxtosek/`: the application for the NXT under nxtOSEK (see its `README.md`).
- `spike/`: the application for the SPIKE Prime hub under SPIKE-RT (see its `README.md`).

The same tables, built with `real` as double, are what `aek run --runtime c` runs in the
simulator.
"""


def bundle(plan: P.Plan, profile: str | None = None, *, origin: str = "") -> dict[str, str]:
    """Every file of the export, by its path in the folder."""
    prof = profile or plan.default_profile
    header, source = plan_source(plan, prof, origin=origin)
    files = {f"strategy/{HEADER}": header, f"strategy/{SOURCE}": source,
             f"strategy/{CONFIG}": config_header(plan), "Makefile": makefile(),
             "README.md": readme(plan, prof, origin)}
    for path in sorted(RUNTIME_DIR.iterdir()):
        if path.suffix in (".c", ".h"):
            files[f"runtime/{path.name}"] = path.read_text(encoding="utf-8")
    for platform in PLATFORMS:
        glue = PACKAGE_C / platform
        if glue.is_dir():
            for path in sorted(glue.iterdir()):
                if path.is_file():
                    files[f"{platform}/{path.name}"] = path.read_text(encoding="utf-8")
    files[MARKER] = json.dumps({"aekrunner": __version__, "strategy": plan.name, "profile": prof,
                                "origin": origin}, ensure_ascii=False) + "\n"
    return files


def write_bundle(out: Path, files: dict[str, str]) -> None:
    """Write `files` as the folder `out`, all or nothing: a staging folder beside it, then swapped
    in. An existing `out` must be empty or an earlier export (its MARKER file)."""
    try:
        if out.exists():
            if not out.is_dir():
                raise ExportError(f"{out}: exists and is not a folder")
            if any(out.iterdir()) and not (out / MARKER).is_file():
                raise ExportError(f"{out}: is not empty and was not written by `aek export`; "
                                  "give an empty or new folder")
        parent = out.resolve().parent
        parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=parent))
    except OSError as exc:
        raise ExportError(f"{out}: cannot be written ({exc.strerror or exc})") from None
    old: Path | None = None
    try:
        for rel, text in files.items():
            path = staging / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8", newline="\n")
        os.chmod(staging, 0o755)  # mkdtemp makes it private
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old.", dir=parent))
            os.replace(out, old / "x")
        os.replace(staging, out)
    except BaseException as exc:  # a full disk, or Ctrl-C between the two renames
        if old is not None and not out.exists():  # put the earlier export back
            os.replace(old / "x", out)
        if isinstance(exc, OSError):
            raise ExportError(f"{out}: cannot be written ({exc.strerror or exc})") from None
        raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
