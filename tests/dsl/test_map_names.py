"""The map's names: `map.NAME` for a place of the strategy's map, `correction NAME from map`.

What is checked: each kind of place resolves to the map's own coordinates (read here from the
map, not retyped), a correction from the map takes the table's values with its own fields on
top, the plan is the one of the same strategy with the numbers written out, fmt round-trips
both forms, a typo gets a did-you-mean and a strategy without a map is told why, and a strategy
that names no place never reads the map.
"""

from __future__ import annotations

import dataclasses

import pytest

from aekrunner import plan as P
from aekrunner.common import MapRef, load_strategy
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.fmt import format_strategy
from aekrunner.field import RectArea

MAP = MapRef("etrobo2010").load()
HEAD = 'strategy "s"\ncourse etrobo2010 {side}\n'
BODY = ('section start {\n  block "a" navigate to %s {\n    speed 30\n    pd    1.0 1.0\n'
        '    until area %s -> finish\n  }\n}\n')


def loaded(text: str, side: str = "out"):
    return load_strategy("s.aek", HEAD.format(side=side) + text)


def block(text: str, side: str = "out") -> P.Block:
    item = loaded(text, side)
    assert item.ok, item.diagnostics
    b = compile_plan(item.checked).items[0]
    assert isinstance(b, P.Block)
    return b


def landmark(name: str):
    return next(lm.at for lm in MAP.landmarks if lm.name == name)


@pytest.mark.parametrize(("written", "side", "expected"), [
    ("map.loop", "out", lambda: landmark("loop")),
    ('map."scan point"', "in", lambda: landmark("scan point")),
    ('map."before the seesaw"', "out", lambda: next(m.center for m in MAP.markers
                                                     if m.name == "before the seesaw")),
    ("map.p2", "in", lambda: next(s.center for s in MAP.partitions.positions if s.name == "p2")),
    ("map.O", "out", lambda: next(c.at for c in MAP.corrections if c.name == "O")),
    ("map.start", "out", lambda: (MAP.courses["out"].start.x_mm, MAP.courses["out"].start.y_mm)),
])
def test_each_kind_of_place_is_the_maps_own_point(written, side, expected):
    b = block(BODY % (written, "circle (0 mm, 0 mm) r 10 mm"), side)
    assert (b.method.x, b.method.y) == tuple(float(v) for v in expected())


def test_the_garage_is_an_area_and_means_the_same_as_its_numbers():
    g = MAP.courses["out"].garage
    named = block(BODY % ("(3500 mm, 2010 mm)", "map.garage"))
    written = block(BODY % ("(3500 mm, 2010 mm)",
                            f"rect ({g.min[0]} mm, {g.min[1]} mm) .. ({g.max[0]} mm, {g.max[1]} mm)"))
    assert named.conditions[0].area == RectArea(g.min[0], g.min[1], g.max[0], g.max[1])
    assert dataclasses.replace(named.conditions[0], text="") == \
        dataclasses.replace(written.conditions[0], text="")


def test_a_correction_from_the_map_takes_the_table_and_its_own_fields_on_top():
    text = ("correction O from map\ncorrection B from map { x 187 mm }\ncorrection E from map\n"
            'section start {\n  block "a" trace left {\n    speed 50\n    pd    1.0 1.0\n'
            "    target 600\n    correct O, B, E\n    until distance 100 mm -> finish\n  }\n}\n")
    item = loaded(text)
    assert item.ok, item.diagnostics
    plan = compile_plan(item.checked)
    table = {c.name: c for c in MAP.corrections}
    o, b, e = plan.corrections["O"], plan.corrections["B"], plan.corrections["E"]
    assert (o.heading, o.y, o.x) == (P.Adjust(table["O"].heading_deg, False),
                                     P.Adjust(table["O"].y_mm, False), None)
    w = table["O"].within
    assert o.area == RectArea(w.min[0], w.min[1], w.max[0], w.max[1])
    assert b.x == P.Adjust(187.0, False) and b.heading == P.Adjust(table["B"].heading_deg, False)
    assert e.x == P.Adjust(table["E"].dx_mm, True)  # the table's nudge after the slope


def test_fmt_round_trips_map_names():
    text = (HEAD.format(side="out") + "\ncorrection O from map\ncorrection B from map { x 187 mm }\n\n"
            'const AIM  = map.loop\nconst MARK = map."before the seesaw"\n\n' + BODY % ("AIM", "map.garage"))
    item = load_strategy("s.aek", text)
    assert item.ok, item.diagnostics
    assert format_strategy(item.strategy) == text


@pytest.mark.parametrize(("text", "code", "words", "help"), [
    ("const A = map.lop\n", "E214", "has no place `lop` on the OUT course", "did you mean `loop`?"),
    ("const A = map.p1\n", "E214", "has no place `p1` on the OUT course", ""),  # an IN place
    ("correction Q from map\n", "E214", "correction table has no point `Q`", "its points are"),
    ("correction F from map\n", "E214", "correction table has no point `F`", ""),  # IN's
])
def test_a_name_the_map_does_not_have_is_one_error_with_a_hint(text, code, words, help):
    item = loaded(text + BODY % ("(100 mm, 100 mm)", "circle (0 mm, 0 mm) r 10 mm"))
    (d,) = item.diagnostics
    assert d.code == code and words in d.summary and help in (d.help or "")


def test_a_place_of_the_wrong_kind_says_what_it_is():
    item = loaded(BODY % ("map.garage", "map.loop"))
    found = sorted((d.code, d.summary) for d in item.diagnostics)
    assert [c for c, _ in found] == ["E302", "E302"]
    assert any("found an area" in s for _, s in found) and any("found a point" in s for _, s in found)


def test_a_strategy_that_names_no_place_never_reads_the_map():
    def refuse(strategy, path):
        raise AssertionError("the map was read")

    from aekrunner.dsl.load import load

    item = load("s.aek", HEAD.format(side="out") + BODY % ("(100 mm, 100 mm)", "circle (0 mm, 0 mm) r 10 mm")
                + "# map.loop in a comment\n", places=refuse)
    assert item.ok, item.diagnostics


def test_a_run_drives_to_the_named_place(tmp_path):
    from aekrunner.run.dryrun import dry_run

    item = loaded('section start {\n  block "a" navigate to map."line return" {\n    speed 30\n'
                  "    pd    1.0 1.0\n    until time 2 s -> finish\n  }\n}\n")
    assert item.ok, item.diagnostics
    run = dry_run(item, seed=1, time_limit_s=5)
    assert run.summary["result"] == "finished"


@pytest.mark.parametrize("word", ["map", "along"])
def test_a_constant_named_like_the_new_value_words_is_told_to_be_renamed(word):
    """`map` and `along` start a value: a constant of that name, valid before they existed, can
    no longer stand as a value, and the error says exactly what to change."""
    text = (f'strategy "s"\nconst {word} = 30\nsection s {{\n  block "a" straight {{\n'
            f"    speed {word}\n    until distance 10 mm -> finish\n  }}\n}}\n")
    first = load_strategy("s.aek", text).diagnostics[0]
    assert first.code == "E101" and first.span.line == 6
    assert first.help is not None and f"a constant named `{word}` cannot be used there: " \
        "rename the constant" in first.help
