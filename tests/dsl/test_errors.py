"""One bad input per error code: the code, the line and the column are asserted."""

from __future__ import annotations

import errno
import subprocess
import sys
from pathlib import Path

import pytest
from dsl_helpers import check_text

from aekrunner.cli import main
from aekrunner.dsl.diagnostics import ERROR_CODES
from aekrunner.dsl.load import READ_ERROR_CODES, load

BLOCK_OK = 'block "b" stop { until time 1 s }'

# (code, body after the standard two-line header, line, column)
CASES = [
    ("E101", 'section main {\n  block "b" stpo { until time 1 s }\n}', 4, 13),
    ("E102", f"section main {{\n  {BLOCK_OK} ＠\n}}", 4, 37),
    ("E103", f"section main {{\n  {BLOCK_OK}\n", 4, 36),
    ("E104", 'section main {\n  block "b stop { until time 1 s }\n}', 4, 9),
    ("E201", 'section main {\n  block "b" trace left { speed FAST pd 1 1 target 600\n'
             "    until time 1 s }\n}", 4, 32),
    ("E202", f"section main {{ {BLOCK_OK} }}\nsection main {{ {BLOCK_OK} }}", 4, 9),
    ("E203", f"section main {{\n  {BLOCK_OK}\n  {BLOCK_OK}\n}}", 5, 9),
    ("E204", 'section main {\n  block "b" stop { until time 1 s -> nowhere }\n}', 4, 38),
    ("E205", 'section main {\n  block "b" stop { until time 1 s -> "c" }\n}', 4, 38),
    ("E206", 'section main { block "x" stop { until time 1 s -> "y" } }\n'
             'section a { block "y" stop { until time 1 s } }\n'
             'section b { block "y" stop { until time 1 s } }', 3, 51),
    ("E207", 'section main {\n  block "b" stop { correct Z until time 1 s }\n}', 4, 28),
    ("E208", f"const A = 1\nconst A = 2\nsection main {{ {BLOCK_OK} }}", 4, 1),
    ("E209", 'section main {\n  decide "d" { when p1 -> finish }\n}', 4, 21),
    ("E210", f"profile p extends q {{ }}\nsection main {{ {BLOCK_OK} }}", 3, 19),
    ("E211", 'section main {\n  block "b" stop { pwm_offset 1 pwm_offset 2 until time 1 s }\n}', 4, 33),
    ("E212", f"const A = B\nconst B = A\nsection main {{ {BLOCK_OK} }}", 4, 11),
    ("E213", f"profile p {{\n  wheel_radius 40 mm\n  half_traed 81 mm\n}}\nsection main {{ {BLOCK_OK} }}",
     5, 3),
    ("E301", 'section main {\n  block "b" stop { until distance 5 s }\n}', 4, 35),
    ("E302", 'section main {\n  block "b" navigate to 5 { speed 10 pd 1 1 until time 1 s }\n}', 4, 25),
    ("E303", 'section main {\n  block "b" stop { until time 5 }\n}', 4, 31),
    ("E304", 'section main {\n  block "b" straight { speed 10 mm until time 5 s }\n}', 4, 30),
    ("E401", 'section main {\n  block "b" straight { speed 120 until time 5 s }\n}', 4, 30),
    ("E402", f"profile p {{ k_f 1 2 3 }}\nsection main {{ {BLOCK_OK} }}", 3, 13),
    ("E501", 'section main {\n  block "b" straight { until time 5 s }\n}', 4, 9),
    ("E502", 'section main {\n  block "b" stop { pwm_offset 0 }\n}', 4, 9),
    ("E503", 'section main {\n  block "b" stop { speed 10 until time 5 s }\n}', 4, 20),
    ("E504", f"correction O {{ x 5 mm }}\nsection main {{ {BLOCK_OK} }}", 3, 1),
    ("E505", 'section main {\n  decide "d" { otherwise -> finish }\n}', 4, 10),
    ("E506", "const A = 1", 1, 1),
    ("E507", f"profile p {{ gains nxy }}\nsection main {{ {BLOCK_OK} }}", 3, 19),
    ("E508", 'section main {\n  block "b" straight { until time 5 s }\n}\ndefaults { speed 10 }', 6, 1),
]


