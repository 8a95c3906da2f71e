"""fmt is the parser's inverse: parse(format(ast)) == ast, it is idempotent, and comments survive."""

from __future__ import annotations

import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aekrunner.dsl import ast as A
from aekrunner.dsl.fmt import format_strategy
from aekrunner.dsl.grammar import keyword_terminals
from aekrunner.dsl.load import load
from aekrunner.dsl.parse import parse_text

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = {p.name: p.read_text(encoding="utf-8") for p in sorted((ROOT / "courses").glob("*.aek"))}
KEYWORDS = set(keyword_terminals())
SP = A.Span(file="gen", line=1, column=1, end_line=1, end_column=1)
SPAN_KEYS = {"span", "name_span", "base_span", "name_spans"}

settings.register_profile("fmt", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("fmt")


def strip(obj):
    """The AST as plain data without positions."""
    if isinstance(obj, dict):
        return {k: strip(v) for k, v in obj.items() if k not in SPAN_KEYS and k != "comments"}
    if isinstance(obj, list):
        return [strip(v) for v in obj]
    return obj


def same_ast(a: A.Strategy, b: A.Strategy) -> bool:
    return strip(a.model_dump(mode="json")) == strip(b.model_dump(mode="json"))


# ---- generators of ASTs ---------------------------------------------------

idents = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,7}|[ぁ-んァ-ン]{1,4}", fullmatch=True).filter(
    lambda s: s not in KEYWORDS)
names = st.text(st.characters(blacklist_categories=("Cc", "Cs", "Zl", "Zp")), max_size=12)
number_texts = st.from_regex(r"[+-]?(?:[0-9]{1,5}(?:\.[0-9]{0,3})?|\.[0-9]{1,3})(?:[eE][+-]?[0-9])?",
                             fullmatch=True)
units = st.sampled_from([None, "mm", "cm", "m", "deg", "rad", "ms", "s", "%"])
numbers = st.builds(A.Number, span=st.just(SP), text=number_texts, unit=units)
refs = st.builds(A.Ref, span=st.just(SP), name=idents)
scalars = numbers | refs


def points(v):
    return st.builds(A.Point, span=st.just(SP), x=v, y=v)


map_names = st.builds(A.MapName, span=st.just(SP), name=names.filter(bool))
# a rectangle's corners and a stretch's ends are never areas (the grammar has it so)
corners = points(scalars) | refs | map_names
values = st.recursive(scalars | map_names, lambda v: points(v)
                      | st.builds(A.Rect, span=st.just(SP), a=corners, b=corners,
                                  rotated=st.none() | v)
                      | st.builds(A.Along, span=st.just(SP), start=corners | numbers,
                                  end=corners | numbers, wide=st.none() | v)
                      | st.builds(A.Circle, span=st.just(SP), center=v, radius=v), max_leaves=6)
targets = st.one_of(
    st.builds(A.SectionTarget, span=st.just(SP), section=idents),
    st.builds(A.BlockTarget, span=st.just(SP), name=names, section=st.none() | idents),
    st.builds(A.FinishTarget, span=st.just(SP)),
    st.builds(A.AbortTarget, span=st.just(SP), reason=st.none() | names),
    st.builds(A.NextTarget, span=st.just(SP)),
)
branch = st.none() | targets
conditions = st.one_of(
    st.builds(A.AreaCond, span=st.just(SP), area=values, branch=branch),
    st.builds(A.DistanceCond, span=st.just(SP), distance=values, branch=branch),
    st.builds(A.TimeCond, span=st.just(SP), time=values, branch=branch),
    st.builds(A.ColorCond, span=st.just(SP), color=st.sampled_from(["white", "black", "gray"]),
              hold=st.none() | values, branch=branch),
    st.builds(A.StepCond, span=st.just(SP), above=st.none() | values, over=st.none() | values,
              branch=branch),
    st.builds(A.TurnedCond, span=st.just(SP), angle=values, branch=branch),
    st.builds(A.SonarCond, span=st.just(SP), below=values, branch=branch),
)
fields = st.one_of(
    st.builds(A.SpeedField, span=st.just(SP), value=values),
    st.builds(A.GainsField, span=st.just(SP), p=values, d=values, i=st.none() | values),
    st.builds(A.TargetField, span=st.just(SP), value=values),
    st.builds(A.PwmOffsetField, span=st.just(SP), value=values),
    st.builds(A.ToleranceField, span=st.just(SP), value=values),
    st.builds(A.RangeField, span=st.just(SP), value=values),
    st.builds(A.DetectField, span=st.just(SP), name=idents, start=values, end=values),
    st.lists(idents, min_size=1, max_size=3).map(
        lambda ns: A.CorrectField(span=SP, names=tuple(ns), name_spans=tuple(SP for _ in ns))),
    st.lists(conditions, max_size=3).map(lambda cs: A.UntilField(span=SP, conditions=tuple(cs))),
)
methods = st.one_of(
    st.builds(A.TraceMethod, span=st.just(SP), edge=st.sampled_from(["left", "right"])),
    st.builds(A.NavigateMethod, span=st.just(SP), to=values),
    st.builds(A.TurnMethod, span=st.just(SP), mode=st.sampled_from(["to", "by"]), angle=values),
    st.builds(A.StraightMethod, span=st.just(SP)),
    st.builds(A.StopMethod, span=st.just(SP)),
    st.builds(A.ScanMethod, span=st.just(SP), direction=st.sampled_from(["left", "right"])),
)
obs = st.builds(A.ObsExpr, span=st.just(SP), name=idents)
exprs = st.recursive(obs, lambda e: st.builds(A.NotExpr, span=st.just(SP), operand=e)
                     | st.builds(A.AndExpr, span=st.just(SP), left=e, right=e)
                     | st.builds(A.OrExpr, span=st.just(SP), left=e, right=e), max_leaves=5)
