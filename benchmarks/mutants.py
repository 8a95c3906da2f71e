"""Mutation campaign over the shipped strategies: which realistic edits do `check` and `lint` miss?

Each mutant is one edit a team member could make to courses/out_2010.aek, courses/in_2010.aek
or the robot that both import, courses/robot_2010.aek (its mutants are judged on both courses):
a dropped `finish`, `-> next` or branch, two blocks swapped, a number halved, doubled, negated or
zeroed, a unit mixed up, a drive method changed, an end condition duplicated, an area copied from
the block before, `defaults` moved, a block deleted, a branch sent to another section, a `detect`
window moved, a gain changed. Each mutant is then judged the way a team would meet it:

- diagnosed: `aek check` gives an error or `aek lint` a warning (map rules included);
- harmless: otherwise, and a dry run under `--disturb none`, seed 1, with the strategy's default
  profile (as `aek run FILE --disturb none` runs it) still finishes in the garage;
- SILENT FAILURE: otherwise. The edit broke the lap and nothing said so: either a lint rule is
  missing, or the simulator lets something pass or fail that it should not.

The mutants are generated from the two files' syntax trees, deterministically for a seed: each
operator's candidates are shuffled by the seed and the operators take turns, so the first mutants
of the list already cover most operators (`--limit 10` is a fair sample). Every mutant is a text
distinct from the original and from every other mutant. Mutants of the IN course run the layout
that seed 1 draws, so edits to the routes of the other layouts are judged by check and lint only.

    python benchmarks/mutants.py                  # the first 400 mutants of seed 1
    python benchmarks/mutants.py --limit 0        # every mutant the operators generate
    python benchmarks/mutants.py --limit 10 --seed 7 --json mutants.json -v

It prints the figures (mutants total, diagnosed, harmless, silent failures), a table of the
operators, and a table of the silent failures: each with its mutation and how and where the run
ended, so that a reader can tell a missing lint rule from a simulator question. `--json PATH`
writes the same, and a diff of every silent mutant. Exit status 0 (silent failures are findings of
the campaign, not errors of the script), 1 when an original strategy is not clean and harmless
itself: then no mutant can be judged.
"""

from __future__ import annotations

import argparse
import difflib
import json
import random
import sys
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from itertools import zip_longest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run as a script from a checkout, without an install
    sys.path.insert(0, str(ROOT))

from aekrunner.dsl import ast as A  # noqa: E402 - after the path set-up above
from aekrunner.dsl.diagnostics import Diagnostic  # noqa: E402
from aekrunner.dsl.lint import find_config, lint_loaded  # noqa: E402
from aekrunner.dsl.load import Loaded, load  # noqa: E402
from aekrunner.dsl.rules import MapFacts  # noqa: E402
from aekrunner.run.dryrun import dry_run  # noqa: E402
from aekrunner.run.mapfacts import map_facts  # noqa: E402
from aekrunner.run.robotfacts import robot_facts  # noqa: E402

COURSES = (ROOT / "courses" / "out_2010.aek", ROOT / "courses" / "in_2010.aek")
LIBRARY = ROOT / "courses" / "robot_2010.aek"  # the robot and light that both strategies import
SOURCES = (*COURSES, LIBRARY)
DEFAULT_LIMIT = 400
ROBOT = robot_facts()  # as `aek lint` has it
RUN_SEED = 1  # the shipped runs: `aek run` seeds 1 unless told otherwise
DIAGNOSED, HARMLESS, SILENT = "diagnosed", "harmless", "SILENT FAILURE"

# (start byte, end byte, replacement): spans of the AST are UTF-8 byte offsets
Edit = tuple[int, int, bytes]
Candidate = tuple[str, list[Edit]]  # (what the edit does, the edits)


# ---- the source under mutation ---------------------------------------------------------------