@pytest.mark.parametrize(("code", "body", "line", "column"), CASES, ids=[c[0] for c in CASES])
def test_error_code_at_its_place(code, body, line, column):
    loaded = check_text(body)
    found = [(d.code, d.span.line, d.span.column) for d in loaded.diagnostics if d.span]
    assert (code, line, column) in found, loaded.diagnostics
    assert loaded.diagnostics[0].code == code, "the first diagnostic is the one under test"


# codes whose trigger needs more than a line of text: code -> the test that triggers it
TRIGGERED_BY: dict[str, str] = {}


def triggers(code: str):
    """Marks a test as the one that makes ``code`` happen (and asserts that it did)."""
    def mark(test):
        assert test.__name__.startswith("test_"), test.__name__
        TRIGGERED_BY[code] = test.__name__
        return test
    return mark


def _missing(tmp_path: Path) -> Path:
    return tmp_path / "missing.aek"


def _directory(tmp_path: Path) -> Path:
    return tmp_path


def _latin1(tmp_path: Path) -> Path:
    bad = tmp_path / "latin1.aek"
    bad.write_bytes('strategy "x"\n# caf\xe9\n'.encode("latin-1"))
    return bad


def _binary(tmp_path: Path) -> Path:
    binary = tmp_path / "bin.aek"
    binary.write_bytes(b"\x7fELF\x00\x01\x02")
    return binary


def _huge(tmp_path: Path) -> Path:
    huge = tmp_path / "huge.aek"
    huge.write_bytes(b"#" * (3 * 1024 * 1024))
    return huge


# (code, makes the path that cannot be read)
READ_CASES = [("E001", _missing), ("E002", _directory), ("E003", _latin1), ("E004", _binary),
              ("E005", _huge)]


# the course map's codes: tests/mapdiag/test_map_diagnostics.py has a case for each
MAP_CODES = [code for code in ERROR_CODES if code.startswith("E6")]


def test_every_error_code_has_a_test_that_triggers_it():
    tested = [c[0] for c in CASES] + [c[0] for c in READ_CASES] + list(TRIGGERED_BY) + MAP_CODES
    assert sorted(tested) == sorted(set(tested)), "a code is claimed by two cases"
    assert set(tested) == set(ERROR_CODES)
    assert set(ERROR_CODES) >= READ_ERROR_CODES
    for name in TRIGGERED_BY.values():
        assert callable(globals().get(name)), name


@pytest.mark.parametrize(("code", "make"), READ_CASES, ids=[c[0] for c in READ_CASES])
def test_read_error(code, make, tmp_path):
    d = load(str(make(tmp_path))).diagnostics[0]
    assert d.code == code
    if code == "E003":
        assert (d.span.line, d.span.column) == (2, 6)


@triggers("E006")
def test_a_file_without_read_permission_is_E006(tmp_path, monkeypatch, capsys, unprivileged):
    f = tmp_path / "secret.aek"
    f.write_text('strategy "x"\n', encoding="utf-8")
    f.chmod(0)
    try:
        cli = [sys.executable, "-m", "aekrunner.cli", "check", "--color", "never", str(f)]
        if unprivileged is not None:  # the mode stops the read (root without its capabilities)
            r = subprocess.run([*unprivileged, *cli], capture_output=True, text=True, timeout=60)
            status, err = r.returncode, r.stderr
        else:  # root without setpriv: the open fails as the kernel would make it fail
            real_open = Path.open

            def denied(self, *args, **kwargs):
                if self == f:
                    raise PermissionError(errno.EACCES, "Permission denied", str(self))
                return real_open(self, *args, **kwargs)

            monkeypatch.setattr(Path, "open", denied)
            status = main(["check", "--color", "never", str(f)])
            err = capsys.readouterr().err
    finally:
        f.chmod(0o644)
    assert status == 2, err
    assert err.splitlines()[0] == f"error[E006]: {f}: permission denied"
    assert "Traceback" not in err


@triggers("E105")
def test_deep_nesting_is_an_error_not_a_crash():
    deep = "not " * 5000 + "p1"
    loaded = check_text(f'section main {{ decide "d" {{ when {deep} -> finish }} }}')
    assert [d.code for d in loaded.diagnostics] == ["E105"]
    points = "(" * 3000 + "1 mm, 2 mm)" + ", 3 mm)" * 2999
    loaded = check_text(f'const P = {points}\nsection main {{ {BLOCK_OK} }}')
    assert [d.code for d in loaded.diagnostics] == ["E105"]


