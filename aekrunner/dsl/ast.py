"""The strategy AST: frozen pydantic models, pure data with a source span.

Nodes have no behaviour; the validator, formatter and compiler are visitors.
Every node has a ``kind`` literal so that JSON round-trips unambiguously, and
schemas are built lazily (``defer_build``) so that ``aek check`` never pays
for them. Annotations are evaluated as written (no ``from __future__ import
annotations``, only forward references quoted): pydantic then has no strings to
evaluate for each of the fifty classes at import.
"""

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Annotated, ClassVar, Literal, get_args

from pydantic import BaseModel, ConfigDict, Field

from . import spec as S

_CONFIG = ConfigDict(frozen=True, extra="forbid", defer_build=True)


@dataclass(frozen=True, slots=True)
class Span:
    """A source range: 1-based line and column, 0-based byte offsets; end is exclusive.

    A plain frozen dataclass rather than a model: it is the most numerous object of a parse (one
    per node), and pydantic validates and serializes it all the same wherever a node holds one.
    """

    __pydantic_config__ = ConfigDict(extra="forbid")

    file: str
    line: int
    column: int
    end_line: int
    end_column: int
    start_byte: int = 0
    end_byte: int = 0


class Node(BaseModel):
    """Base of all AST nodes: a ``kind`` that names the node in JSON, and where it was written."""

    model_config = _CONFIG

    kind: str
    span: Span

    def walk(self) -> Iterator["Node"]:
        """This node and every node below it, depth first, in source order (no recursion)."""
        stack: list[Node] = [self]
        while stack:
            node = stack.pop()
            yield node
            below: list[Node] = []
            for name in type(node).model_fields:
                value = getattr(node, name)
                if isinstance(value, Node):
                    below.append(value)
                elif isinstance(value, tuple):
                    below.extend(v for v in value if isinstance(v, Node))
            stack.extend(reversed(below))


# ---- values ---------------------------------------------------------------


class Number(Node):
    """A literal number, with the unit written after it if any (``2400 mm``)."""

    kind: Literal["number"] = "number"
    text: str
    unit: str | None = None

    @property
    def value(self) -> float:
        return float(self.text)


class Ref(Node):
    """A reference to a named constant."""

    kind: Literal["ref"] = "ref"
    name: str


class Point(Node):
    """An (x, y) coordinate on the field."""

    kind: Literal["point"] = "point"
    x: "Value"
    y: "Value"


class Rect(Node):
    """A rectangle given by two opposite corners; ``rotated``: turned by that angle about its
    centre (counter-clockwise)."""

    kind: Literal["rect"] = "rect"
    a: "Value"
    b: "Value"
    rotated: "Value | None" = None


class Along(Node):
    """``along A .. B wide W``: the band of the course's line from A to B (progress along the
    line from the start, or points whose nearest place on the line counts), W across."""

    kind: Literal["along"] = "along"
    start: "Value"
    end: "Value"
    wide: "Value | None" = None


class Circle(Node):
    """A circle given by centre and radius."""

    kind: Literal["circle"] = "circle"
    center: "Value"
    radius: "Value"


class MapName(Node):
    """``map.NAME``: a place of the strategy's map by its name (dsl/places.py)."""

    kind: Literal["map_name"] = "map_name"
    name: str


Value = Annotated[Number | Ref | Point | Rect | Circle | Along | MapName, Field(discriminator="kind")]


# ---- branch targets -------------------------------------------------------


class SectionTarget(Node):
    kind: Literal["section_target"] = "section_target"
    section: str


class BlockTarget(Node):
    """A block or decision by name; ``section`` is set when qualified (``sec."name"``)."""

    kind: Literal["block_target"] = "block_target"
    name: str
    section: str | None = None


class FinishTarget(Node):
    kind: Literal["finish"] = "finish"


class AbortTarget(Node):
    kind: Literal["abort"] = "abort"
    reason: str | None = None