@dataclass
class Source:
    """One original strategy: its path, bytes and syntax tree, and the places the operators use."""

    path: Path
    data: bytes
    strategy: A.Strategy

    @classmethod
    def read(cls, path: Path) -> Source:
        loaded = load(str(path))
        if loaded.strategy is None or not loaded.ok:
            raise SystemExit(f"{path}: the original does not pass `aek check`")
        return cls(path, loaded.text.encode("utf-8") if loaded.text else b"", loaded.strategy)

    @property
    def text(self) -> str:
        return self.data.decode("utf-8")

    def slice(self, node: A.Node | A.Span) -> bytes:
        span = node if isinstance(node, A.Span) else node.span
        return self.data[span.start_byte:span.end_byte]

    def sections(self) -> list[A.Section]:
        return [i for i in self.strategy.items if isinstance(i, A.Section)]

    def blocks(self) -> Iterator[tuple[A.Section, A.Block]]:
        """Every block in file order, with its section: the order a reader sees them in."""
        for sec in self.sections():
            for item in sec.items:
                if isinstance(item, A.Block):
                    yield sec, item

    def conditions(self) -> Iterator[tuple[A.Section, A.Block, A.UntilField, A.Node]]:
        for sec, blk in self.blocks():
            for f in blk.fields:
                if isinstance(f, A.UntilField):
                    for cond in f.conditions:
                        yield sec, blk, f, cond

    def where(self, byte: int) -> str:
        """`section."block"` (or the top-level item) around a byte, to name a mutation's place."""
        for sec in self.sections():
            if sec.span.start_byte <= byte < sec.span.end_byte:
                for item in sec.items:
                    if item.span.start_byte <= byte < item.span.end_byte and hasattr(item, "name"):
                        return f'{sec.name}."{item.name}"'
                return sec.name
        for top in self.strategy.items:
            if top.span.start_byte <= byte < top.span.end_byte:
                return top.kind + (f" {top.name}" if hasattr(top, "name") else "")
        return "top level"

    def line_of(self, byte: int) -> int:
        return self.data.count(b"\n", 0, byte) + 1


def show(raw: bytes, width: int = 48) -> str:
    """A snippet on one line, short enough for a table cell."""
    text = " ".join(raw.decode("utf-8").split())
    return text if len(text) <= width else text[: width - 1] + "…"


def whole_lines(data: bytes, start: int, end: int) -> tuple[int, int]:
    """Widens a span to its whole lines when it stands alone on them (a comment after it goes
    too), so that deleting or moving it leaves no blank line or stray indentation behind."""
    line_start = data.rfind(b"\n", 0, start) + 1
    line_end = data.find(b"\n", end)
    line_end = len(data) if line_end < 0 else line_end
    before, after = data[line_start:start], data[end:line_end].strip()
    if before.strip() or (after and not after.startswith(b"#")):
        return start, end
    return line_start, min(line_end + 1, len(data))


def indent_of(data: bytes, start: int) -> bytes:
    line_start = data.rfind(b"\n", 0, start) + 1
    return data[line_start:start]


def apply(data: bytes, edits: list[Edit]) -> bytes:
    """The text with the edits made; they must not overlap (the operators build them so)."""
    out, pos = [], 0
    for start, end, new in sorted(edits, key=lambda e: (e[0], e[1])):
        assert start >= pos, "overlapping edits"
        out += [data[pos:start], new]
        pos = end
    out.append(data[pos:])
    return b"".join(out)


def delete(src: Source, node: A.Node | A.Span) -> Edit:
    span = node if isinstance(node, A.Span) else node.span
    start, end = whole_lines(src.data, span.start_byte, span.end_byte)
    return start, end, b""


def replace(node: A.Node | A.Span, new: str) -> Edit:
    span = node if isinstance(node, A.Span) else node.span
    return span.start_byte, span.end_byte, new.encode("utf-8")


def changed(src: Source, node: A.Node, new: str) -> Candidate:
    """A one-span replacement, described by where it is and what it was and becomes."""
    what = f"{src.where(node.span.start_byte)}: `{show(src.slice(node))}` -> `{show(new.encode())}`"
    return what, [replace(node, new)]


# ---- numbers ---------------------------------------------------------------------------------


def fmt_number(value: float, like: str) -> str:
    """A number written the way the one it replaces was: no decimals unless it had some."""
    value = 0.0 if value == 0 else value  # no "-0"
    if value.is_integer() and "." not in like:
        return str(int(value))
    text = f"{value:.6f}".rstrip("0")
    return text + "0" if text.endswith(".") else text


