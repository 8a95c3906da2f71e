"""Hover (aekrunner/lsp/hover.py) on the shipped strategies and on broken copies of them, and the
keywords' texts (aekrunner/lsp/keywords.py) kept in the reference's own words."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lsp_texts import SHIPPED, analysed, path_of, point, text_of, where

from aekrunner.dsl import ast as A
from aekrunner.dsl.grammar import keyword_terminals, parser
from aekrunner.lsp import keywords as K
from aekrunner.lsp.analysis import Context, analyse
from aekrunner.lsp.facts import area_text
from aekrunner.lsp.hover import hover

REFERENCE = Path(__file__).resolve().parents[2] / "docs" / "language.md"


def hover_at(name: str, pattern: str, nth: int = 0):
    a = analysed(name)
    h = hover(a, *where(a.text, pattern, nth))
    assert h is not None, pattern
    return h


# ---- constants ---------------------------------------------------------------------------------


def test_a_constant_use_gives_its_value_and_where_it_is_defined():
    a = analysed("out_2010.aek")
    line, column = where(a.text, r"speed\s+(FAST)")
    h = hover(a, line, column + 2)  # inside the name
    assert "const FAST = 80" in h.markdown
    assert "= `80`: a plain number" in h.markdown
    assert f"Defined at line {where(a.text, r'^const (FAST)')[0]}." in h.markdown
    assert (h.span.line, h.span.column, h.span.end_column) == (line, column, column + 4)


def test_a_length_and_a_point_are_given_in_canonical_units():
    h = hover_at("out_2010.aek", r"until distance (SEE_D1)")
    assert "= `200 mm`: a length" in h.markdown
    h = hover_at("out_2010.aek", r"^const (LOOP_POINT)")
    assert "const LOOP_POINT = map.loop" in h.markdown
    assert "= `(180 mm, 3414 mm)`: a point" in h.markdown


def test_a_constant_of_a_library_says_which_file_and_line(tmp_path):
    library = 'library "l"\n\n# the straights\nconst LONG = 2.4 m\n'
    (tmp_path / "lib.aek").write_text(library, encoding="utf-8")
    text = ('strategy "s"\nimport "lib.aek"\n\nsection start {\n  block "a" straight {\n'
            '    speed 50\n    until distance LONG -> finish\n  }\n}\n')
    a = analyse(str(tmp_path / "s.aek"), text, Context())
    h = hover(a, *where(text, r"distance (LONG)"))
    assert "const LONG = 2.4 m" in h.markdown
    assert "= `2400 mm`: a length" in h.markdown
    assert "Defined at lib.aek:4." in h.markdown


# ---- correction points -------------------------------------------------------------------------


def test_a_correction_name_gives_what_it_sets_and_its_area():
    h = hover_at("out_2010.aek", r"correct T1, (T2)")
    assert "- `heading` set to 180 deg" in h.markdown
    assert "- `y` set to 3530 mm" in h.markdown
    assert "- within rect (2450 mm, 3300 mm) .. (2550 mm, 3900 mm)" in h.markdown
    assert "`x`" not in h.markdown


def test_a_relative_correction_says_by_how_much():
    h = hover_at("out_2010.aek", r"^correction (E) ")
    assert "- `x` by +5 mm, added to the estimate" in h.markdown
    assert "- within rect (3780 mm, 1500 mm) .. (3820 mm, 1900 mm)" in h.markdown


def test_a_correction_from_the_map_gives_the_tables_values(tmp_path):
    text = ('strategy "s"\ncourse etrobo2010 out\n\ncorrection O from map\n\nsection start {\n'
            '  block "a" trace left {\n    speed 50\n    pd 1.0 5.0\n    target 600\n    correct O\n'
            '    until distance 1 m -> finish\n  }\n}\n')
    a = analyse(str(tmp_path / "s.aek"), text, Context())
    entry = a.places.table["O"]
    h = hover(a, *where(text, r"correct (O)"))
    assert "from the map's correction table" in h.markdown
    assert f"- within {area_text(entry.within)}" in h.markdown
    assert f"- `heading` set to {entry.heading:g} deg" in h.markdown


# ---- sections, blocks, decisions ---------------------------------------------------------------


def test_a_block_target_gives_the_blocks_method_speed_and_ends():
    h = hover_at("in_2010.aek", r'-> "(I線合流)"')
    assert '**block** "I線合流" of section `route_circle`' in h.markdown
    assert 'block "I線合流" trace left' in h.markdown
    assert "speed `20`" in h.markdown
    assert '- `distance 150 mm -> bottom."バンプ"`\n- `time 5 s -> abort "lost the line after the join"`' \
        in h.markdown


def test_a_blocks_ends_include_the_shared_guards_after_its_own():
    a = analysed("out_2010.aek")
    h = hover(a, *where(a.text, r'-> left_side\."(左直線)"'))
    guard = where(a.text, r"^  (until time 30 s)")[0]
    own = "- `area rect (0 mm, 400 mm) .. (700 mm, 800 mm)` (then the next item)"
    shared = f'- `time 30 s -> abort "lost the line or stuck"`, shared guard at line {guard}'
    assert f"{own}\n{shared}" in h.markdown
    assert "speed `FAST` (`FAST` = 80)" in h.markdown


def test_a_section_lists_its_blocks_in_order():
    a = analysed("out_2010.aek")
    h = hover(a, *where(a.text, r"-> (recover)\b"))
    section = next(s for s in a.strategy.items if isinstance(s, A.Section) and s.name == "recover")
    listed = re.findall(r"^\d+\. `(?:block|decide) \"([^\"]+)\"", h.markdown, re.M)
    assert listed == [b.name for b in section.items if isinstance(b, A.Block | A.Decision)]
    assert '`abort "could not find the line"`' in h.markdown


def test_a_decision_shows_its_cases():
    h = hover_at("in_2010.aek", r'decide "(エニグマデコード)"')
    assert "when p2 and p3 -> route_back" in h.markdown
    assert "otherwise -> recover" in h.markdown


def test_an_observation_gives_the_scan_window_that_defines_it():
    h = hover_at("in_2010.aek", r"when (p2) and p3")
    assert '`detect p2 from 70 deg to 120 deg` in block "衝立確認" (`scan right`) of section `enigma`' \
        in h.markdown


def test_a_profile_gives_its_fields():
    h = hover_at("robot_2010.aek", r"extends (sim)")
    assert "profile sim {\n  wheel_radius 40 mm\n  half_tread   70 mm" in h.markdown
    h = hover_at("robot_2010.aek", r"profile (real) extends")
    assert "which extends `sim`" in h.markdown and "k_i          -0.44721" in h.markdown


def test_a_builtin_profile_gives_its_figures():
    h = hover_at("spike_sample.aek", r"extends (spike_rehacks)")
    assert "the built-in profile `spike_rehacks`: `wheel_radius 28.5 mm`, `half_tread 56 mm`, " \
           "`drive direct`" in h.markdown and "`heading imu`" in h.markdown
    h = hover_at("spike_sample.aek", r"profile (robot) extends")
    assert "**profile** `robot`" in h.markdown and "which extends the built-in profile" in h.markdown


def test_a_map_place_gives_its_coordinates():
    h = hover_at("in_2010.aek", r'map\."(scan) point"')
    assert '**map."scan point"**: a point of the map `etrobo2010`, IN course' in h.markdown
    assert "`(1050 mm, 2250 mm)`" in h.markdown


# ---- keywords ------------------------------------------------------------------------------------


def test_a_keyword_gives_the_references_text():
    h = hover_at("out_2010.aek", r"trace left")
    assert "PD (or PID) line trace along one edge of the line" in h.markdown
    assert h.markdown.startswith("**`trace`** · method")
    h = hover_at("out_2010.aek", r"until (distance) \d")
    assert "`distance LENGTH`: the robot has travelled this far" in h.markdown
    assert (h.span.end_column - h.span.column) == len("distance")


def test_a_unit_gives_its_dimension():
    h = hover_at("out_2010.aek", r"= 200 (mm)")
    assert "| `mm` | length | 1 mm |" in h.markdown


def test_nothing_in_comments_strings_or_blanks():
    a = analysed("out_2010.aek")
    lines = a.text.split("\n")
    comment = next(i for i, x in enumerate(lines, 1) if x.startswith("#") and " distance" in x)
    assert hover(a, comment, lines[comment - 1].index(" distance") + 3) is None
    line, column = where(a.text, r'abort "lost the (line) or stuck"')
    assert hover(a, line, column) is None
    assert hover(a, lines.index("") + 1, 1) is None


def test_the_reference_links_are_plain_text_in_a_hover():
    h = hover_at("out_2010.aek", r"(scan|correct) ")
    assert "](" not in h.markdown


# ---- broken texts ------------------------------------------------------------------------------


def broken(name: str, pattern: str, replacement: str) -> tuple[str, str]:
    text = text_of(name)
    changed = re.sub(pattern, replacement, text, count=1, flags=re.M)
    assert changed != text
    return text, changed


def test_a_stale_analysis_still_gives_the_names_above_the_edit():
    _, text = broken("out_2010.aek", r"^(section garage \{)", r"\1\n  block \"x\" trace {")
    a = analyse(path_of("out_2010.aek"), text, Context(), previous=analysed("out_2010.aek"))
    assert a.stale
    h = hover(a, *where(text, r"speed\s+(FAST)"))
    assert h is not None and "= `80`: a plain number" in h.markdown
    h = hover(a, *where(text, r"correct T1, (T2)"))
    assert h is not None and "rect (2450 mm, 3300 mm) .. (2550 mm, 3900 mm)" in h.markdown


def test_a_stale_name_that_the_text_no_longer_has_gives_no_hover():
    _, text = broken("out_2010.aek", r"(?<=speed   )FAST$", "BOOM\n  }\n  block")  # now broken
    a = analyse(path_of("out_2010.aek"), text, Context(), previous=analysed("out_2010.aek"))
    assert a.stale
    assert hover(a, *where(text, r"speed   (BOOM)")) is None


@pytest.mark.parametrize(("pattern", "replacement"), [
    (r"(?<=speed   FAST)$", " {"),  # an unclosed brace
    (r"^(\s+)until \{", r"\1untl {"),  # a misspelt keyword
    (r"(?<=rect \(1500 mm, )3100 mm\) .. \(1950 mm, 3640 mm\)$", ""),  # a line cut in half
])
def test_keywords_still_hover_in_a_broken_copy(pattern, replacement):
    _, text = broken("out_2010.aek", pattern, replacement)
    a = analyse(path_of("out_2010.aek"), text, Context(), previous=analysed("out_2010.aek"))
    assert not a.loaded.ok
    h = hover(a, *where(text, r"(distance) 2900 mm"))
    assert h is not None and "`distance LENGTH`" in h.markdown


# ---- the keywords' texts -------------------------------------------------------------------------


def _sections(text: str) -> dict[str, str]:
    """Heading -> the text under it, up to the next heading (code blocks are not headings)."""
    out: dict[str, list[str]] = {}
    body: list[str] = []
    fence = False
    for line in text.split("\n"):
        fence ^= line.startswith("```")
        m = None if fence else re.match(r"#{1,6} (.+)", line)
        if m:
            body = out.setdefault(m.group(1).strip(), [])
        else:
            body.append(line)
    return {h: "\n".join(b) for h, b in out.items()}


def _flat(text: str) -> str:
    return " ".join(text.split())


REFERENCE_SECTIONS = _sections(REFERENCE.read_text(encoding="utf-8"))


@pytest.mark.parametrize("word", sorted(K.KEYWORDS))
def test_each_keywords_text_is_copied_from_its_section(word):
    entry = K.KEYWORDS[word]
    bodies = [REFERENCE_SECTIONS[h] for h in entry.headings]
    for part in entry.text.split("\n\n"):
        if part.startswith("|"):  # table rows: each one as a line of the reference's table
            for row in part.split("\n"):
                assert any(row in b.split("\n") for b in bodies), row
        else:
            assert any(_flat(part) in _flat(b) for b in bodies), part
    if not entry.text.startswith("|"):
        first = re.split(r"(?<=[.:])\s", _flat(entry.text), maxsplit=1)[0]
        assert first in _flat(REFERENCE.read_text(encoding="utf-8"))


def _first_terminals(rule: str) -> set[str]:
    """The terminals that can start `rule` in the grammar."""
    rules: dict[str, list] = {}
    for r in parser().rules:
        rules.setdefault(r.origin.name, []).append(r.expansion)
    out: set[str] = set()
    todo, seen = [rule], set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        for expansion in rules.get(name, []):
            if expansion:
                first = expansion[0]
                (out.add if first.is_term else todo.append)(first.name)
    return out


@pytest.mark.parametrize(("rule", "kind"), [
    ("method", K.METHOD), ("condition", K.END_CONDITION), ("block_field", K.BLOCK_FIELD),
    ("_item", K.DECLARATION), ("unit", K.UNIT), ("profile_key", K.PROFILE_KEY),
    ("strategy_decl", K.DECLARATION), ("library_decl", K.DECLARATION), ("course_decl", K.DECLARATION),
])
def test_every_keyword_of_the_grammar_of_these_kinds_has_an_entry(rule, kind):
    words = {t: w for w, t in keyword_terminals().items()}
    first = _first_terminals(rule)
    assert first, rule
    for terminal in first:
        assert words[terminal] in K.KEYWORDS, words[terminal]
        assert K.KEYWORDS[words[terminal]].kind == kind, words[terminal]


def test_every_section_item_keyword_has_an_entry():
    words = {t: w for w, t in keyword_terminals().items()}
    assert {words[t] for t in _first_terminals("_section_item")} <= set(K.KEYWORDS)


# ---- never raises ---------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(name=st.sampled_from(SHIPPED), cut=st.floats(0, 1), spots=st.lists(st.floats(0, 1), min_size=1,
                                                                            max_size=12))
def test_hover_never_raises_on_a_truncated_file(name, cut, spots):
    full = text_of(name)
    text = full[:int(len(full) * cut)]
    a = analyse(path_of(name), text, Context(), previous=analysed(name))
    for spot in spots:
        line, column = point(text, int(len(text) * spot))
        h = hover(a, line, column)
        if h is not None:
            assert h.markdown and h.span.line == line and h.span.column <= column <= h.span.end_column