class NextTarget(Node):
    """``-> next``: go on into the next section in file order, as running off the end does."""

    kind: Literal["next"] = "next"


Target = Annotated[
    SectionTarget | BlockTarget | FinishTarget | AbortTarget | NextTarget,
    Field(discriminator="kind"),
]


# ---- end conditions -------------------------------------------------------
# Each condition declares how it is written (``syntax``); kinds.py derives the grammar rule, the
# parser, the checks, the compiler and the printer from it. A new condition is a class here (and
# a member of the `Condition` union), its plan type in aekrunner/plan.py and its runtime class in
# aekrunner/runtime/conditions.py (docs/architecture.md).


class ConditionNode(Node):
    """Base of the end conditions: each declares how it is written."""

    syntax: ClassVar[S.ConditionSyntax]


class AreaCond(ConditionNode):
    kind: Literal["area"] = "area"
    area: Value
    branch: Target | None = None

    syntax: ClassVar[S.ConditionSyntax] = S.ConditionSyntax(
        "area", (S.Arg("area", S.AREA, plan="area"),),
        "the estimated position lies in a rectangle or circle", held=True)


class DistanceCond(ConditionNode):
    kind: Literal["distance"] = "distance"
    distance: Value
    branch: Target | None = None

    syntax: ClassVar[S.ConditionSyntax] = S.ConditionSyntax(
        "distance", (S.Arg("distance", S.LENGTH, what="`distance`", check=S.positive("`distance`"),
                           plan="distance_mm"),),
        "the robot has travelled this far since the block started", fires_when="moving")


class TimeCond(ConditionNode):
    kind: Literal["time"] = "time"
    time: Value
    branch: Target | None = None

    syntax: ClassVar[S.ConditionSyntax] = S.ConditionSyntax(
        "time", (S.Arg("time", S.TIME, what="`time`", check=S.positive("`time`"), plan="time_ms"),),
        "this much time has passed since the block started", fires_when="always")


class ColorCond(ConditionNode):
    """Ends when the light sensor sees ``color``, held for ``hold`` consecutive samples."""

    kind: Literal["color"] = "color"
    color: Literal["white", "black", "gray", "red", "yellow", "green", "blue"]
    hold: Value | None = None
    branch: Target | None = None

    syntax: ClassVar[S.ConditionSyntax] = S.ConditionSyntax(
        "color", (S.Arg("color", choices=("white", "black", "gray", "red", "yellow", "green", "blue"),
                        plan="color"),
                  S.Arg("hold", S.COUNT, word="for", optional=True, what="`for` (a number of samples)",
                        plan="samples", default=1)),
        "the light sensor classifies the floor as this colour", held=True)


class StepCond(ConditionNode):
    """Ends when the gyro's standard deviation over ``over`` rises ``above`` a threshold."""

    kind: Literal["step"] = "step"
    above: Value | None = None
    over: Value | None = None
    branch: Target | None = None

    syntax: ClassVar[S.ConditionSyntax] = S.ConditionSyntax(
        "step", (S.Arg("above", S.NONE, word="above", optional=True,
                       what="`above` (gyro standard deviation)",
                       check=S.positive("`above` (gyro standard deviation)"), plan="above",
                       default=10.0),
                 S.Arg("over", S.TIME, word="over", optional=True, what="`over`",
                       check=S.Range(8, 5000, what="`over` (ms)"), plan="over_ms", default=100.0)),
        "the gyro's standard deviation over a window jumps: a step hit", any_order=True)


class TurnedCond(ConditionNode):
    kind: Literal["turned"] = "turned"
    angle: Value
    branch: Target | None = None

    syntax: ClassVar[S.ConditionSyntax] = S.ConditionSyntax(
        "turned", (S.Arg("angle", S.ANGLE, what="`turned`", check=S.positive("`turned`"),
                         plan="angle_deg"),),
        "the heading has changed by this much since the block started", fires_when="turning")


