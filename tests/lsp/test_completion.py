"""Completion (aekrunner/lsp/completion.py, with expect.py reading the grammar) on the shipped
strategies, on broken copies of them, and on any truncated prefix of them."""

from __future__ import annotations

import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lsp_texts import SHIPPED, analysed, offset, path_of, point, text_of

from aekrunner.dsl import ast as A
from aekrunner.dsl import text as T
from aekrunner.dsl.grammar import drain_comments, keyword_terminals, parser
from aekrunner.dsl.units import UNITS
from aekrunner.dsl.validate import PRESETS
from aekrunner.lsp.analysis import Context, analyse
from aekrunner.lsp.completion import KINDS, complete, word_start
from aekrunner.lsp.expect import expected
from aekrunner.plan import BUILTIN_PROFILES

CONDITIONS = {"area", "distance", "time", "color", "step", "turned", "sonar", "pitch"}


def at_end(text: str, analysis=None, name: str = "out_2010.aek") -> list:
    """The completions with the cursor at the end of `text`, the editor's whole text."""
    a = analysis if analysis is not None else analysed(name)
    return complete(a, text, *point(text, len(text)))


def cut(name: str, pattern: str, nth: int = 0) -> str:
    """The shipped file's text up to the match of `pattern` (its group 1)."""
    text = text_of(name)
    return text[:offset(text, pattern, nth)]


def labels(items) -> list[str]:
    return [i.label for i in items]


def sections(name: str) -> dict[str, A.Section]:
    return {s.name: s for s in analysed(name).strategy.items if isinstance(s, A.Section)}


# ---- keywords ----------------------------------------------------------------------------------


def test_a_new_line_in_until_braces_gives_the_end_conditions():
    text = cut("out_2010.aek", r"until \{(\n)") + "\n      "
    items = at_end(text)
    assert set(labels(items)) == CONDITIONS
    assert {i.kind for i in items} == {"keyword"}
    assert next(i for i in items if i.label == "distance").detail == "end condition"


def test_the_word_being_typed_filters_case_and_width_folded():
    text = cut("out_2010.aek", r"until \{(\n)") + "\n      "
    assert labels(at_end(text + "DIS")) == ["distance"]
    assert labels(at_end(text + "ｔｕ")) == ["turned"]
    assert at_end(text + "zz") == []


def test_a_new_block_gives_the_methods():
    text = cut("out_2010.aek", r"^section garage \{(\n)") + '\n  block "新しい" '
    assert set(labels(at_end(text))) == {"trace", "navigate", "turn", "straight", "stop", "scan"}


# ---- names ---------------------------------------------------------------------------------------


def block_labels(name: str, text: str) -> set[str]:
    """How a branch at the end of `text` names each block: quoted in its own section, qualified
    in the others."""
    line = text.count("\n") + 1
    out = set()
    for s in sections(name).values():
        own = s.span.line <= line <= s.span.end_line
        out |= {T.quote(b.name) if own else f"{s.name}.{T.quote(b.name)}"
                for b in s.items if isinstance(b, A.Block | A.Decision)}
    return out


def test_a_branch_gives_the_sections_and_the_blocks():
    text = cut("out_2010.aek", r"time 8 s -> (recover)")
    by_kind: dict[str, set[str]] = {}
    for i in at_end(text):
        by_kind.setdefault(i.kind, set()).add(i.label)
    assert by_kind["section"] == set(sections("out_2010.aek"))
    assert by_kind["keyword"] == {"finish", "abort", "next"}
    assert by_kind["block"] == block_labels("out_2010.aek", text)
    assert any(label.startswith('"') for label in by_kind["block"])  # the own section's, unqualified


def test_a_typed_quote_or_name_narrows_the_blocks():
    text = cut("out_2010.aek", r"time 8 s -> (recover)")
    blocks = block_labels("out_2010.aek", text)
    assert set(labels(at_end(text + '"シー'))) == {b for b in blocks if b.split('"')[1].startswith("シー")}
    assert len(labels(at_end(text + '"シー'))) >= 2
    items = at_end(text + "left")
    assert {i.label for i in items} == {"left_side"} | {b for b in blocks if b.startswith("left_side.")}


def test_a_qualified_branch_gives_that_sections_blocks():
    text = cut("out_2010.aek", r'-> left_side\.(")')
    assert labels(at_end(text)) == [T.quote(b.name) for b in sections("out_2010.aek")["left_side"].items
                                    if isinstance(b, A.Block | A.Decision)]