blocks = st.builds(A.Block, span=st.just(SP), name=names, name_span=st.just(SP), method=methods,
                   fields=st.lists(fields, max_size=4).map(tuple))
decisions = st.builds(
    A.Decision, span=st.just(SP), name=names, name_span=st.just(SP),
    cases=st.lists(st.builds(A.Case, span=st.just(SP), when=exprs, branch=targets), max_size=3).map(tuple),
    otherwise=st.none() | targets)
defaults = st.builds(A.Defaults, span=st.just(SP), fields=st.lists(fields, max_size=3).map(tuple))
section_items = st.one_of(blocks, decisions, defaults, st.builds(A.FinishStmt, span=st.just(SP)),
                          st.builds(A.AbortStmt, span=st.just(SP), reason=st.none() | names),
                          st.builds(A.NextStmt, span=st.just(SP)))
sections = st.builds(A.Section, span=st.just(SP), name=idents, name_span=st.just(SP),
                     items=st.lists(section_items, max_size=4).map(tuple))
profile_keys = st.sampled_from(["wheel_radius", "half_tread", "drive", "gains", "k_f", "k_i",
                                "k_thetadot", "k_phidot", "a_d", "a_r", "gyro_offset", "battery"])
profiles = st.builds(
    A.Profile, span=st.just(SP), name=idents, base=st.none() | idents,
    fields=st.lists(st.builds(A.ProfileField, span=st.just(SP), key=profile_keys,
                              values=st.lists(values, min_size=1, max_size=4).map(tuple)),
                    max_size=3).map(tuple)).map(
    lambda p: p.model_copy(update={"base_span": SP if p.base else None}))
lights = st.builds(A.Light, span=st.just(SP), fields=st.lists(st.builds(
    A.LightField, span=st.just(SP), key=st.sampled_from(["white", "black", "gray", "smoothing"]),
    value=values), max_size=4).map(tuple))
corrections = st.builds(A.Correction, span=st.just(SP), name=idents, fields=st.lists(st.one_of(
    st.builds(A.CorrectionField, span=st.just(SP), key=st.sampled_from(["heading", "x", "y"]),
              value=values, relative=st.booleans()),
    st.builds(A.CorrectionWithin, span=st.just(SP), area=values)), max_size=3).map(tuple))
items = st.one_of(st.builds(A.Const, span=st.just(SP), name=idents, value=values), profiles, lights,
                  corrections, defaults, sections)
courses = st.none() | st.builds(A.CourseRef, span=st.just(SP), map=idents, is_path=st.just(False),
                                side=st.sampled_from(["in", "out"])) \
    | st.builds(A.CourseRef, span=st.just(SP), map=names, is_path=st.just(True),
                side=st.sampled_from(["in", "out"]))
strategies = st.builds(A.Strategy, span=st.just(SP), name=names, course=courses,
                       items=st.lists(items, max_size=5).map(tuple))


@given(strategies)
@settings(max_examples=300)
def test_parse_of_format_is_the_same_ast(strategy):
    text = format_strategy(strategy)
    parsed = parse_text(text, "fmt.aek")
    assert parsed.strategy is not None, (text, parsed.diagnostics)
    assert same_ast(parsed.strategy, strategy), text


