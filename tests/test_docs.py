"""Every example in docs/ works: ```aek blocks check clean and are in canonical layout,
```aek-error blocks report the code named on their first line."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from aekrunner.dsl.fmt import format_strategy
from aekrunner.dsl.load import load as _load

DOCS = Path(__file__).resolve().parents[1] / "docs"
FENCE = re.compile(r"^```(aek|aek-error|aek-lint)\n(.*?)^```", re.M | re.S)


def examples(kind: str) -> list[tuple[str, str]]:
    out = []
    for md in sorted(DOCS.rglob("*.md")):
        text = md.read_text(encoding="utf-8")
        for m in FENCE.finditer(text):
            if m.group(1) == kind:
                line = text[: m.start()].count("\n") + 1
                out.append((f"{md.relative_to(DOCS)}:{line}", m.group(2)))
    return out


GOOD = examples("aek")
BAD = examples("aek-error")
LINT = examples("aek-lint")
# an example whose first line is `# file: NAME.aek` is a file that other examples import
NAMED = {m.group(1): source for _, source in GOOD
         if (m := re.match(r"# file: (\S+\.aek)\n", source))}


def load(where: str, source: str):
    from aekrunner.common import map_places

    return _load(where, source, NAMED, places=map_places)


def test_docs_have_examples():
    assert len(GOOD) >= 30 and len(BAD) >= 25
    assert "robot_2010.aek" in NAMED  # the library that language.md's import examples take in


@pytest.mark.parametrize(("where", "source"), GOOD, ids=[w for w, _ in GOOD])
def test_example_checks_clean_and_is_formatted(where, source):
    loaded = load(where, source)
    assert [d.code for d in loaded.diagnostics] == [], loaded.diagnostics
    assert format_strategy(loaded.strategy) == source, "run the example through `aek fmt`"


@pytest.mark.parametrize(("where", "source"), BAD, ids=[w for w, _ in BAD])
def test_error_example_reports_its_code(where, source):
    first = source.splitlines()[0]
    m = re.fullmatch(r"# error: (E\d{3})", first)
    assert m, f"{where}: the first line must be `# error: EXXX`"
    codes = [d.code for d in load(where, source).diagnostics]
    assert m.group(1) in codes, codes


def _lint_codes(where: str, source: str) -> list[str]:
    from aekrunner.dsl.lint import lint_loaded
    from aekrunner.run.mapfacts import map_facts
    from aekrunner.run.robotfacts import robot_facts

    loaded = load(where, source)
    assert loaded.ok, loaded.diagnostics
    facts, _ = map_facts(loaded.strategy, where)
    return [d.code for d in lint_loaded(loaded, facts, robot=robot_facts())]


@pytest.mark.parametrize(("where", "source"), LINT, ids=[w for w, _ in LINT])
def test_lint_example_reports_its_rule(where, source):
    m = re.fullmatch(r"# lint: (L\d{3})", source.splitlines()[0])
    assert m, f"{where}: the first line must be `# lint: LXXX`"
    assert where.startswith(f"rules/{m.group(1)}.md"), "a lint example belongs to its rule's page"
    assert format_strategy(load(where, source).strategy) == source
    assert m.group(1) in _lint_codes(where, source)


RULE_PAGES_GOOD = [(w, s) for w, s in GOOD if re.match(r"rules/L\d{3}\.md", w)]


@pytest.mark.parametrize(("where", "source"), RULE_PAGES_GOOD, ids=[w for w, _ in RULE_PAGES_GOOD])
def test_fixed_example_on_a_rule_page_is_quiet(where, source):
    code = where.split("/")[1][:4]
    assert code not in _lint_codes(where, source)


def test_every_rule_has_a_page_with_both_examples():
    from aekrunner.dsl.rules import RULES

    for code in RULES:
        assert (DOCS / "rules" / f"{code}.md").is_file(), code
        assert any(w.startswith(f"rules/{code}.md") for w, _ in LINT), code
        assert any(w.startswith(f"rules/{code}.md") for w, _ in RULE_PAGES_GOOD), code