FACTORS: tuple[tuple[str, Callable[[float], float]], ...] = (
    ("x0.5", lambda v: v * 0.5), ("x2", lambda v: v * 2.0), ("negated", lambda v: -v),
    ("0", lambda v: 0.0))


def scaled(src: Source, num: A.Number) -> Iterator[Candidate]:
    """The number ×0.5, ×2, negated and zeroed, each only when it changes the value."""
    unit = f" {num.unit}" if num.unit else ""
    for label, fn in FACTORS:
        value = fn(num.value)
        if value != num.value:
            what, edits = changed(src, num, fmt_number(value, num.text) + unit)
            yield f"{what} ({label})", edits


def numbers_with_context(node: A.Node, above: tuple[type, ...] = ()) -> Iterator[tuple[A.Number, tuple]]:
    """Every number literal below a node, with the types of the nodes around it (its role)."""
    if isinstance(node, A.Number):
        yield node, above
        return
    for name in type(node).model_fields:
        value = getattr(node, name)
        for child in value if isinstance(value, tuple) else (value,):
            if isinstance(child, A.Node):
                yield from numbers_with_context(child, (*above, type(node)))


def speed_consts(src: Source) -> set[str]:
    """The constants that blocks use as their speed: their numbers are speeds too."""
    fields = [n for n in src.strategy.walk() if isinstance(n, A.SpeedField)]
    return {f.value.name for f in fields if isinstance(f.value, A.Ref)}


def number_role(num: A.Number, above: tuple, const: str | None, speeds: set[str]) -> str | None:
    """Which number pool a literal joins; None for gains and detect windows, which have their own
    operators."""
    if A.GainsField in above or A.DetectField in above:
        return None
    if A.SpeedField in above or (const in speeds and num.unit is None):
        return "speed"
    if num.unit in ("mm", "cm", "m"):
        return "length"
    if num.unit in ("deg", "rad"):
        return "angle"
    if num.unit in ("ms", "s"):
        return "time"
    return "plain"  # PWM offsets, light levels, sample counts, targets, profile values


def numbers(src: Source) -> Iterator[tuple[str, A.Number]]:
    speeds = speed_consts(src)
    for item in src.strategy.items:
        const = item.name if isinstance(item, A.Const) else None
        for num, above in numbers_with_context(item):
            role = number_role(num, above, const, speeds)
            if role is not None:
                yield role, num


def number_operator(role: str) -> Callable[[Source], Iterator[Candidate]]:
    def operator(src: Source) -> Iterator[Candidate]:
        for r, num in numbers(src):
            if r == role:
                yield from scaled(src, num)

    operator.__doc__ = f"Numbers of the {role} pool ×0.5, ×2, negated, zeroed."
    return operator


UNIT_SWAPS = {"mm": "cm", "cm": "mm", "deg": "rad", "rad": "deg", "ms": "s", "s": "ms"}


def op_unit(src: Source) -> Iterator[Candidate]:
    """A unit mixed up, the number kept: `250 mm` written `250 cm`, `3 s` written `3 ms`."""
    for _, num in numbers(src):
        if num.unit in UNIT_SWAPS:
            yield changed(src, num, f"{num.text} {UNIT_SWAPS[num.unit]}")


# ---- control flow: finish, next, branches, conditions, blocks -------------------------------


def drop_branch(src: Source, cond: A.Node, branch: A.Node) -> Candidate:
    """The condition without its `-> target`: it then ends the block into the next one."""
    arrow = src.data.rfind(b"->", cond.span.start_byte, branch.span.start_byte)
    while src.data[arrow - 1:arrow] in (b" ", b"\t"):
        arrow -= 1
    what = f"{src.where(cond.span.start_byte)}: `{show(src.slice(cond))}` lost its branch"
    return what, [(arrow, branch.span.end_byte, b"")]


def branches(src: Source) -> Iterator[tuple[A.Node, A.Node]]:
    """(condition, target) of every end condition that branches."""
    for _, _, _, cond in src.conditions():
        target = getattr(cond, "branch", None)
        if target is not None:
            yield cond, target


def deleted(src: Source, node: A.Node, label: str) -> Candidate:
    what = f"{src.where(node.span.start_byte)}: {label} `{show(src.slice(node))}` deleted"
    return what, [delete(src, node)]