def test_correct_gives_the_correction_points():
    names = [c.name for c in analysed("out_2010.aek").strategy.items if isinstance(c, A.Correction)]
    for text in (cut("out_2010.aek", r"correct (T1)"), cut("out_2010.aek", r"correct T1, (T2)")):
        items = at_end(text)
        assert labels(items) == names
        assert {i.kind for i in items} == {"correction"}
    assert next(i for i in at_end(cut("out_2010.aek", r"correct (T1)")) if i.label == "E").detail \
        == "x by 5 mm"


def test_a_value_gives_the_constants_with_their_values_and_the_maps_places():
    text = cut("out_2010.aek", r"navigate to (BOARD_AIM)")
    items = {i.label: i for i in at_end(text)}
    assert items["FAST"].detail == "80" and items["SEE_D1"].detail == "200 mm"
    assert items["LOOP_POINT"].detail == "(180 mm, 3414 mm)"
    assert items["map.loop"].kind == "place" and items["map.loop"].detail == "(180 mm, 3414 mm)"
    assert items['map."before the seesaw"'].insert_text == 'map."before the seesaw"'
    assert {"rect", "circle", "along", "map"} <= set(items)


def test_after_map_dot_the_places_alone():
    text = cut("in_2010.aek", r'map\.(")scan point"')
    items = at_end(text, name="in_2010.aek")
    assert '"scan point"' in labels(items) and "garage" in labels(items)
    assert {i.kind for i in items} == {"place"}
    assert labels(at_end(text + '"sc', name="in_2010.aek")) == ['"scan point"']


def test_extends_gives_the_profiles():
    text = cut("robot_2010.aek", r"extends (sim)")
    assert labels(at_end(text, name="robot_2010.aek")) == ["sim", "実機1号", "real", "nxt", "spike_rehacks"]


def test_a_decision_gives_the_observations():
    text = cut("in_2010.aek", r"when (p2) and p3")
    items = at_end(text, name="in_2010.aek")
    assert {i.label for i in items if i.kind == "observation"} == {"p2", "p3"}
    assert "not" in labels(items)


# ---- units ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(("typed", "units"), [
    ("speed 30 ", []),  # a plain number
    ("until distance 300 ", ["mm", "cm", "m"]),
    ("until turned 90 ", ["deg", "rad"]),
    ("until time 2 ", ["ms", "s"]),
    ("target 50 ", ["%"]),
    ("until color black for 3 ", []),  # a count
])
def test_after_a_number_the_units_of_its_dimension(typed, units):
    text = cut("out_2010.aek", r"^section garage \{(\n)") + '\n  block "x" trace left {\n    ' + typed
    items = at_end(text)
    assert [i.label for i in items if i.kind == "unit"] == units
    assert not any(i.label in UNITS for i in items if i.kind != "unit")


def test_a_unit_being_typed_after_a_number():
    head = cut("out_2010.aek", r"^section garage \{(\n)")
    text = head + '\n  block "x" trace left {\n    until distance 3 '
    assert labels(at_end(text + "m")) == ["mm", "m"]
    assert at_end(text[:-1] + "0") == []  # in the number itself


# ---- where nothing is offered ------------------------------------------------------------------


def test_nothing_in_a_comment_or_a_number():
    text = cut("out_2010.aek", r"^(# ---- constants)")
    assert at_end(text + "# distance") == []
    assert word_start("  speed 30", 11) is None
    assert word_start('  -> "ab', 9) == 6
    assert word_start("  until dis", 12) == 9


def test_without_an_analysis_only_the_grammar():
    text = cut("out_2010.aek", r"-> (recover)")
    items = complete(None, text, *point(text, len(text)))
    assert labels(items) == ["abort", "finish", "next"]


# ---- broken texts --------------------------------------------------------------------------------


BROKEN = [
    (r"(?<=speed   FAST)$", " {"),  # an unclosed brace
    (r"^(\s+)until \{", r"\1untl {"),  # a misspelt keyword
    (r"(?<=rect \(1500 mm, )3100 mm\) .. \(1950 mm, 3640 mm\)$", ""),  # a line cut in half
    (r"^(section seesaw) \{", r"\1"),  # a section's brace missing
]


@pytest.mark.parametrize(("pattern", "replacement"), BROKEN)
def test_a_syntax_error_earlier_does_not_stop_completion(pattern, replacement):
    full = text_of("out_2010.aek")
    text = re.sub(pattern, replacement, full, count=1, flags=re.M)
    assert text != full
    a = analyse(path_of("out_2010.aek"), text, Context(), previous=analysed("out_2010.aek"))
    assert not a.loaded.ok
    later = text[:offset(text, r"until \{(\n)", 3)] + "\n      "
    for analysis in (a, None):
        assert set(labels(complete(analysis, later, *point(later, len(later))))) == CONDITIONS
    branch = text[:offset(text, r"time 8 s -> (recover)")]
    assert "recover" in labels(complete(a, branch, *point(branch, len(branch))))


