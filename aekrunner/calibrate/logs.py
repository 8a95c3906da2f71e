"""Reading calibration logs: CSV files with a header row, every bad cell reported by file, line
and column, and the run directories that `aek run --out` writes."""

from __future__ import annotations

import csv
import json
import math
import stat
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..dsl.suggest import did_you_mean


class LogError(ValueError):
    """A log that cannot be used; the message names the file, the line and the field."""


def number(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):
        raise ValueError(text)
    return v


MAX_LOG_BYTES = 1024 * 1024 * 1024
"""A log past this (1 GiB) is refused before it is read: hours of 4 ms samples are far less."""


def check_log_file(path: Path) -> None:
    """LogError unless ``path`` is a regular file of a sane size: a device such as /dev/zero or a
    pipe would be read for ever. A missing file is left to the reader, which says so."""
    try:
        info = path.stat()
    except OSError:
        return
    if stat.S_ISDIR(info.st_mode):
        return
    if not stat.S_ISREG(info.st_mode):
        raise LogError(f"{path}: not a regular file (a device or a pipe); expected a CSV log")
    if info.st_size > MAX_LOG_BYTES:
        raise LogError(f"{path}: larger than {MAX_LOG_BYTES // 1024 ** 3} GiB; not a calibration log")


def read_table(path: Path, required: tuple[str, ...], optional: tuple[str, ...] = (),
               parse: dict[str, Callable[[str], object]] | None = None,
               blank_ok: tuple[str, ...] = ()) -> list[dict]:
    """The rows of a CSV file as dicts of parsed values (None for an allowed blank cell).

    ``parse`` maps a column to its parser (a number by default); columns other than the listed
    ones are ignored, so a log may carry more than calibration needs."""
    parse = parse or {}
    check_log_file(path)
    try:
        with path.open(encoding="utf-8-sig", newline="") as fh:
            reader = csv.reader(fh)
            try:
                header = [h.strip() for h in next(reader)]
            except StopIteration:
                raise LogError(f"{path}: the file is empty; expected a header line "
                               f"`{','.join(required)}`") from None
            missing = [c for c in required if c not in header]
            if missing:
                raise LogError(f"{path}:1: the header has no column {', '.join(f'`{c}`' for c in missing)}"
                               f" (it has {', '.join(f'`{h}`' for h in header) or 'nothing'}); "
                               f"expected `{','.join(required)}`")
            index = {c: header.index(c) for c in (*required, *optional) if c in header}
            rows = []
            for cells in reader:
                line = reader.line_num
                if not cells or all(not c.strip() for c in cells):
                    continue
                row: dict[str, object] = {}
                for col, i in index.items():
                    raw = cells[i].strip() if i < len(cells) else ""
                    where = f"{path}:{line}: column {i + 1} (`{col}`)"
                    if raw == "":
                        if col in required and col not in blank_ok:
                            raise LogError(f"{where}: is empty; expected "
                                           f"{_what(parse.get(col, number))}")
                        row[col] = None
                        continue
                    try:
                        row[col] = parse.get(col, number)(raw)
                    except ValueError as exc:
                        detail = str(exc) if isinstance(exc, LogError) else _what(parse.get(col, number))
                        raise LogError(f"{where}: `{raw}` is not valid; expected {detail}") from None
                row["_line"] = line
                rows.append(row)
    except FileNotFoundError:
        raise LogError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise LogError(f"{path}: is a directory, not a CSV file") from None
    except UnicodeDecodeError as exc:
        raise LogError(f"{path}: not valid UTF-8 (byte {exc.start}){_utf16_hint(path)}") from None
    except OSError as exc:
        raise LogError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    except csv.Error as exc:  # a field of over 128 KiB, a NUL byte: not a log
        raise LogError(f"{path}: not a CSV log ({exc})") from None
    if not rows:
        raise LogError(f"{path}: has a header but no data rows")
    return rows


def _utf16_hint(path: Path) -> str:
    try:
        with path.open("rb") as f:
            start = f.read(2)
    except OSError:
        return ""
    return "; it looks like UTF-16: save it as UTF-8" if start in (b"\xff\xfe", b"\xfe\xff") else ""


@dataclass(frozen=True)
class Parser:
    """A cell parser with the words messages use for what it takes."""

    parse: Callable[[str], object]
    expected: str

    def __call__(self, text: str) -> object:
        return self.parse(text)


def _what(parser: Callable[[str], object]) -> str:
    return parser.expected if isinstance(parser, Parser) else "a number"


def choice(*words: str) -> Parser:
    def parse(text: str) -> str:
        if text not in words:
            raise ValueError(text)
        return text

    return Parser(parse, "one of " + ", ".join(f"`{w}`" for w in words))


def _name(value: str) -> str:
    return value


text = Parser(_name, "a name")