def op_drop_finish(src: Source) -> Iterator[Candidate]:
    """A `finish` item or a `-> finish` branch dropped: the lap never ends where it should."""
    for node in src.strategy.walk():
        if isinstance(node, A.FinishStmt):
            yield deleted(src, node, "item")
    for cond, target in branches(src):
        if isinstance(target, A.FinishTarget):
            yield drop_branch(src, cond, target)


def op_drop_next(src: Source) -> Iterator[Candidate]:
    """A `next` item or a `-> next` branch dropped."""
    for node in src.strategy.walk():
        if isinstance(node, A.NextStmt):
            yield deleted(src, node, "item")
    for cond, target in branches(src):
        if isinstance(target, A.NextTarget):
            yield drop_branch(src, cond, target)


def decision_lines(src: Source) -> Iterator[Candidate]:
    """A `when` case or the `otherwise` line of a decision deleted."""
    for node in src.strategy.walk():
        if isinstance(node, A.Case):
            yield deleted(src, node, "case")
        elif isinstance(node, A.Decision) and node.otherwise is not None:
            start = src.data.rfind(b"otherwise", node.span.start_byte, node.otherwise.span.start_byte)
            span = A.Span(node.span.file, 0, 0, 0, 0, start, node.otherwise.span.end_byte)
            yield f'{src.where(start)}: `otherwise` deleted', [delete(src, span)]


def op_drop_branch(src: Source) -> Iterator[Candidate]:
    """Any other branch dropped: an abort, a recovery, a jump to a section or block."""
    for cond, target in branches(src):
        if not isinstance(target, A.FinishTarget | A.NextTarget):
            yield drop_branch(src, cond, target)
    yield from decision_lines(src)


def op_drop_condition(src: Source) -> Iterator[Candidate]:
    """One end condition deleted; the whole `until` when it was the only one."""
    for _, _, until, cond in src.conditions():
        node = cond if len(until.conditions) > 1 else until
        yield deleted(src, node, "end condition" if node is cond else "until")


def op_duplicate_condition(src: Source) -> Iterator[Candidate]:
    """An end condition pasted twice into its `until` (written on its own line)."""
    for _, _, until, cond in src.conditions():
        start, end = whole_lines(src.data, cond.span.start_byte, cond.span.end_byte)
        if len(until.conditions) > 1 and (start, end) != (cond.span.start_byte, cond.span.end_byte):
            what = f"{src.where(start)}: `{show(src.slice(cond))}` duplicated"
            line = indent_of(src.data, cond.span.start_byte) + src.slice(cond) + b"\n"
            yield what, [(end, end, line)]


def op_delete_block(src: Source) -> Iterator[Candidate]:
    """A block (or decision) deleted from its section."""
    for sec in src.sections():
        for item in sec.items:
            if isinstance(item, A.Block | A.Decision):
                yield deleted(src, item, item.kind)


def op_swap_blocks(src: Source) -> Iterator[Candidate]:
    """Two neighbouring blocks of a section written in the wrong order."""
    for sec in src.sections():
        for a, b in zip(sec.items, sec.items[1:]):
            if isinstance(a, A.Block) and isinstance(b, A.Block):
                what = f'{sec.name}: blocks "{a.name}" and "{b.name}" swapped'
                yield what, [replace(a, src.slice(b).decode()), replace(b, src.slice(a).decode())]


def targets(src: Source) -> Iterator[A.Node]:
    """Every branch target: of end conditions, of decision cases, of `otherwise`."""
    for node in src.strategy.walk():
        target = node.otherwise if isinstance(node, A.Decision) else getattr(node, "branch", None)
        if isinstance(target, A.Node):
            yield target


def op_retarget(src: Source) -> Iterator[Candidate]:
    """A branch sent to another section (a copy-paste from elsewhere, a section renamed)."""
    names = [s.name for s in src.sections()]
    for target in targets(src):
        current = target.section if isinstance(target, A.SectionTarget) else None
        for name in names:
            if name != current:
                yield changed(src, target, name)


# ---- drive methods, areas, defaults, detect windows, gains ----------------------------------