class SonarCond(ConditionNode):
    kind: Literal["sonar"] = "sonar"
    below: Value
    branch: Target | None = None

    syntax: ClassVar[S.ConditionSyntax] = S.ConditionSyntax(
        "sonar", (S.Arg("below", S.LENGTH, word="below", what="`sonar below`",
                        check=S.positive("`sonar below`"), plan="below_mm"),),
        "the ultrasonic sensor reads nearer than this", held=True)


class PitchCond(ConditionNode):
    """Ends when the body leans more than ``above`` from upright, for at least ``hold``."""

    kind: Literal["pitch"] = "pitch"
    above: Value
    hold: Value | None = None
    branch: Target | None = None

    syntax: ClassVar[S.ConditionSyntax] = S.ConditionSyntax(
        "pitch", (S.Arg("above", S.ANGLE, word="above", what="`pitch above`",
                        check=S.Range(0, 90, open_lo=True, what="`pitch above` (deg)"),
                        plan="above_deg"),
                  S.Arg("hold", S.TIME, word="for", optional=True, what="`for`",
                        check=S.Range(0, 10000, what="`for` (ms)"), plan="hold_ms", default=0.0)),
        "the body leans forward or back by more than this angle (a seesaw tipping, a step)",
        held=True)


Condition = Annotated[
    AreaCond | DistanceCond | TimeCond | ColorCond | StepCond | TurnedCond | SonarCond | PitchCond,
    Field(discriminator="kind"),
]
CONDITIONS: tuple[type[ConditionNode], ...] = get_args(get_args(Condition)[0])


# ---- block fields ---------------------------------------------------------


class SpeedField(Node):
    """``speed V``, or a ramp ``speed V to W over D``: from V at the block's start to W after D
    (a length driven or a time), linearly, and W from then on."""

    kind: Literal["speed"] = "speed"
    value: Value
    to: Value | None = None
    over: Value | None = None


class GainsField(Node):
    """PD (``pd P D``) or PID (``pid P I D``) gains; ``i`` is None for PD."""

    kind: Literal["gains"] = "gains"
    p: Value
    d: Value
    i: Value | None = None


class TargetField(Node):
    """The line-trace light target: a raw reading, or a percentage from white to black."""

    kind: Literal["target"] = "target"
    value: Value


class PwmOffsetField(Node):
    kind: Literal["pwm_offset"] = "pwm_offset"
    value: Value


class ToleranceField(Node):
    kind: Literal["tolerance"] = "tolerance"
    value: Value


class RangeField(Node):
    """The sonar range of a scan: detections farther than this are ignored."""

    kind: Literal["range"] = "range"
    value: Value


class DetectField(Node):
    """A named observation of a scan: a partition seen between two angles from the scan start."""

    kind: Literal["detect"] = "detect"
    name: str
    start: Value
    end: Value


class CorrectField(Node):
    """Arms correction points while the block runs."""

    kind: Literal["correct"] = "correct"
    names: tuple[str, ...]
    name_spans: tuple[Span, ...]


class UntilField(Node):
    """The end-condition collection: the block ends when the first condition holds."""

    kind: Literal["until"] = "until"
    conditions: tuple[Condition, ...]


BlockField = Annotated[
    SpeedField | GainsField | TargetField | PwmOffsetField | ToleranceField | RangeField | DetectField
    | CorrectField | UntilField,
    Field(discriminator="kind"),
]


# ---- methods --------------------------------------------------------------
# As with conditions, each method declares how it is written and which fields it takes.

_MOVING = ("speed", "gains")
_COMMON = ("pwm_offset", "correct", "until")


class MethodNode(Node):
    """Base of the drive methods: each declares how it is written and the fields it takes."""

    syntax: ClassVar[S.MethodSyntax]


class TraceMethod(MethodNode):
    kind: Literal["trace"] = "trace"
    edge: Literal["left", "right"]

    syntax: ClassVar[S.MethodSyntax] = S.MethodSyntax(
        "trace", (S.Arg("edge", choices=("left", "right"), plan="edge"),),
        "PD line trace on the left or right edge of the line",
        fields=(*_MOVING, "target", *_COMMON), required=("speed", "gains"), motion="moving",
        label="trace {edge}", defaults={"target": S.MIDPOINT, "i": 0.0})


