"""The fast path: Lark's stand-alone parser of the grammar, cached as a module of the user's.

It builds the tree that Lark's own parser with the basic lexer builds (the
same rules, tokens and positions), refuses what that parser refuses, is
generated once into the cache folder and then imported without Lark, and
gets made again when the cached module is damaged, stale or cannot be kept.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lark.exceptions import UnexpectedInput

from aekrunner.dsl import fastparse
from aekrunner.dsl.fastparse import Refused
from aekrunner.dsl.grammar import (
    build_lark,
    drain_comments,
    fast_parser,
    grammar_text,
    keyword_terminals,
)
from aekrunner.dsl.load import load

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = {p.name: p.read_text(encoding="utf-8") for p in sorted((ROOT / "courses").glob("*.aek"))}
LARK_BASIC = build_lark("basic")


def shape(node):
    """A tree as plain data: rule names, token types, texts and every position."""
    if isinstance(node, str):
        return ("token", node.type, str(node), node.start_pos, node.line, node.column,
                node.end_line, node.end_column, node.end_pos)
    m = node.meta
    where = () if m.empty else (m.start_pos, m.line, m.column, m.end_line, m.end_column, m.end_pos)
    return (node.data, where, [shape(c) for c in node.children])


def both(text: str):
    """(fast tree or None, Lark's tree or None): None where the parser refuses the text."""
    try:
        fast = shape(fast_parser().parse(text))
    except Refused:
        fast = None
    drain_comments()
    try:
        lark = shape(LARK_BASIC.parse(text))
    except UnexpectedInput:
        lark = None
    return fast, lark


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_a_shipped_strategy_parses_to_larks_own_tree(name):
    fast, lark = both(SHIPPED[name])
    assert fast is not None and fast == lark


def test_keywords_as_names_and_errors_are_refused_and_the_contextual_parser_takes_them():
    named = 'strategy "s"\nconst time = 5 s\nsection main { block "b" stop { until time time -> finish } }\n'
    assert both(named) == (None, None)
    assert load("named.aek", named).ok  # the contextual parser reads `time` as a name there
    assert both('strategy "s" $')[0] is None  # no token at all
    assert both('strategy "s" section {')[0] is None  # a token the parser does not take


def test_an_empty_text_is_refused_as_lark_refuses_it():
    assert both("") == (None, None)


WORDS = sorted(keyword_terminals()) + ["80", "-5", "0.8", '"b"', "x", "{", "}", "\n", "#c\n", "5 mm"]


@given(name=st.sampled_from(sorted(SHIPPED)), data=st.data())
@settings(max_examples=200, deadline=None)
def test_edited_strategies_parse_or_fail_as_with_lark(name, data):
    text = SHIPPED[name]
    i = data.draw(st.integers(0, len(text)))
    j = data.draw(st.integers(i, min(len(text), i + 30)))
    edit = " ".join(data.draw(st.lists(st.sampled_from(WORDS), max_size=4)))
    fast, lark = both(text[:i] + edit + text[j:])
    assert fast == lark


# ---- the cached module, in processes of their own -------------------------

PROBE = """
import json, sys
from aekrunner.common import load_strategy as load  # as the commands load: with the map's places
ok = load(sys.argv[1]).ok
print(json.dumps({"ok": ok, "lark": "lark" in sys.modules}))
"""


def _check(cache: Path, **env_extra: str) -> dict:
    env = {**os.environ, "XDG_CACHE_HOME": str(cache), "PYTHONDONTWRITEBYTECODE": "1", **env_extra}
    r = subprocess.run([sys.executable, "-c", PROBE, str(ROOT / "courses" / "out_2010.aek")],
                       capture_output=True, text=True, env=env, timeout=120, check=False)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.splitlines()[-1])


def _cached(cache: Path) -> list[Path]:
    return sorted((cache / "aekrunner").glob("aek_fastparse_*.py"))


def test_the_module_is_generated_once_with_its_bytecode_and_then_imported_without_lark(tmp_path):
    first = _check(tmp_path)
    assert first == {"ok": True, "lark": True}  # Lark generated the module
    (module,) = _cached(tmp_path)
    # compiled though the environment says not to write bytecode: else every start compiles it
    assert list((module.parent / "__pycache__").glob(module.stem + ".*.pyc"))
    assert _check(tmp_path) == {"ok": True, "lark": False}
    assert _cached(tmp_path) == [module]


@pytest.mark.parametrize("damage", ["truncated", "garbage", "stale key", "no bytecode"])
def test_a_damaged_or_stale_module_is_made_again(tmp_path, damage):
    _check(tmp_path)
    (module,) = _cached(tmp_path)
    text = module.read_text(encoding="utf-8")
    if damage == "truncated":
        module.write_text(text[: len(text) // 2], encoding="utf-8")
    elif damage == "garbage":
        module.write_bytes(b"\x00\xff not python")
    elif damage == "stale key":
        module.write_text(text.replace("AEK_KEY = ", "AEK_KEY = 'old' or "), encoding="utf-8")
    else:
        for pyc in (module.parent / "__pycache__").glob(module.stem + ".*.pyc"):
            pyc.unlink()
    again = _check(tmp_path)
    assert again["ok"]
    assert again["lark"] == (damage != "no bytecode")  # bytecode alone is remade without Lark
    assert "AEK_KEY = 'old'" not in module.read_text(encoding="utf-8")
    assert _check(tmp_path) == {"ok": True, "lark": False}


def test_a_cache_that_cannot_be_written_makes_the_module_in_memory(tmp_path, monkeypatch):
    def disk_full(path, source):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(fastparse, "_cache_path", lambda filename: tmp_path / filename)
    monkeypatch.setattr(fastparse, "_write", disk_full)
    grammar = repr(("test", grammar_text()))
    parser = fastparse.FastParser(fastparse._module(grammar, lambda: build_lark("basic")), [].append)
    text = SHIPPED["out_2010.aek"]
    assert shape(parser.parse(text)) == shape(LARK_BASIC.parse(text))
    assert list(tmp_path.iterdir()) == []  # nothing half-written
