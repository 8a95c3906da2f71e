"""One dry run: strategy -> plan -> interpreter on the simulated robot -> summary and files.

This module is the one place that puts the language, the runtime and the simulator together
(`aek run`, `aek sweep` and `aek view` call it).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..common import DEFAULT_PLANT, RUNTIMES, MapLoadError, map_ref
from ..dsl.compile import compile_plan
from ..dsl.load import Loaded
from ..dsl.mirror import mirrored, needs_mirror
from ..runtime.interpret import Interpreter, RunResult
from .report import TRUTH_FIELDS, build_summary, write_outputs

if TYPE_CHECKING:
    from ..sim.diffdrive import DiffDriveRobot
    from ..sim.maps import CourseMap
    from ..sim.robot import SimRobot


class RunError(Exception):
    """A run that cannot start (no map named, an unknown course or profile, ...): the CLI says
    so and exits 2. A map that cannot be loaded is a common.MapLoadError instead, with its
    diagnostics."""


@dataclass
class DryRun:
    result: RunResult
    summary: dict
    robot: SimRobot | DiffDriveRobot
    map: CourseMap


def map_file(loaded: Loaded, override: str | None = None) -> Path | None:
    """The map file a run uses, or None for a built-in map (or none named)."""
    ref = map_ref(loaded.strategy, loaded.path, override)
    return ref.file() if ref is not None else None


def resolve_map(loaded: Loaded, override: str | None = None):
    """The map of a run: `override` (--map) or the strategy's, as common.MapRef resolves it.
    MapLoadError when it cannot be loaded; RunError when nothing names a map."""
    ref = map_ref(loaded.strategy, loaded.path, override, text=loaded.text)
    if ref is None:
        raise RunError("the strategy names no map: add `course etrobo2010 out` or pass --map")
    try:
        return ref.load()
    except MapLoadError as exc:  # a missing map is shown on the strategy's `course` line
        if loaded.text is not None:
            exc.sources.setdefault(loaded.path, loaded.text)
        raise


def sources(loaded: Loaded, override: str | None = None) -> dict:
    """Where the strategy and the map of a run came from, for summary.json (`aek view DIR`
    reads the strategy back from here, and warns when it has changed since)."""
    import hashlib

    path = None if loaded.path == "<stdin>" else str(Path(loaded.path).resolve())
    mfile = map_file(loaded, override)
    map_digest = None
    if mfile is not None:
        try:
            map_digest = hashlib.sha256(mfile.read_bytes()).hexdigest()
        except OSError:
            map_digest = None  # the run has loaded it; a file gone since is view's to report
    return {"strategy_file": path,
            "strategy_sha256": hashlib.sha256((loaded.text or "").encode("utf-8")).hexdigest(),
            "imports_sha256": loaded.imports_digest,
            "map_file": str(mfile.resolve()) if mfile is not None else None,
            "map_sha256": map_digest}


def plan_for_course(loaded: Loaded, plan, course: str | None):
    """The plan as it runs on `course` (`--course` of export and graph): mirrored when that is
    the other course of the strategy's L/R pair, which needs the map's width; RunError when the
    course is neither the strategy's own nor its mirror image, or the map cannot be loaded."""
    if not course or course == plan.side or plan.side is None:
        return plan
    if not needs_mirror(plan.side, course):
        raise RunError(f"the strategy is written for the {plan.side.upper()} course; --course "
                       f"{course} is not its mirror image")
    try:
        cmap = resolve_map(loaded)
    except MapLoadError as exc:
        raise RunError(f"--course {course} mirrors the strategy, which needs its map: {exc}") from None
    return mirrored(plan, cmap.field.width_mm, course)