@pytest.mark.parametrize("op", ["or", "and"])
def test_a_long_flat_chain_is_not_called_nesting(op):
    chain = f" {op} ".join(["p1"] * 80)
    loaded = check_text(f'section main {{ decide "d" {{ when {chain} -> finish }} }}')
    [d] = loaded.diagnostics
    assert d.code == "E105" and d.summary.startswith(f"too many terms joined by `{op}`")
    assert "when" in d.help
    nested = "not (" * 70 + "p1" + ")" * 70
    loaded = check_text(f'section main {{ decide "d" {{ when {nested} -> finish }} }}')
    assert loaded.diagnostics[0].summary == "nesting is deeper than 64 levels"


def test_parentheses_do_not_nest_the_tree():
    expr = "(" * 5000 + "p1" + ")" * 5000
    loaded = check_text(f'section main {{ decide "d" {{ when {expr} -> finish }} }}')
    assert [d.code for d in loaded.diagnostics] == ["E209"]


@pytest.mark.parametrize(("body", "line", "column"), [
    ('section main {\n  block "b" stop { until time 1 s -> next }\n}', 4, 38),
    ('section main {\n  block "b" stop { until time 1 s }\n  next\n}', 5, 3),
], ids=["target", "statement"])
def test_next_in_the_last_section_is_e204(body, line, column):
    diags = check_text(body).diagnostics
    assert [(d.code, d.span.line, d.span.column) for d in diags] == [("E204", line, column)]
    assert "there is no next one" in diags[0].summary
    # a section after it, even a section named `next`, gives `next` somewhere to go
    assert check_text(body + '\nsection next {\n  block "n" stop { until time 1 s -> finish }\n}').ok


# ---- imports: each needs a second file, so each has a test of its own -------------------------

_BODY = 'section start {\n  block "a" stop {\n    until time 1 s -> finish\n  }\n}\n'


def _import_codes(tmp_path, **files: str) -> list[str]:
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    return [d.code for d in load(str(tmp_path / "s.aek")).diagnostics]


@triggers("E701")
def test_an_import_of_a_missing_file_is_E701(tmp_path):
    assert _import_codes(tmp_path, **{"s.aek": 'strategy "s"\nimport "none.aek"\n' + _BODY}) == ["E701"]


@triggers("E702")
def test_an_import_cycle_is_E702(tmp_path):
    assert _import_codes(tmp_path, **{"s.aek": 'strategy "s"\nimport "s.aek"\n' + _BODY}) == ["E702"]


@triggers("E703")
def test_an_import_of_a_library_with_errors_is_E703(tmp_path):
    codes = _import_codes(tmp_path, **{"s.aek": 'strategy "s"\nimport "l.aek"\n' + _BODY,
                                       "l.aek": 'library "l"\nconst A = B\n'})
    assert sorted(codes) == ["E201", "E703"]


@triggers("E704")
def test_a_name_both_imported_and_defined_is_E704(tmp_path):
    codes = _import_codes(tmp_path, **{"s.aek": 'strategy "s"\nimport "l.aek"\nconst A = 2\n' + _BODY,
                                       "l.aek": 'library "l"\nconst A = 1\n'})
    assert codes == ["E704"]


@triggers("E705")
def test_an_import_of_a_strategy_is_E705(tmp_path):
    codes = _import_codes(tmp_path, **{"s.aek": 'strategy "s"\nimport "t.aek"\n' + _BODY,
                                       "t.aek": 'strategy "t"\n' + _BODY})
    assert codes == ["E705"]


@triggers("E706")
def test_a_section_in_a_library_is_E706(tmp_path):
    (tmp_path / "l.aek").write_text('library "l"\n' + _BODY, encoding="utf-8")
    assert [d.code for d in load(str(tmp_path / "l.aek")).diagnostics] == ["E706"]


# ---- the map's names: each needs the map, read through the CLI's layer -----------------------


@triggers("E214")
def test_a_place_the_map_does_not_have_is_E214():
    from aekrunner.common import load_strategy

    text = 'strategy "s"\ncourse etrobo2010 out\nconst A = map.lop\n' + _BODY
    (d,) = load_strategy("s.aek", text).diagnostics
    assert (d.code, d.span.line, d.help) == ("E214", 3, "did you mean `loop`?")


@triggers("E215")
def test_a_map_name_without_a_course_line_is_E215():
    from aekrunner.common import load_strategy

    (d,) = load_strategy("s.aek", 'strategy "s"\nconst A = map.loop\n' + _BODY).diagnostics
    assert d.code == "E215" and "no `course` line" in d.summary