class NavigateMethod(MethodNode):
    kind: Literal["navigate"] = "navigate"
    to: Value

    syntax: ClassVar[S.MethodSyntax] = S.MethodSyntax(
        "navigate", (S.Arg("to", S.POINT, word="to", what="the target", plan=("x", "y")),),
        "drive to a coordinate of the field on the estimated position",
        fields=(*_MOVING, *_COMMON), required=("speed", "gains"), motion="moving",
        label="navigate to ({x}, {y})", defaults={"i": 0.0})


class TurnMethod(MethodNode):
    """Spin to an absolute heading (``to``) or by a relative angle (``by``)."""

    kind: Literal["turn"] = "turn"
    mode: Literal["to", "by"]
    angle: Value

    syntax: ClassVar[S.MethodSyntax] = S.MethodSyntax(
        "turn", (S.Arg("mode", choices=("to", "by"), plan="relative",
                       to_plan={"to": False, "by": True}),
                 S.Arg("angle", S.ANGLE, what="the angle",
                       check=S.Range(-3600, 3600, what="the angle (deg)"), plan="angle_deg")),
        "spin in place to a heading, or by an angle",
        fields=(*_MOVING, "tolerance", *_COMMON), required=("speed",), motion="turning",
        label="turn {mode} {angle_deg}°", ends_itself=True,
        defaults={"tolerance_deg": 2.0, "p": 1.0})


class StraightMethod(MethodNode):
    kind: Literal["straight"] = "straight"

    syntax: ClassVar[S.MethodSyntax] = S.MethodSyntax(
        "straight", (), "hold the heading the block started with",
        fields=(*_MOVING, *_COMMON), required=("speed",), motion="moving", label="straight",
        defaults={"p": 1.0, "d": 0.0})


class StopMethod(MethodNode):
    kind: Literal["stop"] = "stop"

    syntax: ClassVar[S.MethodSyntax] = S.MethodSyntax(
        "stop", (), "stand still, balancing", fields=_COMMON, required=(), motion="still",
        label="stop")


class ScanMethod(MethodNode):
    kind: Literal["scan"] = "scan"
    direction: Literal["left", "right"]

    syntax: ClassVar[S.MethodSyntax] = S.MethodSyntax(
        "scan", (S.Arg("direction", choices=("left", "right"), plan="direction"),),
        "spin in place while the sonar looks for partitions",
        fields=("speed", "range", "detect", *_COMMON), required=("speed",), motion="turning",
        label="scan {direction}", defaults={"range_mm": 450.0})


Method = Annotated[
    TraceMethod | NavigateMethod | TurnMethod | StraightMethod | StopMethod | ScanMethod,
    Field(discriminator="kind"),
]
METHODS: tuple[type[MethodNode], ...] = get_args(get_args(Method)[0])


# ---- decisions ------------------------------------------------------------


class ObsExpr(Node):
    kind: Literal["obs"] = "obs"
    name: str


class NotExpr(Node):
    kind: Literal["not"] = "not"
    operand: "Expr"


class AndExpr(Node):
    kind: Literal["and"] = "and"
    left: "Expr"
    right: "Expr"


class OrExpr(Node):
    kind: Literal["or"] = "or"
    left: "Expr"
    right: "Expr"


Expr = Annotated[ObsExpr | NotExpr | AndExpr | OrExpr, Field(discriminator="kind")]


class Case(Node):
    kind: Literal["case"] = "case"
    when: Expr
    branch: Target


# ---- section items --------------------------------------------------------


class Block(Node):
    """One block diagram of the seed: a named drive method with fields and end conditions."""

    kind: Literal["block"] = "block"
    name: str
    name_span: Span
    method: Method
    fields: tuple[BlockField, ...]