def test_a_mistake_in_the_same_block_is_read_past():
    head = cut("out_2010.aek", r"^section garage \{(\n)") + '\n  block "x" trace left {\n'
    for slip in ("    untl distance 300 ", "    spede 30\n    until distance 300 ",
                 "    until { distance 3 m\n    pd 1 2\n    until distance 300 "):
        assert [i.label for i in at_end(head + slip) if i.kind == "unit"] == ["mm", "cm", "m"], slip


# ---- the restart at a boundary -------------------------------------------------------------------


def _full_parse_accepts(text: str) -> frozenset[str]:
    ip = parser().parse_interactive(text)
    ip.exhaust_lexer()
    drain_comments()
    return frozenset(ip.accepts())


@settings(max_examples=80, deadline=None)
@given(name=st.sampled_from(SHIPPED), spot=st.floats(0, 1))
def test_restarting_at_a_boundary_takes_what_the_whole_parse_takes(name, spot):
    """On a text that parses, reading from the last boundary gives the parser the state that
    reading from the start gives it, as far as what it takes next."""
    text = text_of(name)
    starts = [m.start() for m in re.finditer(r"(?m)^[ \t]*\S|(?<=\s)\S", text)]
    end = starts[int(spot * (len(starts) - 1))]
    if "#" in text[text.rfind("\n", 0, end) + 1:end] or text.count('"', text.rfind("\n", 0, end), end) % 2:
        end = text.rfind("\n", 0, end) + 1  # not in a comment or a string: at its line's start
    assert expected(text, end).accepts == _full_parse_accepts(text[:end])


# ---- never raises, offers only what the file and the grammar have -----------------------------------


def _allowed(name: str) -> set[str]:
    a = analysed(name)
    words = {w for w in keyword_terminals() if re.fullmatch(r"(?!\d)\w+", w)} | set(UNITS)
    words |= {w for preset in PRESETS.values() for w in preset} | set(BUILTIN_PROFILES)
    secs = sections(name)
    out = words | set(secs)
    for s in secs.values():
        for b in s.items:
            if isinstance(b, A.Block | A.Decision):
                out |= {T.quote(b.name), f"{s.name}.{T.quote(b.name)}"}
    for node in a.strategy.walk():
        if isinstance(node, A.Const | A.Correction | A.Profile | A.DetectField):
            out.add(node.name)
    if a.places is not None:
        for place in [*a.places.points, *a.places.areas]:
            shown = place if re.fullmatch(r"(?!\d)\w+", place) else T.quote(place)
            out |= {shown, f"map.{shown}"}
    return out


@settings(max_examples=150, deadline=None)
@given(name=st.sampled_from(SHIPPED), cut_at=st.floats(0, 1), spots=st.lists(st.floats(0, 1), min_size=1,
                                                                               max_size=8),
       stale=st.booleans())
def test_completion_never_raises_and_offers_only_keywords_units_and_defined_names(name, cut_at, spots, stale):
    full = text_of(name)
    text = full[:int(len(full) * cut_at)]
    analysis = analysed(name) if stale else None
    allowed = _allowed(name)
    for spot in spots:
        line, column = point(text, int(len(text) * spot))
        for item in complete(analysis, text, line, column):
            assert item.kind in KINDS
            assert item.label in allowed, item
            assert item.insert_text == item.label


def test_extends_also_gives_the_builtin_profiles():
    text = 'strategy "s"\nprofile robot extends '
    items = complete(None, text, *point(text, len(text)))
    assert [(i.label, i.detail) for i in items] == [("nxt", "built in"), ("spike_rehacks", "built in")]


@pytest.mark.parametrize(("key", "words"), [("drive", ["balance", "direct"]), ("gains", ["nxt", "rcx"]),
                                            ("heading", ["odometry", "imu"])])
def test_a_preset_key_gives_its_words(key, words):
    text = f'strategy "s"\nprofile robot {{\n  wheel_radius 28 mm\n  {key} '
    items = complete(None, text, *point(text, len(text)))
    assert labels(items)[:len(words)] == words and {i.kind for i in items[:len(words)]} == {"preset"}


def test_a_corrections_heading_gives_no_presets():
    text = 'strategy "s"\ncorrection C {\n  heading '
    assert "imu" not in labels(complete(None, text, *point(text, len(text))))
