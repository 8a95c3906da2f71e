"""Text -> AST. Lark's output becomes our AST here, and its errors become diagnostics in ``recover``.

The fast path is one Lark LALR parse and one transform. Only a file with a
syntax error takes the slower recovering path, which reports every mistake.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from . import ast as A
from .diagnostics import Diagnostic, Reporter
from .fastparse import Refused
from .grammar import drain_comments, fast_parser, parser
from .kinds import CONDITIONS, METHODS, node_fields, option_field
from .positions import Positions

if TYPE_CHECKING:
    from lark import Token, Tree

MAX_DEPTH = 64
"""Deepest nesting of the parse tree that we accept (normal files stay under 12)."""

MAX_BYTES = 2 * 1024 * 1024
"""Largest file we parse; a strategy of 10,000 lines is about 300 KiB."""


@dataclass
class ParseResult:
    strategy: A.Strategy | None
    diagnostics: list[Diagnostic] = field(default_factory=list)
    names_map: bool = False  # it names a place of its map (`map.X`, `along`, `from map`)

    @property
    def ok(self) -> bool:
        return self.strategy is not None and not any(d.is_error for d in self.diagnostics)


def _unquote(tok: Token) -> str:
    body = str(tok)[1:-1]
    if "\\" not in body:
        return body
    out, it = [], iter(body)
    for ch in it:
        out.append(next(it, "\\") if ch == "\\" else ch)
    return "".join(out)


def _is_token(value: object) -> bool:
    """A token of either parser (each has its own class), not a plain string a rule made."""
    return isinstance(value, str) and hasattr(value, "type")


_FILL: dict[type, dict] = {}


def _c(cls, **kw):
    """``cls.model_construct(**kw)``: builds a node without validation, the grammar guarantees its shape.

    Each class's defaults are computed once and passed in with the fields, so
    pydantic does not compute them again for every node. ``model_construct``
    fills ``__dict__`` in field declaration order, so JSON output keeps that order.
    """
    fill = _FILL.get(cls)
    if fill is None:
        fill = _FILL[cls] = {name: f.default for name, f in cls.model_fields.items() if not f.is_required()}
    return cls.model_construct(**{**fill, **kw}) if fill else cls.model_construct(**kw)


class BuildAst:
    """One method per grammar rule, named exactly after it, called with the rule's meta and children.

    ``transform`` walks the tree itself: a table of bound methods is a good deal
    faster than Lark's ``Transformer``, which looks each method up and wraps it
    again for every tree, and visits every token too.
    """

    def __init__(self, pos: Positions, comments: tuple[A.Comment, ...] = ()) -> None:
        self.pos = pos
        self.comments = comments
        self.names_map = False  # set by the nodes that name the map's places

    def transform(self, tree: Tree):
        calls: dict[str, Callable[..., Any]] = {}

        def walk(node: Tree):
            fn = calls.get(node.data)
            if fn is None:
                fn = calls[node.data] = getattr(self, node.data, None) or self._declared(node.data)
            return fn(node.meta, *[c if isinstance(c, str) else walk(c) for c in node.children])

        return walk(tree)

    def _s(self, meta) -> A.Span:
        return self.pos.meta(meta)

    # ---- header -------------------------------------------------------
    def start(self, meta, header, *rest):
        name, library = header
        course = rest[0] if rest and isinstance(rest[0], A.CourseRef) else None
        items = rest[1:] if course is not None else rest
        return _c(A.Strategy, span=self._s(meta), name=name, library=library, course=course,
                  items=tuple(items), comments=self.comments)

    def strategy_decl(self, meta, name):
        return _unquote(name), False

    def library_decl(self, meta, name):
        return _unquote(name), True

    def import_decl(self, meta, path):
        return _c(A.Import, span=self._s(meta), path=_unquote(path))

    def course_decl(self, meta, map_ref, side):
        is_path = map_ref.type == "STRING"
        return _c(A.CourseRef, span=self._s(meta), map=_unquote(map_ref) if is_path else str(map_ref),
                  is_path=is_path, side=side)

    def side(self, meta, tok):
        return str(tok)

    # ---- declarations -------------------------------------------------
    def const_decl(self, meta, name, value):
        return _c(A.Const, span=self._s(meta), name=str(name), value=value)

    def extends(self, meta, name):
        return name

    def profile_decl(self, meta, name, *rest):
        base = rest[0] if rest and _is_token(rest[0]) else None
        fields = rest[1:] if base is not None else rest
        return _c(A.Profile, span=self._s(meta), name=str(name), base=str(base) if base else None,
                  base_span=self.pos.token(base) if base else None, fields=tuple(fields))

    def profile_field(self, meta, key, *values):
        return _c(A.ProfileField, span=self._s(meta), key=key, values=tuple(values))

    def profile_key(self, meta, tok):
        return str(tok)

    light_key = profile_key
    correction_key = profile_key
    unit = profile_key

    def light_decl(self, meta, *fields):
        return _c(A.Light, span=self._s(meta), fields=tuple(fields))

    def light_field(self, meta, key, value, to=None):
        return _c(A.LightField, span=self._s(meta), key=key, value=value, to=to)

    def correction_decl(self, meta, name, *fields):
        return _c(A.Correction, span=self._s(meta), name=str(name), fields=tuple(fields))

    def correction_from_map(self, meta, name, *fields):
        self.names_map = True
        return _c(A.Correction, span=self._s(meta), name=str(name), fields=tuple(fields),
                  from_map=True)

    def correction_abs(self, meta, key, value):
        return _c(A.CorrectionField, span=self._s(meta), key=key, value=value, relative=False)

    def correction_rel(self, meta, key, value):
        return _c(A.CorrectionField, span=self._s(meta), key=key, value=value, relative=True)

    def correction_within(self, meta, area):
        return _c(A.CorrectionWithin, span=self._s(meta), area=area)

    def defaults_decl(self, meta, *fields):
        return _c(A.Defaults, span=self._s(meta), fields=tuple(fields))

    # ---- sections -----------------------------------------------------
    def section_decl(self, meta, name, *items):
        return _c(A.Section, span=self._s(meta), name=str(name), name_span=self.pos.token(name),
                  items=tuple(items))

    def finish_stmt(self, meta):
        return _c(A.FinishStmt, span=self._s(meta))

    def next_stmt(self, meta):
        return _c(A.NextStmt, span=self._s(meta))

    def abort_stmt(self, meta, reason=None):
        return _c(A.AbortStmt, span=self._s(meta), reason=_unquote(reason) if reason else None)

    def block(self, meta, name, method, *fields):
        return _c(A.Block, span=self._s(meta), name=_unquote(name), name_span=self.pos.token(name),
                  method=method, fields=tuple(fields))

    # ---- block fields -------------------------------------------------
    def f_speed(self, meta, v, to=None, over=None):
        return _c(A.SpeedField, span=self._s(meta), value=v, to=to, over=over)

    def f_pd(self, meta, p, d):
        return _c(A.GainsField, span=self._s(meta), p=p, d=d, i=None)

    def f_pid(self, meta, p, i, d):
        return _c(A.GainsField, span=self._s(meta), p=p, d=d, i=i)

    def f_target(self, meta, v):
        return _c(A.TargetField, span=self._s(meta), value=v)

    def f_pwm_offset(self, meta, v):
        return _c(A.PwmOffsetField, span=self._s(meta), value=v)

    def f_tolerance(self, meta, v):
        return _c(A.ToleranceField, span=self._s(meta), value=v)

    def f_range(self, meta, v):
        return _c(A.RangeField, span=self._s(meta), value=v)

    def f_detect(self, meta, name, start, end):
        return _c(A.DetectField, span=self._s(meta), name=str(name), start=start, end=end)

    def f_correct(self, meta, *names):
        return _c(A.CorrectField, span=self._s(meta), names=tuple(str(n) for n in names),
                  name_spans=tuple(self.pos.token(n) for n in names))

    def f_until(self, meta, *conditions):
        return _c(A.UntilField, span=self._s(meta), conditions=tuple(conditions))

    # ---- end conditions and methods: built from their declarations -----
    def _declared(self, rule: str):
        """The builder of a rule generated from a declared kind (see kinds.py): `c_KIND` and
        `m_KIND` build the node, `o_WORD_FIELD` an optional argument, `w_FIELD` a chosen word."""
        prefix, name = rule[:2], rule[2:]
        if prefix == "c_":
            cond = CONDITIONS[name]

            def condition(meta, *children):
                kw, branch = node_fields(cond.syntax.args, list(children))
                return _c(cond, span=self._s(meta), branch=branch, **kw)
            return condition
        if prefix == "m_":
            method = METHODS[name]

            def drive(meta, *children):
                kw, _ = node_fields(method.syntax.args, list(children))
                return _c(method, span=self._s(meta), **kw)
            return drive
        if prefix == "o_":
            field = option_field(rule)
            return lambda meta, value: (field, value)
        if prefix == "w_":
            return lambda meta, word: str(word)
        raise AttributeError(f"no builder for grammar rule {rule!r}")

    # ---- decisions ----------------------------------------------------
    def decision(self, meta, name, *rest):
        cases = tuple(r for r in rest if isinstance(r, A.Case))
        otherwise = next((r[1] for r in rest if isinstance(r, tuple)), None)
        return _c(A.Decision, span=self._s(meta), name=_unquote(name), name_span=self.pos.token(name),
                  cases=cases, otherwise=otherwise)

    def case(self, meta, when, branch):
        return _c(A.Case, span=self._s(meta), when=when, branch=branch)

    def otherwise(self, meta, branch):
        return ("otherwise", branch)

    def e_or(self, meta, left, right):
        return _c(A.OrExpr, span=self._s(meta), left=left, right=right)

    def e_and(self, meta, left, right):
        return _c(A.AndExpr, span=self._s(meta), left=left, right=right)

    def e_not(self, meta, operand):
        return _c(A.NotExpr, span=self._s(meta), operand=operand)

    def e_obs(self, meta, name):
        return _c(A.ObsExpr, span=self._s(meta), name=str(name))

    # ---- targets ------------------------------------------------------
    def branch(self, meta, target):
        return target

    def t_section(self, meta, name):
        return _c(A.SectionTarget, span=self._s(meta), section=str(name))

    def t_block(self, meta, name):
        return _c(A.BlockTarget, span=self._s(meta), name=_unquote(name), section=None)

    def t_qualified(self, meta, section, name):
        return _c(A.BlockTarget, span=self._s(meta), name=_unquote(name), section=str(section))

    def t_finish(self, meta):
        return _c(A.FinishTarget, span=self._s(meta))

    def t_abort(self, meta, reason=None):
        return _c(A.AbortTarget, span=self._s(meta), reason=_unquote(reason) if reason else None)

    def t_next(self, meta):
        return _c(A.NextTarget, span=self._s(meta))

    # ---- values -------------------------------------------------------
    def v_number(self, meta, num, unit=None):
        return _c(A.Number, span=self._s(meta), text=str(num), unit=unit)

    def v_ref(self, meta, name):
        return _c(A.Ref, span=self._s(meta), name=str(name))

    def point(self, meta, x, y):
        return _c(A.Point, span=self._s(meta), x=x, y=y)

    def v_rect(self, meta, a, b):
        return _c(A.Rect, span=self._s(meta), a=a, b=b)

    def v_rotated_rect(self, meta, a, b, angle):
        return _c(A.Rect, span=self._s(meta), a=a, b=b, rotated=angle)

    def v_along(self, meta, start, end, wide=None):
        self.names_map = True
        return _c(A.Along, span=self._s(meta), start=start, end=end, wide=wide)

    def v_circle(self, meta, center, radius):
        return _c(A.Circle, span=self._s(meta), center=center, radius=radius)

    def v_map(self, meta, name):
        self.names_map = True
        return _c(A.MapName, span=self._s(meta),
                  name=_unquote(name) if name.type == "STRING" else str(name))


def _too_deep(tree: Tree) -> tuple[Tree, str] | None:
    """The first subtree nested deeper than MAX_DEPTH, found without recursion, and what makes it
    deep: "nesting", or the operator of the `or`/`and` chain that most of the depth is (each
    operator of a chain is one level of the tree, though the text shows no nesting)."""
    stack: list[tuple[Tree, int, int, int, str]] = [(tree, 1, 1, 0, "nesting")]
    while stack:
        node, depth, chain, longest, why = stack.pop()  # longest chain on the path, its operator
        if depth > MAX_DEPTH:
            return node, why if longest * 2 > depth else "nesting"
        for c in node.children:
            if not isinstance(c, str):  # a subtree, not a token
                run = chain + 1 if c.data == node.data else 1
                op = _CHAINS.get(c.data)
                if op and run > longest:
                    stack.append((c, depth + 1, run, run, op))
                else:
                    stack.append((c, depth + 1, run, longest, why))
    return None


_CHAINS = {"e_or": "or", "e_and": "and"}


_LONE_CR = re.compile(r"\r(?!\n)")


_SECOND_POINT = re.compile(r"\.[0-9]*\.[0-9]")
"""Text that may hold a number with two decimal points; only then are the numbers looked at."""


def _malformed_number(tree: Tree, text: str) -> bool:
    """Whether a number goes on with a second decimal point (`pd 0.8.0`).

    Why: the lexer reads `0.8.0` as the two numbers `0.8` and `.0`, and where a field takes two
    values that parses; the recovering parse reports it as the one mistake it is.
    """
    from .hints import malformed_number_end

    tokens: list[Any] = [c for sub in tree.iter_subtrees() for c in sub.children if _is_token(c)]
    return any(malformed_number_end(text, tok) is not None for tok in tokens if tok.type == "NUMBER")


def parse_text(text: str, file: str = "<string>") -> ParseResult:
    """Parses a whole strategy, returning its AST or every syntax error in it.

    The garbage collector is paused meanwhile: parsing only allocates (the
    parse tree, then the AST) and frees nothing cyclic, and the collector's
    passes over the growing heap otherwise cost as much as the parse itself.
    """
    import gc  # built in, so this costs nothing; kept out of the module's start-up imports

    paused = gc.isenabled()
    gc.disable()
    try:
        return _parse(text, file)
    finally:
        if paused:
            gc.enable()


def _parse(text: str, file: str) -> ParseResult:
    if "\r" in text:
        # lone CRs (classic Mac line ends) are line breaks like \n and \r\n, not blank space that
        # runs every line into one comment; one character for another keeps every offset
        text = _LONE_CR.sub("\n", text)
    pos = Positions(text, file)
    drain_comments()
    if text.startswith("\ufeff"):
        text = " " + text[1:]  # a byte-order mark reads as blank space, keeping columns
    try:
        tree = fast_parser().parse(text)
    except Refused:  # a keyword used as a name, or a syntax error
        from lark.exceptions import UnexpectedInput

        drain_comments()
        try:
            tree = parser().parse(text)
        except UnexpectedInput:
            from .recover import syntax_errors

            return ParseResult(None, syntax_errors(text, pos))
    if _SECOND_POINT.search(text) and _malformed_number(tree, text):
        from .recover import syntax_errors

        return ParseResult(None, syntax_errors(text, pos))
    found = _too_deep(tree)
    if found is not None:
        deep, why = found
        rep = Reporter()
        where = pos.meta(deep.meta) if not deep.meta.empty else None
        if why == "nesting":
            rep.fail("E105", where, f"nesting is deeper than {MAX_DEPTH} levels",
                     help="write the expression or value more flatly")
        else:
            rep.fail("E105", where, f"too many terms joined by `{why}`: each one is a level, "
                     f"and the language takes at most {MAX_DEPTH}",
                     help="split the condition into several `when` cases or decisions")
        return ParseResult(None, rep.diagnostics)
    comments = tuple(
        _c(A.Comment, span=pos.token(t), text=str(t).rstrip(),
           own_line=not text[t.start_pos - t.column + 1:t.start_pos].strip())
        for t in drain_comments())
    build = BuildAst(pos, comments)
    return ParseResult(build.transform(tree), names_map=build.names_map)