class Decision(Node):
    """Branches on scan observations: the first case that holds is taken."""

    kind: Literal["decision"] = "decision"
    name: str
    name_span: Span
    cases: tuple[Case, ...]
    otherwise: Target | None = None


class Defaults(Node):
    """Block fields that apply to every later block of the enclosing scope."""

    kind: Literal["defaults"] = "defaults"
    fields: tuple[BlockField, ...]


class FinishStmt(Node):
    kind: Literal["finish_stmt"] = "finish_stmt"


class NextStmt(Node):
    """``next`` as an item: go on into the next section in file order."""

    kind: Literal["next_stmt"] = "next_stmt"


class AbortStmt(Node):
    kind: Literal["abort_stmt"] = "abort_stmt"
    reason: str | None = None


SectionItem = Annotated[
    Block | Decision | Defaults | FinishStmt | AbortStmt | NextStmt, Field(discriminator="kind")
]


class Section(Node):
    kind: Literal["section"] = "section"
    name: str
    name_span: Span
    items: tuple[SectionItem, ...]


# ---- top-level declarations ----------------------------------------------


class Const(Node):
    kind: Literal["const"] = "const"
    name: str
    value: Value


class ProfileField(Node):
    kind: Literal["profile_field"] = "profile_field"
    key: str
    values: tuple[Value, ...]


class Profile(Node):
    """Robot parameters; several may exist, one strategy serving several robots."""

    kind: Literal["profile"] = "profile"
    name: str
    base: str | None = None
    base_span: Span | None = None
    fields: tuple[ProfileField, ...]


class LightField(Node):
    """A reading (`white 94`), the window (`smoothing 5`), a colour's hue range
    (`red 330 deg .. 20 deg`, with ``to``) or a least saturation or brightness (`saturation 35 %`)."""

    kind: Literal["light_field"] = "light_field"
    key: Literal["white", "black", "gray", "smoothing", "red", "yellow", "green", "blue",
                 "saturation", "brightness"]
    value: Value
    to: Value | None = None


class Light(Node):
    """Light calibration: raw readings on white, black and gray, and the moving-average window."""

    kind: Literal["light"] = "light"
    fields: tuple[LightField, ...]


class CorrectionField(Node):
    """Sets heading, x or y; ``relative`` for a nudge (``x by 5 mm``)."""

    kind: Literal["correction_field"] = "correction_field"
    key: Literal["heading", "x", "y"]
    value: Value
    relative: bool = False


class CorrectionWithin(Node):
    kind: Literal["within"] = "within"
    area: Value


class Correction(Node):
    """A correction point; ``from_map``: its values and area come from the map's correction
    table entry of the same name, and its own fields replace theirs."""

    kind: Literal["correction"] = "correction"
    name: str
    fields: tuple[CorrectionField | CorrectionWithin, ...]
    from_map: bool = False


class Import(Node):
    """``import "file.aek"``: the definitions of a library, by its path relative to this file."""

    kind: Literal["import"] = "import"
    path: str


class CourseRef(Node):
    """The map (built-in name or path) and which of its courses the strategy runs."""

    kind: Literal["course_ref"] = "course_ref"
    map: str
    is_path: bool
    side: Literal["in", "out", "l", "r"]  # l and r: a pair of mirror images


Item = Annotated[
    Import | Const | Profile | Light | Correction | Defaults | Section, Field(discriminator="kind")
]


class Comment(Node):
    """A ``#`` comment; ``own_line`` when nothing but blanks precedes it on its line."""

    kind: Literal["comment"] = "comment"
    text: str
    own_line: bool = True


class Strategy(Node):
    """A whole strategy file. ``items`` keeps source order so the formatter can keep it."""

    kind: Literal["strategy"] = "strategy"
    name: str
    library: bool = False  # `library "name"`: definitions for strategies to import, no sections
    course: CourseRef | None = None
    items: tuple[Item, ...]
    comments: tuple[Comment, ...] = ()
