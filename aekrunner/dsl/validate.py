"""Semantic checks: names, units, ranges, required fields and branch targets.

Checks are looked up in registries keyed by node kind (fields, conditions,
methods), so adding an end condition or a method means adding one entry here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from . import ast as A
from . import spec as S
from .diagnostics import Diagnostic, Related, Reporter
from .kinds import METHODS, method_syntax, written_args
from .places import Places, TableEntry
from .scope import DEFAULTABLE, METHOD_FIELDS, REPEATABLE, later_defaults, scoped
from .suggest import did_you_mean
from .symbols import Symbols, Values

# ---- what each method takes -------------------------------------------

METHOD_REQUIRED: dict[str, tuple[str, ...]] = {k: method_syntax(k).required for k in METHODS}
FIELD_WORDS = {"gains": "`pd`/`pid`", "detect": "`detect`"}
TARGET_WORDS = ("finish", "next", "abort")
"""The words that a branch may name instead of a section: a misspelt one looks like a section."""

PROFILE_KEYS: dict[str, tuple[int, str]] = {
    # key: (number of values, dimension or 'preset')
    "wheel_radius": (1, "length"),
    "half_tread": (1, "length"),
    "drive": (1, "preset"),
    "gains": (1, "preset"),
    "k_f": (4, "none"),
    "k_i": (1, "none"),
    "k_thetadot": (1, "none"),
    "k_phidot": (1, "none"),
    "a_d": (1, "none"),
    "a_r": (1, "none"),
    "gyro_offset": (1, "none"),
    "battery": (1, "none"),
    "heading": (1, "preset"),
}
LENGTH_RANGES_MM = {"wheel_radius": (1.0, 1000.0), "half_tread": (1.0, 1000.0)}
"""What a robot's wheel and tread can be: a length near zero divides the odometry by nothing."""
PRESETS = {"drive": ("balance", "direct"), "gains": ("nxt", "rcx"), "heading": ("odometry", "imu")}
"""The words of `drive` and `gains`: the runtime's balancer.MIXERS and balancer.PRESETS
(tests/test_kinds.py checks that they agree)."""
HUE_KEYS = ("red", "yellow", "green", "blue")
"""The `light` keys that take a hue range: the colours the colour sensor tells by hue."""
HUE_EXAMPLE = {"red": "330 deg .. 20 deg", "yellow": "35 deg .. 75 deg",
               "green": "80 deg .. 170 deg", "blue": "180 deg .. 260 deg"}
LEAST_KEYS = ("saturation", "brightness")
"""The `light` keys of a hue's least saturation and brightness, in percent."""


def light_percent(values, v: A.Value, what: str) -> float | None:
    """A percentage written `35 %` or `35`, in percent."""
    got, dim = values.scalar_of(v, ("fraction", "none"), what)
    if got is None:
        return None
    return round(got * 100.0, 9) if dim == "fraction" else got


GAINS_FIT_MM = {"nxt": (29.6, 34.6), "rcx": (38.2, 45.7)}
"""The wheel radii, in mm, that each `gains` preset fits (lint rule L019): the runtime's
balancer.PRESET_TYRES, derived from Yamamoto's design in runtime/lqr.py (tests/test_kinds.py
checks that they agree)."""


@dataclass
class Checked:
    """The result of validation: the AST, its symbol tables and the diagnostics."""

    strategy: A.Strategy
    symbols: Symbols
    diagnostics: list[Diagnostic]

    @property
    def ok(self) -> bool:
        return not any(d.is_error for d in self.diagnostics)


def field_name(f: A.Node) -> str:
    return FIELD_WORDS.get(f.kind, f"`{f.kind}`")


