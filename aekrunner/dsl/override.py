"""Setting a strategy's named constants from outside (`aek run --set`, `aek sweep --vary`).

The constant's value in the AST is replaced by a number and the strategy is validated again,
so an override is checked exactly like a value written in the file. Only constants whose value
is a number (with or without a unit) can be set; a value given without a unit takes the unit the
constant is written with, so `--set FAST=60` keeps `const FAST = 80` a plain number and
`--set STRAIGHT=2.2` keeps `const STRAIGHT = 2.4 m` in metres.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from . import ast as A
from .diagnostics import sort_key
from .load import Loaded
from .suggest import did_you_mean

UNITS = ("mm", "cm", "m", "deg", "rad", "ms", "s", "%")
_VALUE = re.compile(r"\s*([+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)\s*(" +
                    "|".join(sorted(map(re.escape, UNITS), key=len, reverse=True)) + r")?\s*")


class OverrideError(ValueError):
    """An override that names no constant of the strategy, or a value that is not a number."""


def parse_value(text: str) -> tuple[str, str | None]:
    """``"2.4 m"`` -> ``("2.4", "m")``; a number with an optional unit, nothing else."""
    m = _VALUE.fullmatch(text)
    if not m:
        raise OverrideError(f"`{text}` is not a number (with an optional unit such as mm, deg, s)")
    return m.group(1), m.group(2)


def parse_assignment(text: str) -> tuple[str, str]:
    """``"FAST=60"`` -> ``("FAST", "60")``."""
    name, sep, value = text.partition("=")
    if not sep or not name.strip() or not value.strip():
        raise OverrideError(f"`{text}`: expected NAME=VALUE, such as FAST=60")
    return name.strip(), value.strip()


def constants(strategy: A.Strategy) -> dict[str, A.Const]:
    return {item.name: item for item in strategy.items if isinstance(item, A.Const)}


def unknown_constant(name: str, strategy: A.Strategy) -> OverrideError:
    names = list(constants(strategy))
    hint = did_you_mean(name, names)
    have = ("the strategy has " + ", ".join(names)) if names else "the strategy declares no constant"
    return OverrideError(f"no constant `{name}`; {have}" + (f" ({hint})" if hint else ""))


def check_names(strategy: A.Strategy, names) -> None:
    """Raises OverrideError for the first name that is not a number constant of the strategy."""
    table = constants(strategy)
    for name in names:
        if name not in table:
            raise unknown_constant(name, strategy)
        if not isinstance(table[name].value, A.Number):
            raise OverrideError(f"constant `{name}` is not a number (it is written "
                                f"`{_source(table[name].value)}`); only number constants can be set")


def _source(v: A.Value) -> str:
    from .text import value

    return value(v)


def format_number(x: float) -> str:
    """The shortest text that reads back as ``x`` (no exponent for everyday values)."""
    text = repr(float(x))
    if "e" in text or "E" in text:
        text = f"{x:.12f}".rstrip("0").rstrip(".")
    return text[:-2] if text.endswith(".0") else text


def with_constants(loaded: Loaded, overrides: Mapping[str, str | float]) -> Loaded:
    """A copy of ``loaded`` whose named constants have the given values, validated again."""
    from .validate import validate

    if not overrides:
        return loaded
    assert loaded.checked is not None, "constants are set in a strategy that parsed"
    strategy = loaded.checked.strategy  # with its imports: an imported constant can be set too
    check_names(strategy, overrides)
    table = constants(strategy)
    new = {}
    for name, raw in overrides.items():
        old = table[name].value
        assert isinstance(old, A.Number)  # check_names refuses the other constants
        text, unit = parse_value(raw) if isinstance(raw, str) else (format_number(raw), None)
        new[name] = A.Number(span=old.span, text=text, unit=unit if unit is not None else old.unit)
    items = tuple(item.model_copy(update={"value": new[item.name]})
                  if isinstance(item, A.Const) and item.name in new else item
                  for item in strategy.items)
    changed = strategy.model_copy(update={"items": items})
    checked = validate(changed, loaded.places)
    parse_diags = [d for d in loaded.diagnostics if d.code.startswith(("E0", "E1"))]
    diags = sorted(parse_diags + list(checked.diagnostics), key=sort_key)
    return Loaded(loaded.path, loaded.text, changed, checked, diags, imported=loaded.imported,
                  places=loaded.places)