@given(strategies)
@settings(max_examples=150)
def test_format_is_idempotent_on_generated_strategies(strategy):
    once = format_strategy(strategy)
    assert format_strategy(parse_text(once).strategy) == once


def with_comments(text: str, data) -> str:
    """Adds comments at ends of lines and on lines of their own, never inside a string."""
    lines = text.splitlines()
    out = []
    for n, line in enumerate(lines):
        if data.draw(st.integers(0, 5)) == 0:
            out.append(f"# own {n} ＃ {data.draw(st.sampled_from(['', 'note', 'メモ']))}".rstrip())
        if '"' not in line and "#" not in line and data.draw(st.integers(0, 4)) == 0:
            line = f"{line}   # trail {n}"
        out.append(line)
    return "\n".join(out) + "\n"


@given(name=st.sampled_from(sorted(SHIPPED)), data=st.data())
@settings(max_examples=40)
def test_comments_keep_their_number_and_text(name, data):
    text = with_comments(SHIPPED[name], data)
    before = load(name, text).strategy
    formatted = format_strategy(before)
    after = parse_text(formatted, name).strategy
    assert after is not None
    assert Counter(c.text for c in after.comments) == Counter(c.text for c in before.comments)
    assert same_ast(after, before)
    assert format_strategy(after) == formatted


def test_trailing_comment_stays_on_its_line_and_own_line_comment_leads():
    text = ('strategy "x"\nsection main {\n  # before the block\n'
            '  block "b" stop { until time 1 s }  # after the block\n}\n')
    out = format_strategy(parse_text(text).strategy)
    assert out == ('strategy "x"\nsection main {\n  # before the block\n  block "b" stop {\n'
                   '    until time 1 s\n  }  # after the block\n}\n')


def test_shipped_files_are_formatted():
    for name, text in SHIPPED.items():
        assert format_strategy(parse_text(text, name).strategy) == text, name


def aek(*args, stdin=None, cwd=None):
    return subprocess.run([sys.executable, "-m", "aekrunner.cli", *args], capture_output=True,
                          text=True, input=stdin, cwd=cwd or ROOT, timeout=60)


def test_fmt_command_modes(tmp_path):
    f = tmp_path / "s.aek"
    messy = 'strategy "x"\nsection main {   block "b" stop { until time 1 s } }\n'
    f.write_text(messy, encoding="utf-8")
    f.chmod(0o640)
    assert aek("fmt", "--check", str(f)).returncode == 3
    diff = aek("fmt", "--diff", str(f))
    assert diff.returncode == 3 and "+  block \"b\" stop {" in diff.stdout
    assert f.read_text(encoding="utf-8") == messy  # --check and --diff change nothing
    assert aek("fmt", str(f)).returncode == 0
    assert f.read_text(encoding="utf-8") == format_strategy(parse_text(messy).strategy)
    assert oct(f.stat().st_mode & 0o777) == "0o640"
    assert aek("fmt", "--check", str(f)).returncode == 0
    assert list(tmp_path.iterdir()) == [f]  # no temp file left behind
    r = aek("fmt", "-", stdin=messy)
    assert r.returncode == 0 and r.stdout == f.read_text(encoding="utf-8")


def test_fmt_refuses_a_file_that_does_not_parse(tmp_path):
    f = tmp_path / "broken.aek"
    broken = 'strategy "x"\nsection main { block "b" stop { until time 1 s }\n'
    f.write_text(broken, encoding="utf-8")
    r = aek("fmt", str(f))
    assert r.returncode == 1
    assert "error[E103]" in r.stderr and "not formatted" in r.stderr
    assert f.read_text(encoding="utf-8") == broken


def test_fmt_check_passes_on_shipped_strategies():
    r = aek("fmt", "--check", *[str(ROOT / "courses" / n) for n in SHIPPED])
    assert r.returncode == 0, r.stderr


CANONICAL = 'strategy "x"  # c\n# own\nsection main {\n  block "b" stop {\n    until time 1 s\n  }\n}\n'