class Validator:
    """Walks a strategy once for declarations and once for uses."""

    def __init__(self, strategy: A.Strategy) -> None:
        self.s = strategy
        self.rep = Reporter()
        self.syms = Symbols()
        self.values = Values(self.syms, self.rep)
        self.later = later_defaults(strategy)
        # id(defaults) -> (the defaults, the blocks before it that lack a field it gives)
        self.too_late: dict[int, tuple[A.Defaults, list[tuple[A.Section, A.Block, str]]]] = {}
        self.chain_ends: set[int] = set()  # id() of the profiles whose `extends` chain ends

    # ---- pass 1: declarations ------------------------------------------
    def declare(self) -> None:
        seen_light = None
        for item in self.s.items:
            if isinstance(item, A.Const):
                self._unique(self.syms.consts, item.name, item, "constant")
            elif isinstance(item, A.Profile):
                self._unique(self.syms.profiles, item.name, item, "profile")
            elif isinstance(item, A.Correction):
                self._unique(self.syms.corrections, item.name, item, "correction point")
            elif isinstance(item, A.Light):
                if seen_light is not None:
                    self.rep.fail("E208", item, "light calibration is given twice",
                                  detail=f"the first is at line {seen_light.span.line}")
                else:
                    seen_light = self.syms.light = item
            elif isinstance(item, (A.Section, A.Defaults)) and self.s.library:
                what = f"section `{item.name}`" if isinstance(item, A.Section) else "`defaults`"
                self.rep.fail("E706", item, f"a library holds definitions only, not a {what}",
                              help="move it into the strategy that imports the library; a "
                                   "library holds const, profile, light, correction and import")
            elif isinstance(item, A.Section):
                if item.name in self.syms.sections:
                    first = self.syms.sections[item.name]
                    self.rep.fail("E202", item.name_span, f"section `{item.name}` is defined twice",
                                  detail=f"the first is at line {first.span.line}",
                                  related=(Related(span=first.name_span, message="first defined here"),))
                    continue
                self.syms.sections[item.name] = item
                table = self.syms.items[item.name] = {}
                for sub in item.items:
                    if isinstance(sub, (A.Block, A.Decision)):
                        if sub.name in table:
                            first_sub = table[sub.name]
                            self.rep.fail("E203", sub.name_span,
                                          f"`{sub.name}` is defined twice in section `{item.name}`",
                                          detail=f"the first is at line {first_sub.span.line}",
                                          related=(Related(span=first_sub.name_span,
                                                           message="first defined here"),))
                        else:
                            table[sub.name] = sub
                    if isinstance(sub, A.Block):
                        for f in sub.fields:
                            if isinstance(f, A.DetectField) and f.name not in self.syms.observations:
                                self.syms.observations[f.name] = f
        if not self.syms.sections and not self.s.library:
            self.rep.fail("E506", self.s.span, "the strategy has no section",
                          help="add `section start { block ... }`")

    def _unique(self, table: dict, name: str, node: A.Node, what: str) -> None:
        if name in table:
            self.rep.fail("E208", node, f"{what} `{name}` is defined twice",
                          detail=f"the first is at line {table[name].span.line}",
                          related=(Related(span=table[name].span, message="first defined here"),))
        else:
            table[name] = node

    # ---- pass 2: uses --------------------------------------------------
    def check(self) -> None:
        for sec, item, defaults in scoped(self.s):
            if sec is None:
                CHECK_ITEM[item.kind](self, item)
            elif isinstance(item, A.Defaults):
                self.check_defaults(item, sec)
            elif isinstance(item, A.Block):
                self.check_block(sec, item, defaults)
            elif isinstance(item, A.Decision):
                self.check_decision(sec, item)
            elif isinstance(item, A.NextStmt):
                self.check_next(sec, item)
        self.report_too_late()

    def report_too_late(self) -> None:
        """One error for each `defaults` written below the blocks that needed its fields."""
        for d, lacking in self.too_late.values():
            sec, first, need = lacking[0]
            more = len({id(b) for _, b, _ in lacking}) - 1
            detail = (f"`{first.method.kind}` block `{first.name}` (line {first.span.line}) needs "
                      f"{FIELD_WORDS.get(need, f'`{need}`')}" + (f", and {more} more blocks lack "
                      "what it gives" if more else ""))
            if any(sub is d for sub in sec.items):
                help_ = (f"a `defaults` in a section applies to the blocks after it: move it above "
                         f"block `{first.name}` (line {first.span.line})")
            else:
                help_ = (f"a top-level `defaults` applies to the sections after it: move it above "
                         f"`section {sec.name}` (line {sec.span.line})")
            self.rep.fail("E508", d, "this `defaults` comes after the blocks that need it",
                          detail=detail, help=help_)

    def _given_too_late(self, sec: A.Section, b: A.Block, need: str) -> bool:
        """Whether a `defaults` below ``b`` in its scope gives ``need``: then that `defaults` is
        the mistake, reported once for all such blocks (``report_too_late``)."""
        d = self.later.get(id(b), {}).get(need)
        if d is None:
            return False
        self.too_late.setdefault(id(d), (d, []))[1].append((sec, b, need))
        return True

    def check_const(self, c: A.Const) -> None:
        self.values.const(A.Ref.model_construct(span=c.span, name=c.name))

    def check_profile(self, p: A.Profile) -> None:
        if p.base is not None:
            self._check_extends(p, p.base)
        seen: dict[str, A.ProfileField] = {}
        for f in p.fields:
            self._once(seen, f.key, f, f"`{f.key}`")
            count, dim = PROFILE_KEYS[f.key]
            values = self._own_values(f)
            if values is None:
                continue
            if len(values) != count:
                self.rep.fail("E402", f, f"`{f.key}` takes {count} value{'s' if count > 1 else ''}, "
                              f"found {len(values)}")
                continue
            if dim == "preset":
                self.values.preset(values[0], PRESETS[f.key], f"`{f.key}`")
                continue
            nums = [self.values.scalar(v, dim, f"`{f.key}`") for v in values]
            if f.key in LENGTH_RANGES_MM and nums[0] is not None:
                shortest, longest = LENGTH_RANGES_MM[f.key]
                if not shortest <= nums[0] <= longest:
                    self.rep.fail("E401", f.values[0], f"`{f.key}` must be from {shortest:g} mm "
                                  f"to {longest:g} mm (a robot's wheel and tread)")
                continue
            lo_hi = {"battery": (0, None), "a_d": (0, 1), "a_r": (0, 1)}.get(f.key)
            if lo_hi and nums[0] is not None:
                lo, hi = lo_hi
                if nums[0] <= lo or (hi is not None and nums[0] >= hi):
                    bound = f"greater than {lo}" + (f" and less than {hi}" if hi is not None else "")
                    self.rep.fail("E401", f.values[0], f"`{f.key}` must be {bound}")

    def _check_extends(self, p: A.Profile, base: str) -> None:
        """E210 for a profile that extends an unknown profile, or whose chain of `extends` runs
        into a loop (reported with the chain up to where it comes round).

        Why: the profiles whose chains are known to end are remembered (``self.chain_ends``), so
        that a chain of thousands of profiles is walked once in all rather than once per profile.
        """
        profiles = self.syms.profiles
        if base not in profiles:
            from ..plan import BUILTIN_PROFILES  # here: `aek check` of most strategies needs no plan
            if base not in BUILTIN_PROFILES:
                self.rep.fail("E210", p.base_span, f"unknown profile `{base}`",
                              help=did_you_mean(base, [*profiles, *BUILTIN_PROFILES]))
            return
        registered = profiles.get(p.name) is p  # else a duplicate, whose name is another's
        if registered and id(p) in self.chain_ends:
            return
        chain, names, walked, cur = [p.name], {p.name}, [p], p
        while cur.base is not None and cur.base in profiles:
            if cur.base in names:
                self.rep.fail("E210", p.base_span, f"profile `{p.name}` extends itself through "
                              + " -> ".join(chain + [cur.base]))
                return
            cur = profiles[cur.base]
            if registered and id(cur) in self.chain_ends:
                break
            chain.append(cur.name)
            names.add(cur.name)
            walked.append(cur)
        self.chain_ends.update(id(q) for q in walked if profiles.get(q.name) is q)

    def _own_values(self, f: A.ProfileField) -> tuple[A.Value, ...] | None:
        """The values of ``f`` up to a misspelt key or unit among them, which is reported; None
        when nothing more of the field is to be checked.

        Why: a value may be a name (a constant, a preset word), so `wheel_radius 40 mm` followed
        by the misspelt `half_traed 81 mm` parses as one field of three values, and
        `wheel_radius 40 mn` as one of two. A name after the first value that is no constant is
        taken for the unit it was meant to be when it follows a number and looks like one, and for
        a key when it starts a line or looks like one; the values after a key are its own.
        """
        if len(f.values) == PROFILE_KEYS[f.key][0]:
            return f.values
        for k, v in enumerate(f.values[1:], 1):
            if not isinstance(v, A.Ref) or v.name in self.syms.consts:
                continue
            if self._misspelt_unit(f, f.values[k - 1], v):
                return None
            hint = did_you_mean(v.name, PROFILE_KEYS)
            if hint or v.span.line > f.span.line:
                self.rep.fail("E213", v, f"unknown profile field `{v.name}`",
                              help=hint or "a profile takes " + ", ".join(f"`{key}`" for key in PROFILE_KEYS))
                return f.values[:k]
        return f.values

    def _misspelt_unit(self, f: A.ProfileField, before: A.Value, v: A.Ref) -> bool:
        """Reports ``v`` as a misspelt unit when it follows a number without one, on its line, and
        looks like a unit (E101, as the same slip is after a condition's number)."""
        from .hints import Asked, unit_hint  # only for a field that went wrong

        dim = PROFILE_KEYS[f.key][1]
        if not isinstance(before, A.Number) or before.unit is not None or dim == "preset" \
                or v.span.line != before.span.line:
            return False
        hint = unit_hint(v.name, Asked(dim, f"`{f.key}`"))
        if hint is None:
            return False
        self.rep.fail("E101", v, f"unexpected `{v.name}`: expected a unit", help=hint)
        return True

    def check_light(self, light: A.Light) -> None:
        seen: dict[str, A.LightField] = {}
        levels: dict[str, float] = {}
        for f in light.fields:
            self._once(seen, f.key, f, f"`{f.key}`")
            if f.key in HUE_KEYS or f.to is not None:
                self._check_hue_field(f)
                continue
            if f.key in LEAST_KEYS:
                least = light_percent(self.values, f.value, f"`{f.key}`")
                if least is not None and not 0 <= least <= 100:
                    self.rep.fail("E401", f.value, f"`{f.key}` must be from 0 % to 100 %, "
                                  f"found {least:g} %")
                continue
            v = self.values.scalar(f.value, "none", f"`{f.key}`")
            if v is None:
                continue
            if f.key == "smoothing":
                if v != int(v) or not 1 <= v <= 100:
                    self.rep.fail("E401", f.value, "`smoothing` is a number of samples from 1 to 100")
            elif v < 0:
                self.rep.fail("E401", f.value, f"the `{f.key}` reading cannot be negative")
            else:
                levels[f.key] = v
        if "white" in levels and "black" in levels:
            w, b = levels["white"], levels["black"]
            if w == b:
                self.rep.fail("E401", seen["black"].value, "white and black read the same: "
                              "the sensor could not tell the line from the floor")
            elif "gray" in levels and not min(w, b) < levels["gray"] < max(w, b):
                self.rep.fail("E401", seen["gray"].value, "gray must read between white and black")

    def _check_hue_field(self, f: A.LightField) -> None:
        """A colour's hue range, `red 330 deg .. 20 deg`: two angles from 0 to 360 degrees."""
        if f.key not in HUE_KEYS:
            assert f.to is not None
            self.rep.fail("E402", f.to, f"`{f.key}` takes one value, not a range",
                          help=f"write `{f.key}` with one value; a range `A .. B` is for the "
                               f"colours {', '.join(HUE_KEYS)}")
            return
        if f.to is None:
            self.rep.fail("E402", f, f"`{f.key}` takes a hue range, such as "
                          f"`{f.key} {HUE_EXAMPLE[f.key]}`",
                          help="give the least and the greatest hue of the colour, in degrees")
            return
        for end in (f.value, f.to):
            hue = self.values.scalar(end, "angle", f"the hue of `{f.key}`")
            if hue is not None and not 0 <= hue <= 360:
                self.rep.fail("E401", end, f"a hue is from 0 deg to 360 deg, found {hue:g} deg",
                              help="a range that passes red runs through 0: `330 deg .. 20 deg`")

    def check_correction(self, c: A.Correction) -> None:
        entry = self.table_entry(c) if c.from_map else None
        if c.from_map and entry is None:
            return  # reported: no map, or no such point in its table
        seen: dict[str, A.Node] = {}
        for f in c.fields:
            if isinstance(f, A.CorrectionWithin):
                self._once(seen, "within", f, "`within`")
                self.values.area(f.area)
            else:
                self._once(seen, f.key, f, f"`{f.key}`")
                dim = "angle" if f.key == "heading" else "length"
                self.values.scalar(f.value, dim, f"`{f.key}`")
        given = set(seen)
        if entry is not None:  # what the map's table gives counts as given; own fields replace it
            given |= {"within"} | {k for k in ("heading", "x", "y")
                                   if getattr(entry, k) is not None or getattr(entry, "d" + k) is not None}
        if "within" not in given:
            self.rep.fail("E504", c, f"correction point `{c.name}` needs `within AREA`: "
                          "the place where it applies")
        if not given - {"within"}:
            self.rep.fail("E504", c, f"correction point `{c.name}` sets nothing: "
                          "give `heading`, `x` or `y`")

    def table_entry(self, c: A.Correction) -> TableEntry | None:
        """The map's correction table entry that `correction NAME from map` takes, reported
        when there is no map or no such entry."""
        places = self.syms.places
        if not isinstance(places, Places):
            why = places if isinstance(places, str) else "no map is known here"
            self.rep.fail("E215", c, f"correction point `{c.name}` takes its values from the map, "
                          f"but {why}", help="name the map with a `course` line directly after "
                                             "`strategy`")
            return None
        entry = places.table.get(c.name)
        if entry is None:
            names = sorted(places.table)
            self.rep.fail("E214", c, f"the map `{places.map}`'s correction table has no point "
                          f"`{c.name}` on the {places.side.upper()} course",
                          help=did_you_mean(c.name, names)
                          or f"its points are {', '.join(f'`{n}`' for n in names)}")
        return entry

    def check_defaults(self, d: A.Defaults, sec: A.Section | None = None) -> None:
        for f in d.fields:
            if f.kind not in DEFAULTABLE:
                self.rep.fail("E503", f, f"{field_name(f)} cannot be a default",
                              help="defaults take speed, pd/pid, target, pwm_offset, tolerance, "
                                   "range and until")
                continue
            if isinstance(f, A.UntilField) and sec is None:
                self.check_shared_guard(f)
                continue
            FIELD_CHECKS[f.kind](self, f, sec)

    def check_shared_guard(self, f: A.UntilField) -> None:
        """A top-level `until`: its branches are taken from blocks of every later section, so they
        must name a place the same from each: `abort`, `finish`, a section, a block with its
        section."""
        for c in f.conditions:
            check_args(self, c)
            t = c.branch
            if isinstance(t, A.NextTarget) or (isinstance(t, A.BlockTarget) and t.section is None):
                what = "`-> next`" if isinstance(t, A.NextTarget) else f"block `{t.name}`"
                self.rep.fail("E503", t, f"a top-level `defaults` cannot branch to {what}: its "
                              "conditions end blocks of every later section, and from each it "
                              "would mean another place",
                              help="branch to `abort`, `finish` or a section, or name the block "
                                   "with its section (`-> sec.\"block\"`), or put the `until` in "
                                   "a section's `defaults`")
                continue
            self.check_target(None, t)  # type: ignore[arg-type]  # no section is needed here

    def check_block(self, sec: A.Section, b: A.Block, defaults: dict[str, A.Node]) -> None:
        method = b.method.kind
        check_args(self, b.method)
        allowed = METHOD_FIELDS[method]
        seen: dict[str, A.Node] = {}
        for f in b.fields:
            if f.kind not in REPEATABLE:
                self._once(seen, f.kind, f, field_name(f))
            if f.kind not in allowed:
                self.rep.fail("E503", f, f"{field_name(f)} does not apply to a `{method}` block",
                              help=f"a `{method}` block takes "
                              + ", ".join(sorted(FIELD_WORDS.get(k, f"`{k}`") for k in allowed)))
                continue
            FIELD_CHECKS[f.kind](self, f, sec)
        have = set(seen) | {k for k in defaults if k in allowed}
        speed = seen.get("speed") or (defaults.get("speed") if "speed" in allowed else None)
        if isinstance(speed, A.SpeedField) and method_syntax(method).motion == "turning" \
                and ramp_dimension(Values(self.syms, Reporter()), speed) == "length":
            self.rep.fail("E503", speed.over or speed, f"a ramp over a length does not apply to a "
                          f"`{method}` block: it turns on the spot and drives no length",
                          help="give the ramp a time, such as `over 2 s`")
        for need in METHOD_REQUIRED[method]:
            if need not in have and not self._given_too_late(sec, b, need):
                self.rep.fail("E501", b.name_span, f"`{method}` block `{b.name}` needs "
                              f"{FIELD_WORDS.get(need, f'`{need}`')}",
                              help="add it to the block, or to a `defaults` above it")
        if method == "trace" and "target" not in have and not self._light_midpoint() \
                and not self._given_too_late(sec, b, "target"):
            self.rep.fail("E501", b.name_span, f"`trace` block `{b.name}` needs `target`",
                          help="give `target`, or calibrate `light { white ... black ... }` "
                               "so that the midpoint is used")
        until = seen.get("until")
        assert until is None or isinstance(until, A.UntilField)  # seen maps a kind to its field
        if method != "turn" and (until is None or not until.conditions):
            self.rep.fail("E502", b.name_span, f"block `{b.name}` has no end condition",
                          help="add `until ...`, e.g. `until distance 500 mm` (only `turn` blocks "
                               "end by themselves, when the heading is reached)")

    def _light_midpoint(self) -> bool:
        light = self.syms.light
        keys = {f.key for f in light.fields} if light else set()
        return {"white", "black"} <= keys

    def check_decision(self, sec: A.Section, d: A.Decision) -> None:
        if not d.cases:
            self.rep.fail("E505", d.name_span, f"decision `{d.name}` has no `when` case")
        for case in d.cases:
            self.check_expr(case.when)
            self.check_target(sec, case.branch)
        if d.otherwise is not None:
            self.check_target(sec, d.otherwise)

    def check_expr(self, e: A.Expr) -> None:
        stack = [e]
        while stack:
            e = stack.pop()
            if isinstance(e, A.ObsExpr):
                if e.name not in self.syms.observations:
                    self.rep.fail("E209", e, f"unknown observation `{e.name}`",
                                  help=did_you_mean(e.name, self.syms.observations)
                                  or "observations are named by `detect NAME from A to B` in a scan block")
            elif isinstance(e, A.NotExpr):
                stack.append(e.operand)
            else:
                stack.extend((e.right, e.left))

    def check_next(self, sec: A.Section, node: A.NextTarget | A.NextStmt) -> None:
        """`next` (a target or a statement) needs a section after this one."""
        last = [i for i in self.s.items if isinstance(i, A.Section)][-1]
        if sec is last:
            written = "-> next" if isinstance(node, A.NextTarget) else "next"
            self.rep.fail("E204", node, f"`{written}`: section `{sec.name}` is the last section, "
                                        "there is no next one",
                          help="write `finish` to end the run here, or move the section")

    def check_target(self, sec: A.Section, t: A.Target | None) -> None:
        if t is None or isinstance(t, (A.FinishTarget, A.AbortTarget)):
            return
        if isinstance(t, A.NextTarget):
            self.check_next(sec, t)
            return
        sections, items = self.syms.sections, self.syms.items
        if isinstance(t, A.SectionTarget):
            if t.section not in sections:
                self.rep.fail("E204", t, f"unknown section `{t.section}`",
                              help=did_you_mean(t.section, [*sections, *TARGET_WORDS]))
            return
        if t.section is not None:
            if t.section not in sections:
                self.rep.fail("E204", t, f"unknown section `{t.section}`",
                              help=did_you_mean(t.section, sections))
            elif t.name not in items.get(t.section, {}):
                self.rep.fail("E205", t, f"section `{t.section}` has no block `{t.name}`",
                              help=did_you_mean(t.name, items.get(t.section, {})))
            return
        if t.name in items.get(sec.name, {}):
            return
        owners = [name for name, table in items.items() if t.name in table]
        if len(owners) > 1:
            self.rep.fail("E206", t, f"`{t.name}` is a block of several sections: "
                          + ", ".join(f"`{o}`" for o in owners),
                          help=f'name the section: `-> {owners[0]}."{t.name}"`')
        elif not owners:
            every = {n for table in items.values() for n in table}
            self.rep.fail("E205", t, f"unknown block `{t.name}`", help=did_you_mean(t.name, every))

    def _once(self, seen: dict, key: str, node: A.Node, words: str) -> None:
        if key in seen:
            extra = " (put all conditions in one `until { ... }`)" if key == "until" else ""
            self.rep.fail("E211", node, f"{words} is given twice{extra}",
                          detail=f"the first is at line {seen[key].span.line}")
        else:
            seen[key] = node


