"""The trace of a run: events as they happen, and samples of the shared state at a fixed rate.

A sample is stored as one tuple (one append per sample, the cheapest thing a 10 ms task can do);
`Trace.columns` turns them into one list per field when someone reads them (CSV, plots, tests),
and keeps that until more samples come.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from operator import attrgetter

from .scheduler import Task

SAMPLE_FIELDS: tuple[str, ...] = (
    "t_ms", "block", "x", "y", "heading", "distance", "forward", "turn", "pwm_offset",
    "pwm_left", "pwm_right", "light_raw", "light_smooth", "color", "gyro", "sonar_mm",
    "battery_mv", "enc_left", "enc_right",
)
_STATE_FIELDS = SAMPLE_FIELDS[2:]
COLOUR_FIELDS: tuple[str, ...] = ("hue", "saturation", "brightness")
"""Sampled after the others by a run whose plan reads the colour sensor (`plan.light.rgb`): what a
team calibrates its hue ranges from. Other runs' traces keep their columns."""


class Trace:
    """Events (dicts with ``t_ms`` and ``type``) and columns of samples."""

    def __init__(self, extra_fields: Sequence[str] = ()) -> None:
        self.events: list[dict] = []
        self.fields: tuple[str, ...] = SAMPLE_FIELDS + tuple(extra_fields)
        self.rows: list[tuple] = []
        self._columns: dict[str, list] | None = None
        self._columns_rows = -1

    @property
    def columns(self) -> dict[str, list]:
        """One list per field, in sample order."""
        columns = self._columns
        if columns is None or self._columns_rows != len(self.rows):
            cols = list(zip(*self.rows)) if self.rows else [()] * len(self.fields)
            self._columns = columns = {f: list(c) for f, c in zip(self.fields, cols)}
            self._columns_rows = len(self.rows)
        return columns

    def event(self, t_ms: int, type_: str, **data: object) -> dict:
        ev = {"t_ms": t_ms, "type": type_, **data}
        self.events.append(ev)
        return ev

    def of_type(self, *types: str) -> list[dict]:
        return [e for e in self.events if e["type"] in types]

    def __len__(self) -> int:
        return len(self.rows)


class TraceTask(Task):
    """Samples the shared state (and the backend's ground truth, if given) every period."""

    name = "trace"
    reads = ("time_ms",) + _STATE_FIELDS + COLOUR_FIELDS
    writes = ()

    def __init__(self, trace: Trace, current_block: Callable[[], int],
                 truth: Callable[[], Sequence[float]] | None = None, *, period_ms: int = 10,
                 priority: int = -10, colour: bool = False) -> None:
        super().__init__(period_ms, priority)
        self.trace = trace
        self.current_block = current_block
        self.truth = truth
        sampled = _STATE_FIELDS + COLOUR_FIELDS if colour else _STATE_FIELDS
        if colour and trace.fields[len(SAMPLE_FIELDS):len(SAMPLE_FIELDS) + 3] != COLOUR_FIELDS:
            raise ValueError("a trace of the colour sensor has its fields after the state's")
        self._state = attrgetter(*sampled)
        self._add = trace.rows.append
        self._extra = len(trace.fields) - len(SAMPLE_FIELDS) - (len(COLOUR_FIELDS) if colour else 0)

    def start(self) -> None:
        if self.truth is None:
            if self._extra:
                raise ValueError("the trace has ground-truth fields but no truth source")
        elif len(tuple(self.truth())) != self._extra:
            raise ValueError(f"the truth source gives {len(tuple(self.truth()))} values for "
                             f"{self._extra} ground-truth fields")

    def update(self) -> None:
        s = self.state
        if self.truth is None:
            self._add((s.time_ms, self.current_block(), *self._state(s)))
        else:
            self._add((s.time_ms, self.current_block(), *self._state(s), *self.truth()))
