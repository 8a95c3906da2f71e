"""Who reads the map's places for the language (dsl/places.py): the commands' layer registers its
reader here when it is imported (aekrunner/common.py), and a load that is given none asks here.

A module of its own that imports nothing: registering then costs the commands' start-up nothing,
and the AST models are still first imported inside `aek check`'s window without the garbage
collector (cli._first_imports), where their tens of thousands of objects cost least.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

_SOURCES: list[Callable[..., Any]] = []


def register(source: Callable[..., Any]) -> None:
    """Makes ``source`` (a dsl.places.PlaceSource) the reader of places for every load that is
    given none."""
    _SOURCES[:] = [source]


def registered() -> Callable[..., Any] | None:
    return _SOURCES[0] if _SOURCES else None
