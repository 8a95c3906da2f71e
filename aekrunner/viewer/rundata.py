"""A run directory (`aek run --out DIR`) read back: the trace, the block visits and the summary."""

from __future__ import annotations

import bisect
import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from .. import plan as P
from ..fsutil import NotRegularFile, read_regular

COLUMNS = {"t": "t_ms", "block": "block", "tx": "true_x", "ty": "true_y", "th": "true_heading",
           "x": "x", "y": "y", "h": "heading", "v": "speed_mm_s", "pitch": "pitch_deg"}


class RunDirError(Exception):
    """A run directory that lacks a file or holds one that cannot be read."""


@dataclass
class Visit:
    """One stretch of time in one block: a block that runs twice has two visits."""

    block: int          # index in the plan's items, -1 when the strategy no longer has it
    name: str
    section: str
    t0: int             # ms
    t1: int
    fired: str
    i0: int = 0         # first and last trace rows of the visit
    i1: int = 0


@dataclass
class Run:
    directory: Path
    summary: dict
    events: list[dict]
    samples: dict[str, list]
    visits: list[Visit] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    @property
    def has_truth(self) -> bool:
        return bool(self.samples.get("tx"))


def _float(text: str) -> float | None:
    if text == "":
        return None
    v = float(text)
    return v if math.isfinite(v) else None


_TEXT = (str, type(None))
_NUMBER = (int, float, type(None))
SUMMARY_TYPES: dict[str, tuple[type, ...]] = {
    "strategy_file": _TEXT, "strategy_sha256": _TEXT, "imports_sha256": _TEXT,
    "map_file": _TEXT, "map_sha256": _TEXT,
    "map": _TEXT, "course": _TEXT, "layout": _TEXT, "result": _TEXT, "reason": _TEXT,
    "profile": _TEXT, "seed": (int, type(None)), "lap_time_s": _NUMBER, "sim_time_s": _NUMBER,
    "max_localisation_error_mm": _NUMBER, "final_localisation_error_mm": _NUMBER,
    "disturbances": (dict, type(None)), "corrections": (list,),
}
"""The keys of summary.json that the page reads, and the JSON types each may have: a run
directory may come from anywhere, and a wrong type must be a clear error, not a crash."""


def _json_type(value: object) -> str:
    return {dict: "an object", list: "an array", str: "a string", bool: "true or false",
            int: "a number", float: "a number", type(None): "null"}.get(type(value), type(value).__name__)


def _check_shape(directory: Path, summary: object, events: list, rows: list[list[str]]) -> None:
    if not isinstance(summary, dict):
        raise RunDirError(f"{directory}/summary.json: not a JSON object (found {_json_type(summary)})")
    for key, types in SUMMARY_TYPES.items():
        value = summary.get(key)
        if key in summary and (not isinstance(value, types) or isinstance(value, bool)):
            raise RunDirError(f"{directory}/summary.json: `{key}` has the wrong type "
                              f"({_json_type(value)})")
    for item in summary.get("corrections", []):
        if not isinstance(item, dict) or not isinstance(item.get("name", ""), str) or not \
                isinstance(item.get("t_s", 0.0), (int, float)):
            raise RunDirError(f"{directory}/summary.json: `corrections` holds a malformed entry")
    for line, ev in enumerate(events, 1):
        if not isinstance(ev, dict):
            raise RunDirError(f"{directory}/events.jsonl:{line}: not a JSON object")
    if not rows:
        raise RunDirError(f"{directory}/trace.csv: a header but no rows")


MAX_RUN_FILE_BYTES = 1024 ** 3
"""A run file past this (1 GiB) is not one: an hour's trace is about 100 MB."""


def _text(path: Path) -> str:
    """A run file's text; a device or a pipe in its place is refused before it is read."""
    data = read_regular(path, MAX_RUN_FILE_BYTES)
    if len(data) > MAX_RUN_FILE_BYTES:
        raise ValueError(f"{path.name} is larger than 1 GiB")
    return data.decode("utf-8")


def read_run(directory: Path) -> Run:
    try:
        summary = json.loads(_text(directory / "summary.json"))
        events = [json.loads(line) for line in _text(directory / "events.jsonl").splitlines()
                  if line.strip()]
        reader = csv.reader(io.StringIO(_text(directory / "trace.csv"), newline=""))
        header = next(reader)
        rows = list(reader)
    except NotRegularFile as exc:
        raise RunDirError(f"{exc}, not a file of a run") from None
    except FileNotFoundError as exc:
        raise RunDirError(f"{directory}: not a run directory: {Path(exc.filename).name} is missing "
                          "(write one with `aek run STRATEGY --out DIR`)") from None
    except (OSError, ValueError, StopIteration) as exc:
        raise RunDirError(f"{directory}: cannot read the run: {exc or 'trace.csv is empty'}") from None
    except RecursionError:
        raise RunDirError(f"{directory}: cannot read the run: its JSON is nested too deeply") from None
    _check_shape(directory, summary, events, rows)
    index = {name: k for k, name in enumerate(header)}
    samples: dict[str, list] = {}
    for key, col in COLUMNS.items():
        if col not in index:
            if key in ("t", "block", "x", "y", "h"):
                raise RunDirError(f"{directory}/trace.csv has no `{col}` column")
            continue
        k = index[col]
        try:
            values = [_float(r[k]) for r in rows]
        except (ValueError, IndexError) as exc:
            raise RunDirError(f"{directory}/trace.csv: a bad row ({exc})") from None
        if key in ("t", "block"):
            values = [int(v) if v is not None else -1 for v in values]
        samples[key] = values
    return Run(directory, summary, events, samples)


def bind_visits(run: Run, plan: P.Plan) -> None:
    """Pairs block_start and block_end events into visits, with their plan index and trace rows."""
    where: dict[tuple[str | None, str | None], int] = {
        (i.section, i.name): i.index for i in plan.items if isinstance(i, P.Block)}
    t = run.samples["t"]
    run.visits = []
    open_: dict | None = None
    for ev in run.events:
        if ev.get("type") == "block_start":
            open_ = ev
        elif ev.get("type") == "block_end" and open_ is not None:
            key = (open_.get("section"), open_.get("block"))
            run.visits.append(Visit(where.get(key, -1), str(key[1]), str(key[0]), int(open_["t_ms"]),
                                    int(ev["t_ms"]), str(ev.get("fired", ""))))
            open_ = None
    missing = sorted({f"{v.section}.{v.name}" for v in run.visits if v.block < 0})
    if missing:
        run.warnings.append("the strategy has no block " + ", ".join(missing) +
                            ": it changed since the run")
    last = max(0, len(t) - 1)
    for v in run.visits:  # the row after the end too, so that consecutive visits join up
        v.i0 = min(last, bisect.bisect_left(t, v.t0))
        v.i1 = max(v.i0, min(last, bisect.bisect_right(t, v.t1)))
