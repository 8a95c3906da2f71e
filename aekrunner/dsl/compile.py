"""Validated AST -> plan: units resolved, defaults applied, names resolved, branch targets bound.

The compiler refuses a strategy with errors; everything it resolves was
already checked by ``validate``, so it reads values without re-reporting.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from .. import plan as P
from . import ast as A
from . import spec as S
from . import text
from .diagnostics import Reporter
from .kinds import method_syntax, written_args
from .places import Places
from .scope import blocks as scoped_blocks
from .scope import conditions, effective
from .symbols import Values
from .validate import HUE_KEYS, LEAST_KEYS, Checked, light_percent


class CompileError(Exception):
    """Raised for a strategy that has errors; run `check` to see them."""


BUILTIN_PROFILE = P.BUILTIN_PROFILES["nxt"]
PLAN_ENDS: dict[str, type[P.EndCondition]] = {c.kind: c for c in P.END_CONDITIONS}
PLAN_METHODS: dict[str, type[P.Method]] = {m.kind: m for m in P.METHODS}


def _one_field(arg: S.Arg) -> str:
    """The plan field of an argument other than a point (a point gives two)."""
    assert isinstance(arg.plan, str), f"`{arg.field}` compiles to {len(arg.plan)} plan fields"
    return arg.plan


class Compiler:
    def __init__(self, checked: Checked) -> None:
        self.checked = checked
        self.s = checked.strategy
        self.syms = checked.symbols
        self.values = Values(self.syms, Reporter())
        self.light = P.Light()
        self.inherited: dict[str, dict[str, tuple]] = {}  # see profile_values
        self.roots: dict[str, P.Profile | None] = {}  # see builtin_root

    # ---- values ---------------------------------------------------------
    def num(self, v: A.Value, dim: str) -> float:
        out = self.values.scalar_of(v, (dim, "none", "fraction"), "")[0]
        assert out is not None, "validated values resolve"
        return out

    def area(self, v: A.Value) -> P.Area:
        a = self.values.area(v)
        assert a is not None, "validated areas resolve"
        return a

    def args(self, node: A.ConditionNode | A.MethodNode) -> dict[str, Any]:
        """The plan fields of a condition's or method's written arguments, from its declaration."""
        syntax = node.syntax
        out: dict[str, Any] = {}
        for arg in syntax.args:
            if arg.optional and getattr(node, arg.field) is None:
                if arg.default is not None:
                    out[_one_field(arg)] = arg.default
        for arg, v in written_args(syntax.args, node):
            if arg.choices:
                out[_one_field(arg)] = arg.to_plan.get(v, v)
            elif arg.dim == S.AREA:
                out[_one_field(arg)] = self.area(v)
            elif arg.dim == S.POINT:
                p = self.values.point(v)
                assert p is not None, "validated points resolve"
                out.update(zip(arg.plan, (p.x, p.y)))
            elif arg.dim == S.COUNT:
                out[_one_field(arg)] = int(self.num(v, "none"))
            else:
                out[_one_field(arg)] = self.num(v, arg.dim)
        return out

    # ---- declarations ---------------------------------------------------
    def profile_values(self, p: A.Profile) -> dict[str, tuple]:
        """Key -> values of ``p`` with what it inherits: its own fields over its base's.

        Why: each profile's result is kept (``self.inherited``), so a chain of thousands of
        profiles is merged once in all rather than once per profile along the whole chain.
        """
        pending: list[A.Profile] = []
        cur: A.Profile | None = p
        while cur is not None and cur.name not in self.inherited:
            pending.append(cur)
            cur = self.syms.profiles.get(cur.base) if cur.base else None
        values = self.inherited[cur.name] if cur is not None else {}
        for prof in reversed(pending):
            values = dict(values)
            for f in prof.fields:
                values[f.key] = f.values
            self.inherited[prof.name] = values
        return values

    def builtin_root(self, p: A.Profile) -> P.Profile | None:
        """The built-in profile that ``p``'s chain of `extends` ends in, if it ends in one."""
        walked: list[str] = []
        cur = p
        while cur.name not in self.roots and cur.base is not None and cur.base in self.syms.profiles:
            walked.append(cur.name)
            cur = self.syms.profiles[cur.base]
        if cur.name in self.roots:
            root = self.roots[cur.name]
        else:
            root = P.BUILTIN_PROFILES.get(cur.base) if cur.base is not None else None
            self.roots[cur.name] = root
        for name in walked:  # remembered, so that a long chain is walked once in all
            self.roots[name] = root
        return root

    def profile(self, p: A.Profile) -> P.Profile:
        root = self.builtin_root(p)
        kw: dict = {} if root is None else {
            f.name: getattr(root, f.name) for f in dataclasses.fields(root) if f.name != "name"}
        for key, vals in self.profile_values(p).items():
            if key in ("drive", "gains", "heading"):
                kw[key] = vals[0].name
            elif key == "k_f":
                kw[key] = tuple(self.num(v, "none") for v in vals)
            elif key == "battery":
                kw["battery_mv"] = self.num(vals[0], "none")
            else:
                dim = "length" if key in ("wheel_radius", "half_tread") else "none"
                name = {"wheel_radius": "wheel_radius_mm", "half_tread": "half_tread_mm"}.get(key, key)
                kw[name] = self.num(vals[0], dim)
        return P.Profile(name=p.name, **kw)

    def light_plan(self) -> P.Light:
        light = self.syms.light
        if light is None:
            return P.Light()
        kw: dict[str, Any] = {}
        hues = {h.name: h for h in P.DEFAULT_HUES}
        for f in light.fields:
            if f.to is not None:
                hues[f.key] = P.Hue(f.key, self.num(f.value, "angle"), self.num(f.to, "angle"))
                kw["rgb"] = True
            elif f.key in LEAST_KEYS:
                least = light_percent(self.values, f.value, "")
                assert least is not None, "validated values resolve"
                kw[f"{f.key}_pct"] = least
                kw["rgb"] = True
            else:
                kw[f.key] = self.num(f.value, "none")
        if "smoothing" in kw:
            kw["smoothing"] = int(kw["smoothing"])
        kw["hues"] = tuple(hues[h.name] for h in P.DEFAULT_HUES)
        return P.Light(**kw)

    def correction(self, c: A.Correction) -> P.Correction:
        kw: dict[str, Any] = {}
        if c.from_map:  # the map's table entry first; the correction's own fields replace it
            places = self.syms.places
            assert isinstance(places, Places), "validated: the map is known"
            entry = places.table[c.name]
            kw["area"] = entry.within
            for key in ("heading", "x", "y"):
                if getattr(entry, key) is not None:
                    kw[key] = P.Adjust(getattr(entry, key), False)
                elif getattr(entry, "d" + key) is not None:
                    kw[key] = P.Adjust(getattr(entry, "d" + key), True)
        for f in c.fields:
            if isinstance(f, A.CorrectionWithin):
                kw["area"] = self.area(f.area)
            else:
                dim = "angle" if f.key == "heading" else "length"
                kw[f.key] = P.Adjust(self.num(f.value, dim), f.relative)
        return P.Correction(name=c.name, **kw)

    # ---- items ----------------------------------------------------------
    def compile(self) -> P.Plan:
        if not self.checked.ok:
            raise CompileError("the strategy has errors; run `aek check` to see them")
        profiles = {p.name: self.profile(p) for p in self.syms.profiles.values()}
        if not profiles:
            profiles = {BUILTIN_PROFILE.name: BUILTIN_PROFILE}
        self.light = self.light_plan()
        corrections = {c.name: self.correction(c) for c in self.syms.corrections.values()}

        sections = [i for i in self.s.items if isinstance(i, A.Section)]
        defaults_of = {id(b): d for _, b, d in scoped_blocks(self.s)}
        slots: list[tuple[A.Section, A.Node]] = []
        spans: list[tuple[str, int, int]] = []  # section, first index, end index
        for sec in sections:
            start = len(slots)
            slots += [(sec, sub) for sub in sec.items if not isinstance(sub, A.Defaults)]
            spans.append((sec.name, start, len(slots)))

        # where each section is entered: its first item, or (when empty) the next non-empty one
        entry: dict[str, int] = {}
        following = P.FINISH
        for name, start, end in reversed(spans):
            following = start if end > start else following
            entry[name] = following
        self.entry = entry
        # where `-> next` (and running off the end) goes from each section
        self.after = {name: entry[spans[k + 1][0]] if k + 1 < len(spans) else P.FINISH
                      for k, (name, _, _) in enumerate(spans)}
        self.item_index = {(sec.name, sub.name): i for i, (sec, sub) in enumerate(slots)
                           if isinstance(sub, (A.Block, A.Decision))}

        built: list[P.Item] = []
        for k, (_, start, end) in enumerate(spans):
            after = self.after[spans[k][0]]
            for i in range(start, end):
                sec, sub = slots[i]
                nxt = P.Branch(i + 1 if i + 1 < end else after, label="next")
                if isinstance(sub, A.Block):
                    built.append(self.block(i, sec, sub, defaults_of[id(sub)], nxt))
                elif isinstance(sub, A.Decision):
                    built.append(self.decision(i, sec, sub, nxt))
                else:
                    built.append(self.exit(i, sec, sub))
        if not self.light.rgb and any(isinstance(e, P.ColorEnd) and e.color in HUE_KEYS
                                      for b in built if isinstance(b, P.Block) for e in b.conditions):
            self.light = dataclasses.replace(self.light, rgb=True)  # a colour to tell by its hue
        return P.Plan(
            name=self.s.name,
            map=self.s.course.map if self.s.course else None,
            side=self.s.course.side if self.s.course else None,
            profiles=profiles,
            default_profile=next(iter(profiles)),
            light=self.light,
            corrections=corrections,
            items=tuple(built),
            sections=entry,
            start=P.Branch(entry[sections[0].name], label=sections[0].name),
        )

    def branch(self, sec: A.Section, t: A.Target) -> P.Branch:
        label = text.target(t)
        if isinstance(t, A.FinishTarget):
            return P.Branch(P.FINISH, label=label)
        if isinstance(t, A.AbortTarget):
            return P.Branch(P.ABORT, reason=t.reason, label=label)
        if isinstance(t, A.NextTarget):
            return P.Branch(self.after[sec.name], label="next")
        if isinstance(t, A.SectionTarget):
            return P.Branch(self.entry[t.section], label=label)
        if t.section is not None:
            return P.Branch(self.item_index[(t.section, t.name)], label=label)
        if (sec.name, t.name) in self.item_index:
            return P.Branch(self.item_index[(sec.name, t.name)], label=label)
        (index,) = [i for (s, n), i in self.item_index.items() if n == t.name]
        return P.Branch(index, label=label)

    # ---- builders per item kind --------------------------------------
    def block(self, i: int, sec: A.Section, b: A.Block, defaults: dict[str, A.Node],
              nxt: P.Branch) -> P.Block:
        fields = effective(b, defaults)
        kw = self.args(b.method)
        for kind, f in fields.items():
            if kind in FIELD_PARAMS:
                kw.update(FIELD_PARAMS[kind](self, f))
        kw["detect"] = tuple(P.Window(f.name, self.num(f.start, "angle"), self.num(f.end, "angle"))
                             for f in b.fields if isinstance(f, A.DetectField))
        syntax = b.method.syntax
        for key, default in syntax.defaults.items():
            if key not in kw:
                kw[key] = (self.light.white + self.light.black) / 2 if default == S.MIDPOINT \
                    else default
        words = {arg.field: v for arg, v in written_args(syntax.args, b.method) if arg.choices}
        label = syntax.label.format_map({**{k: _short(v) for k, v in kw.items()}, **words})
        method = _build(PLAN_METHODS[b.method.kind], kw, label=label)
        pwm = fields.get("pwm_offset")
        correct = fields.get("correct")
        conds = tuple(
            PLAN_ENDS[c.kind](branch=self.branch(sec, c.branch) if c.branch is not None else None,
                              text=text.condition(c, with_branch=False), line=c.span.line,
                              **self.args(c))
            for c in conditions(b, defaults))
        speed = fields.get("speed")
        ramp = self.ramp(speed) if isinstance(speed, A.SpeedField) else None
        return P.Block(index=i, section=sec.name, name=b.name, method=method, ramp=ramp,
                       pwm_offset=self.num(pwm.value, "none") if isinstance(pwm, A.PwmOffsetField)
                       else 0.0,
                       corrections=tuple(correct.names) if isinstance(correct, A.CorrectField) else (),
                       conditions=conds, next=nxt, line=b.span.line)

    def ramp(self, f: A.SpeedField) -> P.SpeedRamp | None:
        if f.to is None or f.over is None:
            return None
        over, dim = self.values.scalar_of(f.over, ("length", "time"), "")
        assert over is not None, "validated values resolve"
        return P.SpeedRamp(to=self.num(f.to, "none"), over=over,
                           by="distance" if dim == "length" else "time")

    def decision(self, i: int, sec: A.Section, d: A.Decision, nxt: P.Branch) -> P.Decision:
        cases = tuple(P.Case(_expr(c.when), self.branch(sec, c.branch)) for c in d.cases)
        otherwise = self.branch(sec, d.otherwise) if d.otherwise is not None else nxt
        return P.Decision(index=i, section=sec.name, name=d.name, cases=cases, otherwise=otherwise,
                          line=d.span.line)

    def exit(self, i: int, sec: A.Section, s: A.Node) -> P.Exit:
        if isinstance(s, A.AbortStmt):
            return P.Exit(i, sec.name, P.Branch(P.ABORT, reason=s.reason, label="abort"), s.span.line)
        if isinstance(s, A.NextStmt):
            return P.Exit(i, sec.name, P.Branch(self.after[sec.name], label="next"), s.span.line)
        return P.Exit(i, sec.name, P.Branch(P.FINISH, label="finish"), s.span.line)