def prepare_run(loaded: Loaded, *, side: str | None = None, profile: str | None = None,
                layout: int | str | None = None, map_override: str | None = None):
    """The plan, the map and the course side of a run, or RunError if the options do not fit the
    strategy and map, MapLoadError if the map cannot be loaded (sweeps check this once before
    starting their runs)."""
    assert loaded.checked is not None, "runs are of strategies without errors"
    plan = compile_plan(loaded.checked)
    cmap = resolve_map(loaded, map_override)
    side = (side or plan.side or "out").lower()
    if side not in cmap.courses:
        raise RunError(f"map `{cmap.name}` has no `{side}` course (it has {', '.join(cmap.courses)})")
    if needs_mirror(plan.side, side):  # written for one of a mirrored pair, run on the other
        plan = mirrored(plan, cmap.field.width_mm, side)
    if profile is not None and profile not in plan.profiles:
        raise RunError(f"unknown profile `{profile}`; the strategy has " + ", ".join(plan.profiles))
    if layout is not None and cmap.partitions is not None:
        names = [lay.name for lay in cmap.partitions.layouts]
        if not (isinstance(layout, int) and 0 <= layout < len(names)) and layout not in names:
            raise RunError(f"unknown layout `{layout}`; map `{cmap.name}` has 0..{len(names) - 1}: "
                           + ", ".join(names))
    return plan, cmap, side


def dry_run(loaded: Loaded, *, side: str | None = None, seed: int = 1, disturbance: str = "none",
            profile: str | None = None, time_limit_s: float = 150.0, realtime: float | None = None,
            layout: int | str | None = None, map_override: str | None = None,
            plant: str = DEFAULT_PLANT, runtime: str = "python") -> DryRun:
    """One run; `runtime` "c" runs the plan by the exported C runtime instead of the Python one
    (export.sil), with everything else the same."""
    if runtime not in RUNTIMES:
        raise RunError(f"unknown runtime `{runtime}`; there are " + ", ".join(RUNTIMES))
    plan, cmap, side = prepare_run(loaded, side=side, profile=profile, layout=layout,
                                   map_override=map_override)
    direct = plan.profiles[profile or plan.default_profile].drive == "direct"
    robot: SimRobot | DiffDriveRobot
    if direct:  # a robot that does not balance: two wheels and a caster
        from ..sim.diffdrive import DiffDriveRobot

        robot = DiffDriveRobot(cmap, side, seed=seed, disturbance=disturbance, layout=layout,
                               realtime=realtime, real=plant, colour=plan.light.rgb)
    else:
        from ..sim.robot import SimRobot

        robot = SimRobot(cmap, side, seed=seed, disturbance=disturbance, layout=layout,
                         realtime=realtime, real=plant)
    start = cmap.line_of(side).start
    kw: dict[str, Any] = dict(profile=profile, start_pose=(start.x_mm, start.y_mm, start.heading_deg),
              time_limit_ms=int(time_limit_s * 1000), monitor=robot.monitor, truth=robot.truth,
              truth_fields=TRUTH_FIELDS)
    if runtime == "c":
        from ..export.sil import CInterpreter, CRuntimeError

        try:
            result = CInterpreter(plan, robot, **kw).run()
        except CRuntimeError as exc:
            raise RunError(str(exc)) from None
    else:
        result = Interpreter(plan, robot, **kw).run()
    for ev in robot.events:  # what the world did: contacts, steps, the seesaw tipping
        result.trace.events.append({"t_ms": ev.t_ms, "type": ev.kind, **ev.data})
    result.trace.events.sort(key=lambda e: e["t_ms"])
    summary = build_summary(result, seed=seed, strategy=plan.name, map_name=cmap.name, side=side,
                            in_garage=robot.in_garage(), disturbances=robot.faults.describe(),
                            extra={"plant": robot.real.name,
                                   **({"robot": robot.params.name} if direct else {}),
                                   **({"layout": robot.layout} if side == "in" else {}),
                                   **sources(loaded, map_override)})
    return DryRun(result, summary, robot, cmap)


def write_run(out: Path, run: DryRun, plots: bool = True) -> list[Path]:
    files = write_outputs(out, run.result, run.summary)
    if plots:
        from .plots import draw_map, signals_png, trajectory_png

        title = f"{run.summary['strategy']}: {run.summary['result']} ({run.summary['reason']})"
        files.append(trajectory_png(out / "trajectory.png", run.result,
                                    lambda ax: draw_map(ax, run.map, run.summary["course"],
                                                                      run.robot.layout), title))
        files.append(signals_png(out / "signals.png", run.result, title))
    return files
