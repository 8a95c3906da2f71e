"""The messages of common mistakes: one error, at the mistake, with a hint that says what to write.

Each row makes one mistake in a shipped strategy and names the one diagnostic it must give: its
code, line (counted from the edit, so that the strategy may change above it) and column, the
text under its caret, and words of its summary and of its help line.
A new class of mistake is one more row.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import pytest
from shipped import standalone

from aekrunner.dsl.load import load

COURSES = Path(__file__).resolve().parents[2] / "courses"
OUT = "out_2010.aek"
IN = "in_2010.aek"

OUT_DEFAULTS = """defaults {
  pd     1.0 5.0  # was 0.6/15: D on the raw light saturates, pitch moves the reading
  target 50 %     # midway between the calibrated white and black
  # every block's guard: no block of a lap runs 30 s (the longest, the top straight, takes 13 s)
  until time 30 s -> abort "lost the line or stuck"
}
"""
OUT_END = 'abort "could not find the line"\n}\n'


class Mistake(NamedTuple):
    name: str
    edits: tuple[tuple[str, str], ...]  # (text, replacement), each made once, in order
    line: int  # counted from the line where the last edit starts (0: that line)
    column: int
    caret: str  # the text the diagnostic's span starts with
    code: str
    summary: str  # words of the summary
    help: str  # words of the help line
    course: str = OUT


def one(text: str, new: str) -> tuple[tuple[str, str], ...]:
    return ((text, new),)


MISTAKES = [
    Mistake("misspelt-profile-key", one("half_tread   81 mm", "half_traed   81 mm"), 0, 3,
            "half_traed", "E213", "unknown profile field `half_traed`", "did you mean `half_tread`?"),
    Mistake("misspelt-profile-key-after-a-preset",
            one("gains        rcx  #", "gains        rcx\n  gyro_ofset 3  #"), 1, 3,
            "gyro_ofset", "E213", "unknown profile field `gyro_ofset`", "did you mean `gyro_offset`?"),
    Mistake("unit-of-the-asked-dimension", one("distance 600 mm", "distance 600 mn"), 0, 24,
            "mn", "E101", "unexpected `mn`", "did you mean `mm`? `distance` is a length"),
    Mistake("unit-spelt-out", one("time 30 s -> abort", "time 30 sec -> abort"), 0, 17,
            "sec", "E101", "unexpected `sec`", "did you mean `s`? `time` is a time"),
    Mistake("unit-of-a-constant", one("const FAST       = 80", "const FAST       = 80 mn"), 0, 23,
            "mn", "E101", "unexpected `mn`", "did you mean `mm`?"),
    Mistake("unit-in-a-profile", one("wheel_radius 40.8 mm", "wheel_radius 40.8 mn"), 0, 21,
            "mn", "E101", "unexpected `mn`", "did you mean `mm`? `wheel_radius` is a length"),
    Mistake("unit-on-a-plain-number", one("speed 40\n    until {\n      distance 200 mm",
                                          "speed 40 mn\n    until {\n      distance 200 mm"),
            0, 14, "mn", "E101", "unexpected `mn`", "`speed` is a plain number"),
    Mistake("full-width-colon", one("speed 40\n    until {\n      distance 200 mm",
                                    "speed：40\n    until {\n      distance 200 mm"),
            0, 10, "：", "E102", "unexpected character `：`", "no `:` goes here: write `speed 40`"),
    Mistake("ascii-colon", one("speed 40\n    until {\n      distance 200 mm",
                               "speed: 40\n    until {\n      distance 200 mm"),
            0, 10, ":", "E102", "unexpected character `:`", "no `:` goes here: write `speed 40`"),
    Mistake("full-width-parenthesis", one("navigate to (4500 mm, 800 mm)",
                                          "navigate to （4500 mm, 800 mm)"),
            0, 32, "（", "E102", "unexpected character `（`", "write the ASCII `(`"),
    Mistake("unquoted-abort-reason", one('-> abort "fell on the seesaw"', "-> abort fell"), 0, 46,
            "fell", "E101", "unexpected `fell`", 'an abort reason is quoted: `-> abort "fell"`'),
    Mistake("unquoted-abort-reason-of-words", one('-> abort "fell on the seesaw"',
                                                  "-> abort fell on the seesaw"), 0, 46,
            "fell", "E101", "unexpected `fell`", 'quoted: `-> abort "fell on the seesaw"`'),
    Mistake("unquoted-abort-statement", one('abort "could not find the line"', "abort could not find it"),
            0, 9, "could", "E101", "unexpected `could`", 'quoted: `abort "could not find it"`'),
    Mistake("dash-in-a-name", one("section left_side {", "section left-side {"), 0, 9,
            "left-side", "E102", "names cannot contain `-`", "write `left_side`"),
    Mistake("misspelt-finish", one("until time 1 s -> finish", "until time 1 s -> finsh"), 0, 23,
            "finsh", "E204", "unknown section `finsh`", "did you mean `finish`?"),
    Mistake("misspelt-next", one("distance 200 mm -> next", "distance 200 mm -> nxet"), 0, 26,
            "nxet", "E204", "unknown section `nxet`", "did you mean `next`?"),
    Mistake("misspelt-abort", one('-> abort "stuck on the seesaw"', '-> abrot "stuck on the seesaw"'),
            0, 20, "abrot", "E101", "unexpected `abrot`", "did you mean `abort`?"),
    Mistake("number-with-two-points", one("pd    0.8 20.0", "pd    0.8.0 20.0"), 0, 11,
            "0.8.0", "E101", "malformed number `0.8.0`", "one decimal point"),
    Mistake("number-with-two-points-that-parses", one("pd    0.8 20.0", "pd    0.8.0"), 0, 11,
            "0.8.0", "E101", "malformed number `0.8.0`", "one decimal point"),
    Mistake("decimal-comma", one("speed 30\n    pd    0.8 10.0", "speed 0,8\n    pd    0.8 10.0"),
            0, 12, ",", "E101", "unexpected `,`", "the decimal point is `.`: write `0.8`"),
    Mistake("slash-comment", one("speed 40\n    until {\n      distance 200 mm",
                                 "speed 40 // note\n    until {\n      distance 200 mm"),
            0, 14, "//", "E102", "unexpected character `//`", "comments start with `#`: `# note`"),
    Mistake("long-slash-comment", one("speed 40\n    until {\n      distance 200 mm",
                                      "speed 40 // slower: the line is a tight curve here\n"
                                      "    until {\n      distance 200 mm"),
            0, 14, "// slower", "E102", "unexpected character `//`", "comments start with `#`"),
    Mistake("corner-brackets", one('block "停止" stop', "block 「停止」 stop"), 0, 9,
            "「停止」", "E102", "unexpected character `「`", 'ASCII `"`: `"停止"`'),
    Mistake("curly-quotes", one('block "停止" stop', "block “停止” stop"), 0, 9,
            "“停止”", "E102", "unexpected character `“`", 'ASCII `"`: `"停止"`'),
    Mistake("defaults-below-the-sections", ((OUT_DEFAULTS, ""), (OUT_END, OUT_END + OUT_DEFAULTS)),
            2, 1, "defaults", "E508", "this `defaults` comes after the blocks that need it",
            "move it above `section start`"),
    Mistake("misspelt-rect", one("const GARAGE       = rect", "const GARAGE       = rekt"), 0, 22,
            "rekt", "E101", "unexpected `rekt`", "did you mean `rect`?"),
    Mistake("misspelt-circle", one("area circle LOOP_STOP", "area circl LOOP_STOP"), 0, 12,
            "circl", "E101", "unexpected `circl`", "did you mean `circle`?"),
    Mistake("misspelt-not", one("when p3 and not p2", "when p3 and nto p2"), 0, 17,
            "nto", "E101", "unexpected `nto`", "did you mean `not`?", course=IN),
]


def mistaken(m: Mistake) -> str:
    return _edited(m)[0]


def _edited(m: Mistake) -> tuple[str, int]:
    """The text with the mistake made, and the line where its last edit starts."""
    text = standalone(m.course)  # loaded under its bare name: with its robot written in
    at = 0
    for old, new in m.edits:
        assert old in text, f"{m.name}: {old!r} is not in {m.course}"
        at = text.index(old)
        text = text.replace(old, new, 1)
    return text, text.count("\n", 0, at) + 1


@pytest.mark.parametrize("m", MISTAKES, ids=[m.name for m in MISTAKES])
def test_a_mistake_gives_one_error_at_its_place_with_a_hint(m: Mistake):
    text, first = _edited(m)
    diags = load(m.course, text).diagnostics
    assert len(diags) == 1, [(d.code, d.span and d.span.line, d.summary) for d in diags]
    (d,) = diags
    assert d.span is not None
    assert (d.code, d.span.line, d.span.column) == (m.code, first + m.line, m.column), d
    under = text.encode()[d.span.start_byte:d.span.end_byte].decode()
    assert under.startswith(m.caret), under
    assert m.summary in d.summary
    assert d.help is not None and m.help in d.help, d.help


def test_every_mistake_has_its_own_name():
    names = [m.name for m in MISTAKES]
    assert len(names) == len(set(names))


@pytest.mark.parametrize(("text", "new", "hint"), [
    ("until time 1000 ms", "untill time 1000 ms", "did you mean `until`?"),
    ('block "段差前停止"', 'blok "段差前停止"', "did you mean `block`?"),
    ("section stairs {", "sectoin stairs {", "did you mean `section`?"),
    ("pwm_offset 3", "pwm_offst 3", "did you mean `pwm_offset`?"),
], ids=["untill", "blok", "sectoin", "pwm_offst"])
def test_a_misspelt_keyword_where_a_keyword_goes_gets_a_did_you_mean(text, new, hint):
    diags = load(OUT, mistaken(Mistake("", one(text, new), 0, 0, "", "", "", ""))).diagnostics
    assert [d.help for d in diags] == [hint]


def test_the_hints_know_the_dimension_of_every_profile_key():
    from aekrunner.dsl.hints import FIELD_DIMENSIONS
    from aekrunner.dsl.validate import PROFILE_KEYS

    for key, (_, dim) in PROFILE_KEYS.items():
        if dim != "preset":
            assert FIELD_DIMENSIONS[key] == dim, key
