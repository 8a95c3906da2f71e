"""Prints values, targets and end conditions back as source text (used by fmt and in run labels)."""

from __future__ import annotations

import re

from . import ast as A
from .kinds import written_args

IDENTIFIER = re.compile(r"(?!\d)\w+")  # the grammar's IDENT: a map name written bare


def value(v: A.Value) -> str:
    if isinstance(v, A.Number):
        return v.text if v.unit is None else f"{v.text} {v.unit}"
    if isinstance(v, A.Ref):
        return v.name
    if isinstance(v, A.Point):
        return f"({value(v.x)}, {value(v.y)})"
    if isinstance(v, A.Rect):
        turned = f" rotated {value(v.rotated)}" if v.rotated is not None else ""
        return f"rect {value(v.a)} .. {value(v.b)}{turned}"
    if isinstance(v, A.Along):
        wide = f" wide {value(v.wide)}" if v.wide is not None else ""
        return f"along {value(v.start)} .. {value(v.end)}{wide}"
    if isinstance(v, A.MapName):
        return f"map.{v.name}" if IDENTIFIER.fullmatch(v.name) else f"map.{quote(v.name)}"
    return f"circle {value(v.center)} r {value(v.radius)}"


def quote(name: str) -> str:
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def target(t: A.Target) -> str:
    if isinstance(t, A.SectionTarget):
        return t.section
    if isinstance(t, A.BlockTarget):
        return quote(t.name) if t.section is None else f"{t.section}.{quote(t.name)}"
    if isinstance(t, A.FinishTarget):
        return "finish"
    if isinstance(t, A.NextTarget):
        return "next"
    return "abort" if t.reason is None else f"abort {quote(t.reason)}"


def condition(c: A.ConditionNode, with_branch: bool = True) -> str:
    """``distance 2400 mm -> recover``."""
    body = written(c)
    branch = getattr(c, "branch", None)
    if with_branch and branch is not None:
        body += f" -> {target(branch)}"
    return body


def written(node: A.ConditionNode | A.MethodNode) -> str:
    """A condition or a method as written, from its declaration: ``sonar below 150 mm``,
    ``turn to 90 deg``."""
    syntax = node.syntax
    parts = [syntax.keyword]
    for arg, v in written_args(syntax.args, node):
        if arg.word:
            parts.append(arg.word)
        parts.append(v if isinstance(v, str) else value(v))
    return " ".join(parts)


def expr(e: A.Expr, parent: int = 0) -> str:
    """A decision expression with the fewest parentheses that keep its meaning."""
    prec = {"or": 1, "and": 2, "not": 3, "obs": 4}[e.kind]
    if isinstance(e, A.ObsExpr):
        text = e.name
    elif isinstance(e, A.NotExpr):
        text = f"not {expr(e.operand, 3)}"
    else:
        # both operators are left-associative: the right operand needs parentheses at equal rank
        text = f"{expr(e.left, prec)} {e.kind} {expr(e.right, prec + 1)}"
    return f"({text})" if prec < parent else text
