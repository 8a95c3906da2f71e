"""The shipped strategies check clean and, together, use every construct of the language."""

from __future__ import annotations

import typing
from pathlib import Path

from aekrunner.dsl import ast as A
from aekrunner.dsl.load import load

COURSES = sorted((Path(__file__).resolve().parents[2] / "courses").glob("*.aek"))


def kinds_in(node, out: set[str]) -> set[str]:
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, A.Node):
            kind = getattr(n, "kind", None)
            if kind:
                out.add(kind)
            if isinstance(n, A.TurnMethod):
                out.add(f"turn {n.mode}")
            if isinstance(n, A.CorrectionField) and n.relative:
                out.add("relative correction")
            if isinstance(n, A.GainsField):
                out.add("pid" if n.i is not None else "pd")
            if isinstance(n, A.Number) and n.unit:
                out.add(f"unit {n.unit}")
            if isinstance(n, A.BlockTarget) and n.section:
                out.add("qualified target")
            if isinstance(n, A.Profile) and n.base:
                out.add("extends")
            if isinstance(n, A.UntilField):
                out.add("until braced" if len(n.conditions) > 1 else "until single")
            stack.extend(getattr(n, f) for f in type(n).model_fields)
        elif isinstance(n, (tuple, list)):
            stack.extend(n)
    return out


def all_kinds() -> set[str]:
    kinds = set()
    for cls in vars(A).values():
        if isinstance(cls, type) and issubclass(cls, A.Node):
            kinds.update(typing.get_args(cls.model_fields["kind"].annotation))  # bases have none
    return kinds


def test_shipped_strategies_check_clean():
    assert len(COURSES) >= 2
    for path in COURSES:
        loaded = load(str(path))
        assert loaded.ok, [d.summary for d in loaded.diagnostics]


def test_shipped_strategies_use_every_construct():
    used: set[str] = set()
    for path in COURSES:
        kinds_in(load(str(path)).strategy, used)
    needed = all_kinds() | {"turn to", "turn by", "relative correction", "pd", "pid", "qualified target",
                            "extends", "until braced", "until single", "unit mm", "unit cm", "unit s",
                            "unit deg", "unit %"}
    missing = needed - used
    assert not missing, sorted(missing)