# ---- per-field checks ---------------------------------------------------


def _range(v: Validator, node: A.Value, value: float | None, lo: float | None, hi: float | None,
           what: str, *, open_lo: bool = False) -> None:
    if value is None:
        return
    if (lo is not None and (value < lo or (open_lo and value == lo))) or (hi is not None and value > hi):
        if lo is not None and hi is not None:
            text = f"greater than {lo:g} and at most {hi:g}" if open_lo else f"from {lo:g} to {hi:g}"
        elif lo is not None:
            text = f"greater than {lo:g}" if open_lo else f"at least {lo:g}"
        else:
            text = f"at most {hi:g}"
        v.rep.fail("E401", node, f"{what} must be {text}, found {value:g}")


def _speed(v: Validator, f: A.SpeedField, _sec) -> None:
    _range(v, f.value, v.values.scalar(f.value, "none", "`speed`"), -100, 100, "`speed`")
    if f.to is None or f.over is None:
        return
    _range(v, f.to, v.values.scalar(f.to, "none", "the ramp's end speed"), -100, 100,
           "the ramp's end speed")
    over, _ = v.values.scalar_of(f.over, ("length", "time"), "the ramp's `over`")
    if over is not None and over <= 0:
        v.rep.fail("E401", f.over, "a ramp's `over` must be above 0",
                   help="give the length or the time over which the speed changes, such as "
                        "`over 300 mm` or `over 2 s`")