def op_method(src: Source) -> Iterator[Candidate]:
    """A drive method changed: the other edge or direction, `to` for `by`, navigate -> straight."""
    for _, blk in src.blocks():
        m, text = blk.method, src.slice(blk.method).decode()
        if isinstance(m, A.TraceMethod | A.ScanMethod):
            word = m.edge if isinstance(m, A.TraceMethod) else m.direction
            yield changed(src, m, text.replace(word, "right" if word == "left" else "left", 1))
        elif isinstance(m, A.NavigateMethod):
            yield changed(src, m, "straight")
        elif isinstance(m, A.TurnMethod):
            yield changed(src, m, text.replace(m.mode, "by" if m.mode == "to" else "to", 1))


def op_area_from_previous(src: Source) -> Iterator[Candidate]:
    """An `area` end condition given the area of the nearest earlier block that has one: the
    block was copied and its area not updated."""
    previous: bytes | None = None
    for _, blk in src.blocks():
        areas = [c for f in blk.fields if isinstance(f, A.UntilField)
                 for c in f.conditions if isinstance(c, A.AreaCond)]
        for cond in areas:
            if previous is not None and previous != src.slice(cond.area):
                yield changed(src, cond.area, previous.decode())
        if areas:
            previous = src.slice(areas[-1].area)


def moved(src: Source, d: A.Defaults, at: int, indent: bytes, label: str) -> Candidate:
    start, end = whole_lines(src.data, d.span.start_byte, d.span.end_byte)
    lines = src.data[start:end].rstrip(b"\n").split(b"\n")
    base = indent_of(src.data, d.span.start_byte)
    text = b"".join(indent + line.removeprefix(base) + b"\n" for line in lines)
    return f"{src.where(d.span.start_byte)}: `defaults` moved {label}", [(start, end, b""), (at, at, text)]


def op_move_defaults(src: Source) -> Iterator[Candidate]:
    """`defaults` moved later in the file: after a section, to the end, or into a section, where
    it applies to that section only."""
    for d in (n for n in src.strategy.walk() if isinstance(n, A.Defaults)):
        for sec in src.sections():
            if sec.span.start_byte > d.span.end_byte:
                top = src.data.find(b"\n", sec.span.start_byte) + 1
                yield moved(src, d, top, indent_of(src.data, sec.span.start_byte) + b"  ",
                            f"into the top of section {sec.name}")
                after = whole_lines(src.data, sec.span.end_byte - 1, sec.span.end_byte)[1]
                yield moved(src, d, after, b"", f"after section {sec.name}")


def op_detect(src: Source) -> Iterator[Candidate]:
    """A `detect` window moved by 30 degrees, its ends swapped, or its name swapped with the
    other window's."""
    for _, blk in src.blocks():
        windows = [f for f in blk.fields if isinstance(f, A.DetectField)]
        for w in windows:
            if not (isinstance(w.start, A.Number) and isinstance(w.end, A.Number)):
                continue
            a, b = w.start.value, w.end.value
            for shift in (30.0, -30.0):
                yield changed(src, w, f"detect {w.name} from {fmt_number(a + shift, w.start.text)} deg "
                                      f"to {fmt_number(b + shift, w.end.text)} deg")
            yield changed(src, w, f"detect {w.name} from {w.end.text} deg to {w.start.text} deg")
            for other in windows:
                if other.name != w.name:
                    yield changed(src, w, src.slice(w).decode().replace(w.name, other.name, 1))


def gain_changes(g: A.GainsField) -> Iterator[tuple[str, A.Number, float]]:
    """(label, gain, new value) for each change of a gain line that a tuning session makes."""
    for label, num in (("P", g.p), ("D", g.d), ("I", g.i)):
        if isinstance(num, A.Number):
            for factor, fn in FACTORS[:2]:
                yield f"{label} {factor}", num, fn(num.value)
            if label != "P" and num.value != 0:
                yield f"{label} 0", num, 0.0


