"""Which block fields are in force where: the one scoping rule of ``defaults``.

Why: the validator, the compiler and the lint rules all need a block's fields after defaults, and
each used to work the rule out for itself. A ``defaults`` statement applies to every later block of
its scope: at the top level, to every block of every later section; in a section, to its later
blocks. A block's own field wins over a default, a section's default over a top-level one, and a
default applies to a block only when the block's method takes that field.

An ``until`` in ``defaults`` is a shared guard, and guards add up rather than replace: a block's
conditions are its own, then its section's shared guard's, then the strategy's (``conditions``),
tested in that order, so the block's own win a tie. A ``time`` or ``distance`` that branches away
(a guard: to ``abort``, a section, a block) replaces a shared one of the same kind further out: a
block, or a section, that needs longer says so. Every other shared condition always applies.
"""

from __future__ import annotations

from collections.abc import Iterator

from . import ast as A
from .kinds import METHODS, method_syntax

DEFAULTABLE = frozenset({"speed", "gains", "target", "pwm_offset", "tolerance", "range", "until"})
REPLACED_BY_OWN = frozenset({"time", "distance"})
"""The kinds of guard that a nearer one replaces in a shared guard further out."""
OUTER_GUARD = "until.strategy"
"""The key, among the defaults in force, of the strategy's shared guard under a section's own."""
REPEATABLE = frozenset({"detect"})
METHOD_FIELDS: dict[str, frozenset[str]] = {k: frozenset(method_syntax(k).fields) for k in METHODS}


def scoped(strategy: A.Strategy) -> Iterator[tuple[A.Section | None, A.Node, dict[str, A.Node]]]:
    """Every item, top-level and in sections, in source order, with the defaults in force there
    (field kind -> field). Each item gets its own dict."""
    top: dict[str, A.Node] = {}
    for item in strategy.items:
        if isinstance(item, A.Section):
            local = dict(top)
            for sub in item.items:
                yield item, sub, dict(local)
                if isinstance(sub, A.Defaults):
                    _take(local, sub, section=True)
        else:
            yield None, item, dict(top)
            if isinstance(item, A.Defaults):
                _take(top, item)


def _take(into: dict[str, A.Node], d: A.Defaults, section: bool = False) -> None:
    fields: dict[str, A.Node] = {f.kind: f for f in d.fields if f.kind in DEFAULTABLE}
    if section and "until" in fields and "until" in into and OUTER_GUARD not in into:
        into[OUTER_GUARD] = into["until"]  # the strategy's guard holds on under the section's
    into.update(fields)


def blocks(strategy: A.Strategy) -> Iterator[tuple[A.Section, A.Block, dict[str, A.Node]]]:
    """Every block with the defaults in force where it is written."""
    for sec, item, defaults in scoped(strategy):
        if isinstance(item, A.Block) and sec is not None:
            yield sec, item, defaults


def effective(block: A.Block, defaults: dict[str, A.Node]) -> dict[str, A.Node]:
    """The block's fields after defaults, by kind (a repeatable field, `detect`, is left out)."""
    allowed = METHOD_FIELDS[block.method.kind]
    out = {k: f for k, f in defaults.items() if k in allowed}
    out.update({f.kind: f for f in block.fields if f.kind not in REPEATABLE})
    return out


def shared_guards(defaults: dict[str, A.Node]) -> tuple[A.UntilField, ...]:
    """The shared guards in force, nearest first: the section's, then the strategy's."""
    return tuple(f for f in (defaults.get("until"), defaults.get(OUTER_GUARD))
                 if isinstance(f, A.UntilField))


def is_guard(c: A.Condition) -> bool:
    """A condition that branches away (to `abort`, `finish`, a section, a block): not one that
    goes on to the next block."""
    return c.branch is not None and not isinstance(c.branch, A.NextTarget)


def conditions(block: A.Block, defaults: dict[str, A.Node]) -> tuple[A.Condition, ...]:
    """The block's end conditions in the order they are tested: its own, then the shared guards'
    (nearest first), less a shared `time` or `distance` where a nearer guard of that kind is."""
    out: list[A.Condition] = list(next(
        (f.conditions for f in block.fields if isinstance(f, A.UntilField)), ()))
    for guard in shared_guards(defaults):
        guarded = {c.kind for c in out if c.kind in REPLACED_BY_OWN and is_guard(c)}
        out += [c for c in guard.conditions if c.kind not in guarded or not is_guard(c)]
    return tuple(out)


def later_defaults(strategy: A.Strategy) -> dict[int, dict[str, A.Defaults]]:
    """id(block) -> field kind -> the nearest `defaults` written after the block in its scope
    that gives that field, for the blocks that have one.

    Why: a `defaults` written below the blocks it was meant for gives them nothing, and each of
    them then lacks the same field; the validator reports that once, at the `defaults`.
    """
    out: dict[int, dict[str, A.Defaults]] = {}
    top: dict[str, A.Defaults] = {}
    for item in reversed(strategy.items):
        if isinstance(item, A.Defaults):
            top.update({f.kind: item for f in item.fields if f.kind in DEFAULTABLE})
        elif isinstance(item, A.Section):
            local = dict(top)
            for sub in reversed(item.items):
                if isinstance(sub, A.Defaults):
                    local.update({f.kind: sub for f in sub.fields if f.kind in DEFAULTABLE})
                elif isinstance(sub, A.Block) and local:
                    out[id(sub)] = dict(local)
    return out