def ramp_dimension(v: Values, f: A.SpeedField) -> str | None:
    """"length" or "time" for a ramp, None for a plain speed (or an `over` of neither)."""
    if f.to is None or f.over is None:
        return None
    value, dim = v.scalar_of(f.over, ("length", "time"), "the ramp's `over`")
    return dim if value is not None else None


def _gains(v: Validator, f: A.GainsField, _sec) -> None:
    for name, g in (("P", f.p), ("I", f.i), ("D", f.d)):
        if g is not None:
            _range(v, g, v.values.scalar(g, "none", f"the {name} gain"), 0, None, f"the {name} gain")


def _target(v: Validator, f: A.TargetField, _sec) -> None:
    value, dim = v.values.scalar_of(f.value, ("none", "fraction"), "`target`")
    if dim == "fraction":
        if value is not None and not 0 <= value <= 1:
            v.rep.fail("E401", f.value, f"`target` must be from 0 % (white) to 100 % (black), "
                       f"found {value * 100:g} %")
    else:
        _range(v, f.value, value, 0, None, "the light `target`")


def _pwm_offset(v: Validator, f: A.PwmOffsetField, _sec) -> None:
    _range(v, f.value, v.values.scalar(f.value, "none", "`pwm_offset`"), -100, 100, "`pwm_offset`")