def _build(cls: type, kw: dict[str, Any], **extra: Any) -> Any:
    """An instance of a plan dataclass from the values it declares fields for."""
    names = {f.name for f in dataclasses.fields(cls)}
    return cls(**{k: v for k, v in kw.items() if k in names}, **extra)


def method_label(method: P.Method) -> str:
    """The method's label as the compiler writes it, from the plan's values (the mirror changes
    them): the label template of its kind, its numbers short, its chosen words as written."""
    syntax = method_syntax(method.kind)
    values = {f.name: getattr(method, f.name) for f in dataclasses.fields(method)}
    words = {}
    for arg in syntax.args:
        if arg.choices and isinstance(arg.plan, str):
            value = values.get(arg.plan or arg.field)
            if arg.to_plan:
                value = next(w for w, planned in arg.to_plan.items() if planned == value)
            words[arg.field] = value
    return syntax.label.format_map({**{k: _short(v) for k, v in values.items()}, **words})


def _short(v: object) -> str:
    """A number as the viewer shows it (at most one decimal, no trailing `.0`); words as they are."""
    if not isinstance(v, float):
        return str(v)
    out = f"{v:.1f}"
    return out[:-2] if out.endswith(".0") else ("0" if out == "-0" else out)


def _expr(e: A.Expr) -> P.Expr:
    if isinstance(e, A.ObsExpr):
        return P.Obs(e.name)
    if isinstance(e, A.NotExpr):
        return P.Not(_expr(e.operand))
    if isinstance(e, A.AndExpr):
        return P.And(_expr(e.left), _expr(e.right))
    assert isinstance(e, A.OrExpr)
    return P.Or(_expr(e.left), _expr(e.right))


def _gains(c: Compiler, f: A.GainsField) -> dict:
    return {"p": c.num(f.p, "none"), "d": c.num(f.d, "none"),
            "i": c.num(f.i, "none") if f.i is not None else 0.0}


def _target(c: Compiler, f: A.TargetField) -> dict:
    value, dim = c.values.scalar_of(f.value, ("none", "fraction"), "")
    assert value is not None, "validated values resolve"
    if dim == "fraction":
        light = c.light
        value = light.white + value * (light.black - light.white)
    return {"target": value}


FIELD_PARAMS: dict[str, Callable[[Compiler, Any], dict]] = {
    "speed": lambda c, f: {"speed": c.num(f.value, "none")},
    "gains": _gains,
    "target": _target,
    "tolerance": lambda c, f: {"tolerance_deg": c.num(f.value, "angle")},
    "range": lambda c, f: {"range_mm": c.num(f.value, "length")},
}


def compile_plan(checked: Checked) -> P.Plan:
    """The plan of a validated strategy; raises CompileError when it has errors."""
    return Compiler(checked).compile()