def run_dir_files(path: Path) -> tuple[Path, Path, dict]:
    """trace.csv, events.jsonl and the summary of an `aek run --out` directory."""
    trace, events, summary = path / "trace.csv", path / "events.jsonl", path / "summary.json"
    for f in (trace, events, summary):
        if not f.is_file():
            raise LogError(f"{path}: not a run directory of `aek run --out` (no {f.name})")
    try:
        data = json.loads(summary.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise LogError(f"{summary}: cannot be read as JSON ({exc})") from None
    except RecursionError:
        raise LogError(f"{summary}: cannot be read as JSON (it is nested too deeply)") from None
    return trace, events, data


def is_index(cell: object) -> bool:
    return isinstance(cell, str) and cell.lstrip("-").isdigit()


def run_blocks(trace: Path) -> dict[tuple[str, str], set[int]]:
    """The blocks of the run that wrote ``trace``: (section, name) -> the plan indices its rows
    carry in the `block` column, from the `block_start` events of events.jsonl beside it.

    A block's rows are those from its block_start event up to the next one."""
    events = trace.parent / "events.jsonl"
    if not events.is_file():
        raise LogError(f"{trace}: the `block` column holds plan indices, and there is no "
                       f"events.jsonl beside it to name the blocks (give the `aek run --out` "
                       "directory as it was written)")
    starts = [e for e in read_events(events, "block_start")
              if isinstance(e.get("t_ms"), (int, float)) and isinstance(e.get("block"), str)]
    times, index = [], []
    for r in read_table(trace, ("t_ms", "block"), parse={"block": int}):
        times.append(r["t_ms"])
        index.append(r["block"])
    out: dict[tuple[str, str], set[int]] = {}
    k = 0
    for n, ev in enumerate(starts):
        end = starts[n + 1]["t_ms"] if n + 1 < len(starts) else math.inf
        key = (str(ev.get("section", "")), ev["block"])
        out.setdefault(key, set())
        while k < len(times) and times[k] < ev["t_ms"]:
            k += 1
        j = k
        while j < len(times) and times[j] < end:
            if index[j] >= 0:
                out[key].add(index[j])
            j += 1
    return out


def _label(section: str, name: str) -> str:
    return f'{section}."{name}"'


def resolve_block(spec: str, blocks: dict[tuple[str, str], set[int]], where: Path,
                  required: bool = True) -> set[int]:
    """The plan indices of the block ``spec`` names: `NAME`, or `SECTION."NAME"` (or
    `SECTION.NAME`) when the name occurs in more than one section."""
    hits = [k for k in blocks if k[1] == spec]
    if not hits and "." in spec:
        section, _, name = spec.partition(".")
        if len(name) >= 2 and name[0] == name[-1] == '"':
            name = name[1:-1]
        hits = [k for k in blocks if k == (section, name)]
    if len(hits) > 1:
        raise LogError(f"{where}: block `{spec}` is in more than one section of the run; say which: "
                       + ", ".join(f"`{_label(*k)}`" for k in sorted(hits)))
    if not hits:
        if not required:
            return set()
        names = sorted({n for _, n in blocks})
        hint = did_you_mean(spec, names)
        raise LogError(f"{where}: the run has no block `{spec}`" + (f"; {hint}" if hint else "")
                       + " (its blocks: " + (", ".join(f"`{n}`" for n in names) or "none") + ")")
    return blocks[hits[0]]


def block_surfaces(trace: Path, rows: list[dict], surfaces: tuple[str, ...], given: dict[str, str],
                   optional: Callable[[str], bool]) -> tuple[dict[str, str], list[str], list[str]]:
    """Which surface the samples of each block of a trace stood over: (the `block` cell -> its
    surface, the block names looked for, the names of the trace's blocks).

    ``given`` maps a surface to the block named for it (`NAME` or `SECTION."NAME"`); a surface
    not in it is looked for in the block named like it. ``optional(surface)`` says whether the
    trace may lack that block. In a trace written by `aek run` the `block` column is the plan
    index of the block, resolved through the run's `block_start` events (``run_blocks``); a trace
    whose `block` column holds names (a log made by hand) is matched by name."""
    by_block: dict[str, str] = {}
    if all(is_index(r["block"]) for r in rows):
        blocks = run_blocks(trace)
        known = sorted({n for _, n in blocks})
        for s in surfaces:
            spec = given.get(s, s)
            keys = resolve_block(spec, blocks, trace, required=not optional(s))
            for k in keys:
                other = by_block.get(str(k))
                if other is not None and other != s:
                    raise LogError(f"{trace}: block `{spec}` is named for both {other} and {s}; a "
                                   "block stands over one surface")
                by_block[str(k)] = s
    else:
        known = sorted({str(r["block"]) for r in rows})
        for s in surfaces:
            spec = given.get(s, s)
            if spec in by_block and by_block[spec] != s:
                raise LogError(f"{trace}: block `{spec}` is named for both {by_block[spec]} and {s}; "
                               "a block stands over one surface")
            by_block.setdefault(spec, s)
    wanted = [given.get(s, s) for s in surfaces if s in by_block.values()]
    return by_block, wanted, known


def read_events(path: Path, kind: str) -> list[dict]:
    out = []
    check_log_file(path)
    try:
        with path.open(encoding="utf-8") as fh:
            for n, line in enumerate(fh, 1):
                if not line.strip():
                    continue
                try:
                    ev = json.loads(line)
                except json.JSONDecodeError as exc:
                    raise LogError(f"{path}:{n}: not a JSON object ({exc.msg})") from None
                except RecursionError:
                    raise LogError(f"{path}:{n}: not an event (nested too deeply)") from None
                if isinstance(ev, dict) and ev.get("type") == kind:
                    out.append(ev)
    except UnicodeDecodeError as exc:
        raise LogError(f"{path}: not valid UTF-8 (byte {exc.start})") from None
    except OSError as exc:
        raise LogError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    return out