def _tolerance(v: Validator, f: A.ToleranceField, _sec) -> None:
    _range(v, f.value, v.values.scalar(f.value, "angle", "`tolerance`"), 0, 180, "`tolerance`",
           open_lo=True)


def _sonar_range(v: Validator, f: A.RangeField, _sec) -> None:
    _range(v, f.value, v.values.scalar(f.value, "length", "`range`"), 0, 2550, "`range` (mm)",
           open_lo=True)


def _detect(v: Validator, f: A.DetectField, _sec) -> None:
    a = v.values.scalar(f.start, "angle", "the start angle")
    b = v.values.scalar(f.end, "angle", "the end angle")
    _range(v, f.start, a, -360, 360, "the start angle (deg)")
    _range(v, f.end, b, -360, 360, "the end angle (deg)")
    if a is not None and b is not None and a >= b:
        v.rep.fail("E401", f, f"`detect {f.name}` must go from the smaller angle to the larger",
                   suggestion=f"detect {f.name} from {b:g} deg to {a:g} deg")


def _correct(v: Validator, f: A.CorrectField, _sec) -> None:
    for name, span in zip(f.names, f.name_spans):
        if name not in v.syms.corrections:
            v.rep.fail("E207", span, f"unknown correction point `{name}`",
                       help=did_you_mean(name, v.syms.corrections) or "declare it with `correction`")