def op_gains(src: Source) -> Iterator[Candidate]:
    """A PD/PID gain halved, doubled or zeroed, P and D swapped, or the profile's balancer preset
    changed."""
    for g in (n for n in src.strategy.walk() if isinstance(n, A.GainsField)):
        for label, num, value in gain_changes(g):
            what, edits = changed(src, num, fmt_number(value, num.text))
            yield f"{what} ({label})", edits
        if isinstance(g.p, A.Number) and isinstance(g.d, A.Number) and g.p.text != g.d.text:
            what = f"{src.where(g.span.start_byte)}: `{show(src.slice(g))}` P and D swapped"
            yield what, [replace(g.p, g.d.text), replace(g.d, g.p.text)]
    for f in (n for n in src.strategy.walk() if isinstance(n, A.ProfileField) and n.key == "gains"):
        for preset in ("nxt", "rcx"):
            if preset not in src.slice(f).decode():
                yield changed(src, f, f"gains {preset}")


OPERATORS: dict[str, Callable[[Source], Iterator[Candidate]]] = {
    "drop-finish": op_drop_finish,
    "drop-next": op_drop_next,
    "drop-branch": op_drop_branch,
    "drop-condition": op_drop_condition,
    "duplicate-condition": op_duplicate_condition,
    "delete-block": op_delete_block,
    "swap-blocks": op_swap_blocks,
    "retarget": op_retarget,
    **{f"number-{role}": number_operator(role) for role in ("speed", "length", "angle", "time", "plain")},
    "unit": op_unit,
    "method": op_method,
    "area-from-previous": op_area_from_previous,
    "move-defaults": op_move_defaults,
    "detect": op_detect,
    "gains": op_gains,
}


# ---- generation ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Mutant:
    id: str
    file: str  # the original's path, relative to the checkout
    operator: str
    description: str
    line: int  # the first line the edit touches
    text: str = field(repr=False)


def pools(src: Source, seed: int) -> dict[str, list[Candidate]]:
    """Each operator's candidates on one file, shuffled by the seed (a pool per operator, so that
    the operators with thousands of candidates do not crowd out the others)."""
    out = {}
    for name, operator in OPERATORS.items():
        found = list(operator(src))
        random.Random(f"{seed}/{src.path.name}/{name}").shuffle(found)
        if found:
            out[name] = found
    return out


Queue = tuple[str, list[tuple[Source, Candidate]]]  # an operator and its candidates, all files


def operator_queues(sources: list[Source], seed: int) -> list[Queue]:
    """One queue per operator, its files' candidates taking turns, the queues shuffled by the
    seed: so that the operators take turns however many files there are."""
    by_operator: dict[str, list[list[tuple[Source, Candidate]]]] = {}
    for src in sources:
        for name, found in pools(src, seed).items():
            by_operator.setdefault(name, []).append([(src, c) for c in found])
    queues = [(name, [pair for row in zip_longest(*lists) for pair in row if pair is not None])
              for name, lists in by_operator.items()]
    random.Random(seed).shuffle(queues)
    return queues


def interleave(queues: list[Queue]) -> Iterator[tuple[Source, str, Candidate]]:
    """Round robin over the operators: the n-th mutant of each before the (n+1)-th of any."""
    depth = 0
    while any(depth < len(q) for _, q in queues):
        for name, q in queues:
            if depth < len(q):
                src, candidate = q[depth]
                yield src, name, candidate
        depth += 1


def generate(seed: int = 1, limit: int = DEFAULT_LIMIT, paths: tuple[Path, ...] = SOURCES) -> list[Mutant]:
    """The campaign's mutants, the same list for the same seed; `limit` 0 keeps them all."""
    sources = [Source.read(p) for p in paths]
    queues = operator_queues(sources, seed)
    seen = {src.data for src in sources}
    out: list[Mutant] = []
    for src, name, (what, edits) in interleave(queues):
        data = apply(src.data, edits)
        if data in seen:  # the same text as the original or an earlier mutant
            continue
        seen.add(data)
        out.append(Mutant(f"M{len(out) + 1:04d}", relative(src.path), name, what,
                          src.line_of(min(e[0] for e in edits)), data.decode("utf-8")))
        if limit and len(out) >= limit:
            break
    return out


def relative(path: Path) -> str:
    try:
        return path.resolve().relative_to(ROOT).as_posix()
    except ValueError:
        return str(path)


# ---- judging ---------------------------------------------------------------------------------


