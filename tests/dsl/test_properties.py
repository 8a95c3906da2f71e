"""Property tests: no input ever raises, and the exit code always agrees with the diagnostics."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aekrunner.cli import main
from aekrunner.dsl import ast as A
from aekrunner.dsl.grammar import keyword_terminals
from aekrunner.dsl.load import load

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = {p.name: p.read_text(encoding="utf-8") for p in sorted((ROOT / "courses").glob("*.aek"))}
WORDS = sorted(keyword_terminals()) + ["80", "-5", "0.8", '"ブロック"', "FAST", "\n", "  ", "#c\n", "5 mm"]

token_soup = st.lists(st.sampled_from(WORDS), max_size=60).map(" ".join)
any_text = st.text(max_size=300)
settings.register_profile("aek", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("aek")


def consistent(loaded) -> None:
    errors = [d for d in loaded.diagnostics if d.is_error]
    if loaded.strategy is None:
        assert errors, "a file that did not parse must say why"
    for d in loaded.diagnostics:
        assert d.code and d.summary
        if d.span is not None:
            assert d.span.line >= 1 and d.span.column >= 1


@given(st.one_of(any_text, token_soup, token_soup.map(lambda t: 'strategy "x"\n' + t)))
@settings(max_examples=300)
def test_random_text_never_raises(text):
    consistent(load("r.aek", text))


@given(name=st.sampled_from(sorted(SHIPPED)), data=st.data())
@settings(max_examples=150)
def test_random_edits_of_shipped_files_never_raise(name, data):
    text = SHIPPED[name]
    i = data.draw(st.integers(0, len(text)))
    j = data.draw(st.integers(i, min(len(text), i + 40)))
    insert = data.draw(st.one_of(st.text(max_size=8), st.sampled_from(WORDS)))
    consistent(load(name, text[:i] + insert + text[j:]))


@given(name=st.sampled_from(sorted(n for n, t in SHIPPED.items() if "\nsection " in t)),
       data=st.data())
@settings(max_examples=60)
def test_truncated_shipped_files_exit_1_with_a_diagnostic(name, data, tmp_path_factory):
    text = SHIPPED[name]
    last = text.index("{", text.rindex("\nsection "))  # inside the last section, nothing closes it
    cut = data.draw(st.integers(last + 1, text.rindex("}")))
    f = tmp_path_factory.mktemp("cut") / name
    f.write_text(text[:cut], encoding="utf-8")
    loaded = load(str(f))
    assert any(d.is_error for d in loaded.diagnostics)
    assert main(["check", "-q", str(f)]) == 1


@given(name=st.sampled_from(sorted(SHIPPED)), data=st.data())
@settings(max_examples=60)
def test_a_stray_character_is_found_where_it_is(name, data):
    text = SHIPPED[name]
    lines = text.splitlines(keepends=True)
    candidates = [n for n, ln in enumerate(lines) if ln.strip() and "#" not in ln and '"' not in ln]
    n = data.draw(st.sampled_from(candidates))
    body = lines[n].rstrip("\n")
    col = data.draw(st.sampled_from([len(body) - len(body.lstrip()), len(body.rstrip())]))
    lines[n] = lines[n][:col] + " @ " + lines[n][col:]
    loaded = load(name, "".join(lines))
    assert ("E102", n + 1, col + 2) in [(d.code, d.span.line, d.span.column) for d in loaded.diagnostics]


def test_shipped_files_round_trip_through_json():
    for name, text in SHIPPED.items():
        s = load(name, text).strategy
        assert A.Strategy.model_validate_json(s.model_dump_json()) == s
        assert A.Strategy.model_validate(s.model_dump()) == s


@given(name=st.sampled_from(sorted(SHIPPED)), data=st.data())
@settings(max_examples=150)
def test_the_fast_lexer_parses_as_the_contextual_one_whenever_it_parses(name, data):
    """The basic lexer is only a fast path: a text it parses, the contextual lexer (which reads a
    keyword as a name where the keyword does not fit) parses to the same tree."""
    from aekrunner.dsl.fastparse import Refused
    from aekrunner.dsl.grammar import fast_parser, parser

    text = SHIPPED[name]
    i = data.draw(st.integers(0, len(text)))
    j = data.draw(st.integers(i, min(len(text), i + 40)))
    edited = text[:i] + data.draw(st.sampled_from(WORDS)) + text[j:]
    try:
        fast = fast_parser().parse(edited)
    except Refused:
        return
    assert parser().parse(edited) == fast