def _until(v: Validator, f: A.UntilField, sec) -> None:
    for c in f.conditions:
        check_args(v, c)
        v.check_target(sec, c.branch)


FIELD_CHECKS: dict[str, Callable] = {
    "speed": _speed,
    "gains": _gains,
    "target": _target,
    "pwm_offset": _pwm_offset,
    "tolerance": _tolerance,
    "range": _sonar_range,
    "detect": _detect,
    "correct": _correct,
    "until": _until,
}

# ---- conditions and methods: checked from their declarations -------------


def check_args(v: Validator, node: A.ConditionNode | A.MethodNode) -> None:
    """Each written argument of a condition or method against its declared dimension and range."""
    for arg, value in written_args(node.syntax.args, node):
        if arg.choices:
            continue
        if arg.dim == S.AREA:
            v.values.area(value)
        elif arg.dim == S.POINT:
            v.values.point(value)
        elif arg.dim == S.COUNT:
            n = v.values.scalar(value, "none", arg.what)
            if n is not None and (n != int(n) or n < 1):
                v.rep.fail("E401", value, f"`{arg.word or arg.field}` counts samples: "
                           "a whole number of at least 1")
        else:
            x = v.values.scalar(value, arg.dim, arg.what)
            if arg.check is not None:
                c = arg.check
                _range(v, value, x, c.lo, c.hi, c.what, open_lo=c.open_lo)


CHECK_ITEM: dict[str, Callable] = {
    "const": Validator.check_const,
    "profile": Validator.check_profile,
    "light": Validator.check_light,
    "correction": Validator.check_correction,
    "defaults": Validator.check_defaults,
    "section": lambda v, s: None,  # its items come one by one from `scoped`
    "import": lambda v, i: None,  # resolved before validation (dsl/imports.py)
}


def validate(strategy: A.Strategy, places: Places | str | None = None) -> Checked:
    """The strategy checked; ``places``: its map's named places, or why there are none (only
    needed by a strategy that uses them, dsl/places.py)."""
    v = Validator(strategy)
    v.syms.places = places
    v.declare()
    v.check()
    return Checked(strategy, v.syms, v.rep.diagnostics)