@dataclass
class Outcome:
    mutant: Mutant
    verdict: str
    codes: list[str] = field(default_factory=list)  # the diagnostics' codes, when diagnosed
    run: dict | None = None  # how the dry run ended, when there was one


def findings(loaded: Loaded, facts: MapFacts | None) -> list[Diagnostic]:
    """What `aek check` and `aek lint` report, with the same configuration lookup as the CLI."""
    config = find_config(Path(loaded.path))
    return [d for d in lint_loaded(loaded, facts, config, ROBOT) if d.severity in ("error", "warning")]


def run_facts(loaded: Loaded) -> dict:
    """How a dry run under `--disturb none` ended and where: the verdict, the block that ran
    last and what ended it, the robot's true position and the simulated time."""
    run = dry_run(loaded, seed=RUN_SEED, disturbance="none")
    s, last = run.summary, (run.summary["blocks"] or [{}])[-1]
    return {"result": s["result"], "reason": s["reason"], "in_garage": s["in_garage"],
            "block": f'{last.get("section", "-")}."{last.get("name", "-")}"', "fired": last.get("fired"),
            "x_mm": round(run.robot.plant.x_mm), "y_mm": round(run.robot.plant.y_mm),
            "t_s": s["sim_time_s"], "sections": s["sections_reached"]}


def finished(run: dict) -> bool:
    return run["result"] == "finished" and run["in_garage"] is True


def runs_of(file: str) -> list[str]:
    """The strategies that a mutant of ``file`` is judged by: itself, or for the library, both
    strategies that import it (an edit of the shared robot must hold on both courses)."""
    return [relative(p) for p in COURSES] if file == relative(LIBRARY) else [file]


def mutant_loaded(mutant: Mutant, strategy: str) -> Loaded:
    if strategy == mutant.file:
        return load(str(ROOT / strategy), text=mutant.text)
    return load(str(ROOT / strategy), files={str(ROOT / mutant.file): mutant.text})


def judge(mutant: Mutant, facts: dict[str, MapFacts | None]) -> Outcome:
    """diagnosed, harmless or silent failure. An exception in check, lint or the run is a silent
    failure too (nothing told the team), with the exception as its result. A library's mutant is
    diagnosed when check or lint of either strategy says so, harmless when both still park."""
    run: dict = {}
    try:
        loaded = [mutant_loaded(mutant, s) for s in runs_of(mutant.file)]
        diags = [d for one in loaded for d in findings(one, facts[one.path])]
        if diags:
            return Outcome(mutant, DIAGNOSED, sorted({d.code for d in diags}))
        for one in loaded:
            run = run_facts(one)
            if not finished(run):
                break
    except Exception as exc:  # a crash is the most interesting silent failure of all
        run = {"result": "exception", "reason": f"{type(exc).__name__}: {exc}", "in_garage": False,
               "block": "-", "fired": None, "x_mm": None, "y_mm": None, "t_s": None, "sections": []}
    return Outcome(mutant, HARMLESS if finished(run) else SILENT, run=run)


def map_facts_of(path: Path) -> MapFacts | None:
    """The map facts lint uses, computed once per original: no operator edits the `course` line,
    so every mutant of a file has its original's map."""
    loaded = load(str(path))
    assert loaded.strategy is not None
    return map_facts(loaded.strategy, str(path))[0]


def check_baseline(path: Path, facts: MapFacts | None) -> str | None:
    """Why the original itself cannot serve as the reference (findings, or no lap), or None."""
    loaded = load(str(path))
    diags = findings(loaded, facts)
    if diags:
        return f"{relative(path)}: the original has findings: " + ", ".join(sorted({d.code for d in diags}))
    run = run_facts(loaded)
    if not finished(run):
        return f"{relative(path)}: the original does not finish in the garage ({run['result']})"
    return None


def campaign(mutants: list[Mutant], verbose: bool = False) -> list[Outcome]:
    files = sorted({s for m in mutants for s in runs_of(m.file)})
    facts_of = {str(ROOT / f): map_facts_of(ROOT / f) for f in files}
    out = []
    for m in mutants:
        outcome = judge(m, facts_of)
        if verbose:
            print(f"{m.id} {outcome.verdict:<14} {m.operator:<20} {m.description}", file=sys.stderr)
        out.append(outcome)
    return out