@pytest.mark.parametrize(("name", "raw", "note"), [
    ("bom", b"\xef\xbb\xbf" + CANONICAL.encode(), "drops the byte-order mark"),
    ("crlf", CANONICAL.replace("\n", "\r\n").encode(), "turns the \\r\\n line endings into \\n"),
    ("both", b"\xef\xbb\xbf" + CANONICAL.replace("\n", "\r\n").encode(),
     "drops the byte-order mark and turns the \\r\\n line endings into \\n"),
], ids=["bom", "crlf", "both"])
def test_fmt_writes_utf8_without_bom_and_with_lf(tmp_path, name, raw, note):
    f = tmp_path / f"{name}.aek"
    f.write_bytes(raw)
    r = aek("fmt", "--check", str(f))
    assert r.returncode == 3
    assert r.stderr.splitlines() == [f"would reformat {f}",
                                     f"aek fmt: {f}: {note} (the text is otherwise already formatted)"]
    diff = aek("fmt", "--diff", str(f))
    assert diff.returncode == 3 and diff.stdout.startswith(f"--- {f} (original)")
    assert f"{note} (the text is otherwise already formatted)" in diff.stderr
    assert f.read_bytes() == raw  # --check and --diff change nothing
    r = aek("fmt", str(f))
    assert r.returncode == 0 and f"formatted {f}" in r.stderr
    assert f.read_bytes() == CANONICAL.encode()
    assert aek("fmt", "--check", str(f)).returncode == 0


def test_fmt_note_on_line_endings_when_the_layout_changes_too(tmp_path):
    f = tmp_path / "messy.aek"
    f.write_bytes(b'strategy "x"\r\nsection main {   block "b" stop { until time 1 s } }\r\n')
    r = aek("fmt", str(f))
    assert r.returncode == 0
    assert r.stderr.splitlines()[-1] == f"aek fmt: {f}: turns the \\r\\n line endings into \\n"
    assert b"\r" not in f.read_bytes()


def test_a_lone_cr_is_a_line_end_and_fmt_writes_lf(tmp_path):
    f = tmp_path / "cr.aek"
    f.write_bytes(b'strategy "x"\rsection main {\r  block "b" stop { until time 1 s }\r}\r')
    assert aek("fmt", "--check", str(f)).returncode == 3
    assert aek("fmt", str(f)).returncode == 0
    assert f.read_bytes() == b'strategy "x"\nsection main {\n  block "b" stop {\n    until time 1 s\n  }\n}\n'


UNFORMATTED = 'strategy "x"\nsection main {\n  block "b" stop {   until time 1 s }\n}\n'
FORMATTED = 'strategy "x"\nsection main {\n  block "b" stop {\n    until time 1 s\n  }\n}\n'


def test_fmt_follows_a_symbolic_link_and_keeps_it(tmp_path):
    target = tmp_path / "real.aek"
    target.write_text(UNFORMATTED, encoding="utf-8")
    link = tmp_path / "link.aek"
    link.symlink_to(target)
    assert aek("fmt", str(link)).returncode == 0
    assert link.is_symlink() and target.read_text(encoding="utf-8") == FORMATTED


def test_fmt_keeps_hard_links_together(tmp_path):
    one = tmp_path / "one.aek"
    one.write_text(UNFORMATTED, encoding="utf-8")
    other = tmp_path / "other.aek"
    other.hardlink_to(one)
    assert aek("fmt", str(one)).returncode == 0
    assert other.read_text(encoding="utf-8") == FORMATTED and one.stat().st_ino == other.stat().st_ino


def test_fmt_as_root_leaves_a_team_member_s_file_theirs(tmp_path):
    import os

    if os.geteuid() != 0:
        pytest.skip("only root can give a file to another user")  # CI runs as root
    f = tmp_path / "theirs.aek"
    f.write_text(UNFORMATTED, encoding="utf-8")
    os.chown(f, 1234, 2345)
    assert aek("fmt", str(f)).returncode == 0
    assert (f.stat().st_uid, f.stat().st_gid) == (1234, 2345) and f.read_text(encoding="utf-8") == FORMATTED


def test_an_edit_saved_while_fmt_runs_is_not_lost(tmp_path, monkeypatch, capsys):
    from aekrunner.cli import main
    from aekrunner.dsl import fmt

    f = tmp_path / "busy.aek"
    f.write_text(UNFORMATTED, encoding="utf-8")
    edited = UNFORMATTED.replace("1 s", "2 s")
    real = fmt.format_strategy

    def slow(strategy):  # the editor saves while the formatter works
        f.write_text(edited, encoding="utf-8")
        return real(strategy)

    monkeypatch.setattr(fmt, "format_strategy", slow)
    assert main(["fmt", str(f)]) == 2
    assert f.read_text(encoding="utf-8") == edited
    assert "changed while it was being formatted; not written" in capsys.readouterr().err
