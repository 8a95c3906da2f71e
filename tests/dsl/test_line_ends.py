"""Every line ending counts as one: `\\n`, `\\r\\n` and a lone `\\r` (classic Mac files).

Before, a file with lone CRs was one long line: its first comment swallowed the rest, and every
position was reported on line 1."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
from shipped import standalone

from aekrunner.cli import main
from aekrunner.dsl.load import load

ROOT = Path(__file__).resolve().parents[2]
OUT = standalone("out_2010.aek")  # loaded under another name: with its robot written in
SHIPPED = (ROOT / "courses" / "out_2010.aek").read_text(encoding="utf-8")  # as `aek fmt` keeps it
BROKEN = OUT.replace("    speed 40\n", "    speed 140\n", 1)  # one E401, far down the file


def _where(text: str) -> list[tuple[str, int, int]]:
    return [(d.code, d.span.line, d.span.column) for d in load("t.aek", text).diagnostics
            if d.span is not None]


def test_lone_cr_positions_are_those_of_the_lf_file():
    expected = _where(BROKEN)
    assert expected and expected[0][1] > 200
    assert _where(BROKEN.replace("\n", "\r")) == expected


@settings(max_examples=25, deadline=None)
@given(st.lists(st.sampled_from(["\n", "\r\n", "\r"]), min_size=1, max_size=8))
def test_any_mix_of_line_endings_gives_the_same_positions(endings):
    lines = BROKEN.split("\n")
    parts = []
    for i, line in enumerate(lines[:-1]):
        end = endings[i % len(endings)]
        if end == "\r" and not lines[i + 1]:
            end = "\r\n"  # a lone CR before an empty line's LF would be one CRLF: one line end
        parts.append(line + end)
    mixed = "".join(parts) + lines[-1]
    assert _where(mixed) == _where(BROKEN)


def test_fmt_turns_lone_crs_into_lf_and_says_so(tmp_path, capsys):
    path = tmp_path / "mac.aek"
    path.write_bytes(SHIPPED.replace("\n", "\r").encode("utf-8"))
    assert main(["fmt", str(path)]) == 0
    assert path.read_bytes() == SHIPPED.encode("utf-8")
    assert "turns the lone \\r line endings into \\n" in capsys.readouterr().err