# ---- report ----------------------------------------------------------------------------------


def figures(outcomes: list[Outcome]) -> dict[str, int]:
    count = {v: sum(o.verdict == v for o in outcomes) for v in (DIAGNOSED, HARMLESS, SILENT)}
    return {"total": len(outcomes), "diagnosed": count[DIAGNOSED], "harmless": count[HARMLESS],
            "silent": count[SILENT]}


def per_operator(outcomes: list[Outcome]) -> list[str]:
    lines = ["| operator | mutants | diagnosed | harmless | silent |", "|---|---:|---:|---:|---:|"]
    for name in OPERATORS:
        mine = [o for o in outcomes if o.mutant.operator == name]
        if mine:
            f = figures(mine)
            lines.append(f"| {name} | {f['total']} | {f['diagnosed']} | {f['harmless']} | {f['silent']} |")
    return lines


def ended(run: dict) -> str:
    where = f" at ({run['x_mm']}, {run['y_mm']})" if run.get("x_mm") is not None else ""
    when = f", t {run['t_s']} s" if run.get("t_s") is not None else ""
    fired = f", ended by `{run['fired']}`" if run.get("fired") else ""
    garage = "" if run["result"] != "finished" else (" in the garage" if run["in_garage"] else
                                                     " outside the garage")
    return f"{run['result']}{garage} ({run['reason']}) in {run['block']}{fired}{where}{when}"


def silent_table(outcomes: list[Outcome]) -> list[str]:
    lines = ["| id | file:line | operator | mutation | how the run ended |", "|---|---|---|---|---|"]
    for o in outcomes:
        if o.verdict == SILENT and o.run is not None:
            m = o.mutant
            lines.append(f"| {m.id} | {Path(m.file).name}:{m.line} | {m.operator} | {m.description} | "
                         f"{ended(o.run)} |")
    return lines


def render(outcomes: list[Outcome], seed: int) -> str:
    f = figures(outcomes)
    head = [f"mutation campaign, seed {seed}, runs --disturb none seed {RUN_SEED}",
            f"mutants total:    {f['total']}", f"diagnosed:        {f['diagnosed']}",
            f"harmless:         {f['harmless']}", f"silent failures:  {f['silent']}", ""]
    tail = ["", "silent failures:", *silent_table(outcomes)] if f["silent"] else []
    return "\n".join(head + per_operator(outcomes) + tail)


def diff(m: Mutant) -> str:
    original = (ROOT / m.file).read_text(encoding="utf-8").splitlines(keepends=True)
    return "".join(difflib.unified_diff(original, m.text.splitlines(keepends=True), m.file, m.id, n=2))


def as_json(outcomes: list[Outcome], seed: int) -> dict:
    rows = []
    for o in outcomes:
        row = {k: v for k, v in asdict(o.mutant).items() if k != "text"}
        row.update(verdict=o.verdict, codes=o.codes, run=o.run)
        if o.verdict == SILENT:
            row["diff"] = diff(o.mutant)
        rows.append(row)
    return {"seed": seed, "run_seed": RUN_SEED, "disturbance": "none", "figures": figures(outcomes),
            "mutants": rows}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    ap.add_argument("--limit", type=int, default=DEFAULT_LIMIT,
                    help=f"how many mutants (default {DEFAULT_LIMIT}; 0: all)")
    ap.add_argument("--seed", type=int, default=1, help="the seed of the mutant list (default 1)")
    ap.add_argument("--json", metavar="PATH", help="also write every mutant's verdict as JSON")
    ap.add_argument("-v", "--verbose", action="store_true", help="one line per mutant on stderr")
    args = ap.parse_args(argv)
    for path in COURSES:
        problem = check_baseline(path, map_facts_of(path))
        if problem:
            print(f"mutants: {problem}", file=sys.stderr)
            return 1
    outcomes = campaign(generate(args.seed, args.limit), args.verbose)
    print(render(outcomes, args.seed))
    if args.json:
        Path(args.json).write_text(json.dumps(as_json(outcomes, args.seed), ensure_ascii=False, indent=1)
                                   + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
