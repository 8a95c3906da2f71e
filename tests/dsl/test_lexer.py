"""The fast path's one-regex lexer gives exactly the tokens of Lark's basic lexer.

Same types, texts and positions, the same comment tokens to the callback,
and the same place and position when no terminal matches: on every strategy
the repository has (courses, docs, test data) and on generated texts.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters

from aekrunner.dsl.grammar import build_lark, fast_parser, keyword_terminals
from aekrunner.dsl.lexer import NoTokenAt, OneRegexLexer

ROOT = Path(__file__).resolve().parents[2]
FENCE = re.compile(r"^```aek[-a-z]*\n(.*?)^```", re.M | re.S)
CORPUS = {str(p.relative_to(ROOT)): p.read_text(encoding="utf-8")
          for p in sorted([*ROOT.glob("courses/*.aek"), *ROOT.glob("tests/data/*.aek")])}
for _md in sorted(ROOT.glob("docs/**/*.md")):
    _text = _md.read_text(encoding="utf-8")
    for _m in FENCE.finditer(_text):
        CORPUS[f"{_md.relative_to(ROOT)}:{_text[:_m.start()].count(chr(10)) + 1}"] = _m.group(1)


def _fields(tok):
    return (tok.type, str(tok), tok.start_pos, tok.line, tok.column, tok.end_line,
            tok.end_column, tok.end_pos)


LARK_COMMENTS: list = []
LARK: Lark = build_lark("basic", lexer_callbacks={"COMMENT": LARK_COMMENTS.append})
OURS_COMMENTS: list = []
OURS = OneRegexLexer(LARK.lexer_conf.terminals, LARK.lexer_conf.ignore,
                     {"COMMENT": OURS_COMMENTS.append}, Token, LARK.lexer_conf.g_regex_flags)


def lexed(lex, comments: list, text: str):
    """(tokens, comment tokens, (position, line, column) of an unmatched character or None)."""
    comments.clear()
    tokens = []
    try:
        tokens.extend(_fields(t) for t in lex(text))
        failed = None
    except UnexpectedCharacters as exc:
        failed = (exc.pos_in_stream, exc.line, exc.column)
    except NoTokenAt as exc:
        failed = (exc.pos, exc.line, exc.column)
    return tokens, [_fields(t) for t in comments], failed


def same_as_lark(text: str):
    ours = lexed(OURS.lex, OURS_COMMENTS, text)
    assert ours == lexed(LARK.lex, LARK_COMMENTS, text)
    return ours


def test_the_corpus_has_the_docs_examples():
    assert len(CORPUS) > 100


@pytest.mark.parametrize("where", sorted(CORPUS))
def test_every_strategy_of_the_repository_lexes_as_lark_lexes_it(where):
    tokens, _, _ = same_as_lark(CORPUS[where])
    assert tokens


def test_keywords_names_numbers_comments_and_positions():
    text = 'strategy "x"\nconst speedx = -5.5e1 # note\n  section stop { }\n# end'
    tokens, comments, failed = same_as_lark(text)
    assert failed is None
    kinds = [t[0] for t in tokens]
    words = keyword_terminals()
    assert kinds[0] == words["strategy"] and kinds[1] == "STRING"
    assert tokens[3][:2] == ("IDENT", "speedx")  # a keyword's prefix does not split a name
    assert tokens[5][:2] == ("NUMBER", "-5.5e1")
    assert [c[1] for c in comments] == ["# note", "# end"]
    assert comments[1][3:5] == (4, 1)  # line 4, column 1


def test_an_unknown_character_fails_where_lark_fails():
    _, _, failed = same_as_lark('strategy "x"\nconst a = 5 $ 3\n')
    assert failed == (25, 2, 13)  # offset 25: line 2, column 13


def test_the_fast_parser_lexes_with_it():
    text = CORPUS["courses/out_2010.aek"]
    assert [_fields(t) for t in fast_parser().lex(text)] == lexed(LARK.lex, LARK_COMMENTS, text)[0]


WORDS = sorted(keyword_terminals()) + ["x", "_a1", "ブロック", "80", "-5", ".5", "1.", "1e3",
                                       '"s"', '"a\\"b"', "#c", "\n", " ", "\t", "\u3000", "$", "é"]


@given(st.lists(st.sampled_from(WORDS), max_size=40).map("".join))
@settings(max_examples=400, deadline=None)
def test_glued_words_lex_as_lark_lexes_them(text):
    same_as_lark(text)


@given(st.text(max_size=80))
@settings(max_examples=300, deadline=None)
def test_any_text_lexes_as_lark_lexes_it(text):
    same_as_lark(text)
