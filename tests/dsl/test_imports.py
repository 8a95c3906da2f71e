"""Imports: `import "file.aek"` takes in a library's definitions.

What is checked: that an imported definition means what the same definition written in place
means (the plan is the same), that every way an import can go wrong is one diagnostic at the
import line with the library's own problems under the library's name, that each command follows
imports (check, lint, fmt, run with --set, sweep, graph, view), and that a library is refused
where a strategy is needed.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.fmt import format_strategy
from aekrunner.dsl.lint import lint_loaded
from aekrunner.dsl.load import load

ROOT = Path(__file__).resolve().parents[2]

LIBRARY = '''\
library "共通"

# the team's robot and its light
profile sim {
  wheel_radius 40 mm
  half_tread   81 mm
}
light {
  white 500
  black 700
}
const FAST = 80  # on the straights
correction O { heading 180 deg  within rect (0 mm, 0 mm) .. (100 mm, 100 mm) }
'''

STRATEGY = '''\
strategy "本番"
course etrobo2010 out
import "common.aek"

section start {
  block "走る" trace left {
    speed   FAST
    pd      1.0 5.0
    correct O
    until time 2 s -> finish
  }
}
'''


def write(folder: Path, **files: str) -> None:
    for name, text in files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")


def aek(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aekrunner.cli", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})


def meaning(loaded) -> object:
    """The plan without the source lines it records (an imported definition is on other lines)."""
    def strip(v: object) -> object:
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items() if k != "line"}
        if isinstance(v, (list, tuple)):
            return [strip(x) for x in v]
        return v
    return strip(dataclasses.asdict(compile_plan(loaded.checked)))


def errors(loaded) -> list[tuple[str, str, int]]:
    return [(d.code, Path(d.span.file).name, d.span.line) for d in loaded.diagnostics
            if d.is_error and d.span is not None]


# ---- meaning ------------------------------------------------------------------------------


def test_an_imported_definition_means_what_it_means_written_in_place(tmp_path):
    write(tmp_path, **{"common.aek": LIBRARY, "main.aek": STRATEGY})
    imported = load(str(tmp_path / "main.aek"))
    assert imported.ok, imported.diagnostics
    inline = STRATEGY.replace('import "common.aek"\n', LIBRARY.split("\n", 1)[1])
    alone = load(str(tmp_path / "inline.aek"), inline)
    assert alone.ok, alone.diagnostics
    assert meaning(imported) == meaning(alone)
    assert set(imported.sources) == {str(tmp_path / "main.aek"), str(tmp_path / "common.aek")}


NAMES = [f"C{i}" for i in range(6)]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(where=st.lists(st.sampled_from(["strategy", "library", "deeper"]), min_size=6, max_size=6),
       values=st.lists(st.integers(0, 100), min_size=6, max_size=6))
def test_the_plan_does_not_depend_on_which_file_a_constant_is_in(tmp_path, where, values):
    """Any split of the constants over the strategy, a library and the library's own import
    gives the plan of the one file that has them all."""
    consts = {n: f"const {n} = {v}\n" for n, v in zip(NAMES, values)}
    pick = {place: "".join(consts[n] for n, w in zip(NAMES, where) if w == place)
            for place in ("strategy", "library", "deeper")}
    body = ("section start {\n  block \"a\" straight {\n    speed " + " + ".join(NAMES[:1]) +
            "\n    until distance 100 mm -> finish\n  }\n}\n")
    write(tmp_path, **{"deep.aek": 'library "d"\n' + pick["deeper"],
                       "lib.aek": 'library "l"\nimport "deep.aek"\n' + pick["library"],
                       "s.aek": 'strategy "s"\nimport "lib.aek"\n' + pick["strategy"] + body})
    split = load(str(tmp_path / "s.aek"))
    one = load(str(tmp_path / "one.aek"), 'strategy "s"\n' + "".join(consts.values()) + body)
    assert split.ok and one.ok, split.diagnostics
    assert meaning(split) == meaning(one)


def test_a_library_taken_in_by_two_ways_is_taken_in_once(tmp_path):
    write(tmp_path, **{
        "base.aek": 'library "b"\nconst V = 10\n',
        "left.aek": 'library "l"\nimport "base.aek"\nconst L = 1\n',
        "right.aek": 'library "r"\nimport "base.aek"\nconst R = 2\n',
        "s.aek": 'strategy "s"\nimport "left.aek"\nimport "right.aek"\n'
                 'section start {\n  block "a" stop {\n    until time 1 s -> finish\n  }\n}\n'})
    loaded = load(str(tmp_path / "s.aek"))
    assert loaded.ok, loaded.diagnostics
    assert sorted(loaded.checked.symbols.consts) == ["L", "R", "V"]


def test_imports_resolve_against_the_importing_file_and_into_subfolders(tmp_path):
    write(tmp_path, **{
        "lib/robot.aek": 'library "r"\nimport "speeds/fast.aek"\n',
        "lib/speeds/fast.aek": 'library "f"\nconst FAST = 80\n',
        "s.aek": 'strategy "s"\nimport "lib/robot.aek"\nsection start {\n  block "a" straight {\n'
                 '    speed FAST\n    until distance 10 mm -> finish\n  }\n}\n'})
    loaded = load(str(tmp_path / "s.aek"))
    assert loaded.ok, loaded.diagnostics
    assert str(tmp_path / "lib" / "speeds" / "fast.aek") in loaded.sources


# ---- what goes wrong, at the import line ------------------------------------------------------

BODY = 'section start {\n  block "a" stop {\n    until time 1 s -> finish\n  }\n}\n'

WRONG = [
    # (files, the errors as (code, file, line)), the strategy is always s.aek
    ({"s.aek": 'strategy "s"\nimport "comon.aek"\n' + BODY, "common.aek": 'library "c"\n'},
     [("E701", "s.aek", 2)]),
    ({"s.aek": 'strategy "s"\nimport "../x.aek"\n' + BODY}, [("E701", "s.aek", 2)]),
    ({"s.aek": 'strategy "s"\nimport "a.aek"\n' + BODY, "a.aek": 'library "a"\nimport "b.aek"\n',
      "b.aek": 'library "b"\nimport "a.aek"\n'},
     [("E703", "s.aek", 2), ("E703", "a.aek", 2), ("E702", "b.aek", 2)]),
    ({"s.aek": 'strategy "s"\nimport "s.aek"\n' + BODY}, [("E702", "s.aek", 2)]),
    ({"s.aek": 'strategy "s"\nimport "t.aek"\n' + BODY, "t.aek": 'strategy "t"\n' + BODY},
     [("E705", "s.aek", 2)]),
    ({"s.aek": 'strategy "s"\nimport "l.aek"\nconst V = 2\n' + BODY, "l.aek": 'library "l"\nconst V = 1\n'},
     [("E704", "s.aek", 2)]),
    ({"s.aek": 'strategy "s"\nimport "l.aek"\nimport "m.aek"\n' + BODY,
      "l.aek": 'library "l"\nlight {\n  white 1\n  black 2\n}\n',
      "m.aek": 'library "m"\nlight {\n  white 1\n  black 2\n}\n'},
     [("E704", "s.aek", 3)]),
    ({"s.aek": 'strategy "s"\nimport "l.aek"\n' + BODY, "l.aek": 'library "l"\nconst V = W\n'},
     [("E703", "s.aek", 2), ("E201", "l.aek", 2)]),
    ({"s.aek": 'strategy "s"\nimport "l.aek"\n' + BODY, "l.aek": 'library "l"\nconst V = (\n'},
     [("E703", "s.aek", 2), ("E103", "l.aek", 2)]),
    ({"s.aek": 'strategy "s"\nimport "l.aek"\n' + BODY, "l.aek": 'library "l"\n' + BODY},
     [("E703", "s.aek", 2), ("E706", "l.aek", 2)]),
    ({"s.aek": 'strategy "s"\nimport "l.aek"\n' + BODY,
      "l.aek": 'library "l"\ndefaults {\n  speed 10\n}\n'},
     [("E703", "s.aek", 2), ("E706", "l.aek", 2)]),
]


@pytest.mark.parametrize(("files", "expected"), WRONG, ids=[
    "missing", "outside", "cycle-through-two", "imports-itself", "imports-a-strategy",
    "defined-here-too", "two-lights", "library-error", "library-syntax", "library-section",
    "library-defaults"])
def test_each_way_an_import_goes_wrong_is_reported_where_it_is(tmp_path, files, expected):
    write(tmp_path, **files)
    loaded = load(str(tmp_path / "s.aek"))
    assert sorted(errors(loaded)) == sorted(expected)


def test_a_missing_import_suggests_the_file_that_is_there(tmp_path):
    write(tmp_path, **{"s.aek": 'strategy "s"\nimport "comon.aek"\n' + BODY,
                       "common.aek": 'library "c"\n'})
    (d,) = load(str(tmp_path / "s.aek")).diagnostics
    assert d.summary == "cannot import `comon.aek`: " + f"{tmp_path / 'comon.aek'}: no such file"
    assert d.help == "did you mean `common.aek`?"


def test_a_clash_names_both_places(tmp_path):
    write(tmp_path, **{"s.aek": 'strategy "s"\nimport "l.aek"\nconst V = 2\n' + BODY,
                       "l.aek": 'library "l"\n\nconst V = 1\n'})
    (d,) = load(str(tmp_path / "s.aek")).diagnostics
    assert d.summary == (f"constant `V` is defined both here ({tmp_path / 's.aek'}:3) and by "
                         f"`l.aek` ({tmp_path / 'l.aek'}:3)")


def test_a_symbolic_link_out_of_the_folder_is_outside(tmp_path):
    outside = tmp_path / "elsewhere"
    write(outside, **{"l.aek": 'library "l"\n'})
    write(tmp_path / "team", **{"s.aek": 'strategy "s"\nimport "l.aek"\n' + BODY})
    (tmp_path / "team" / "l.aek").symlink_to(outside / "l.aek")
    assert errors(load(str(tmp_path / "team" / "s.aek"))) == [("E701", "s.aek", 2)]


def test_an_unreadable_library_is_an_error_at_the_import_line(tmp_path, unprivileged):
    if unprivileged is None:
        pytest.skip("root cannot drop the right to read a mode-000 file here")
    write(tmp_path, **{"s.aek": 'strategy "s"\nimport "l.aek"\n' + BODY, "l.aek": 'library "l"\n'})
    (tmp_path / "l.aek").chmod(0)
    try:
        r = subprocess.run([*unprivileged, sys.executable, "-m", "aekrunner.cli", "check", "s.aek"],
                           capture_output=True, text=True, cwd=tmp_path, timeout=60,
                           env={**os.environ, "PYTHONPATH": str(ROOT)})
    finally:
        (tmp_path / "l.aek").chmod(0o644)
    assert r.returncode == 1, r.stderr
    assert "error[E701]: cannot import `l.aek`: l.aek: permission denied" in r.stderr


# ---- the commands follow imports ------------------------------------------------------------


def test_check_shows_a_librarys_error_once_with_its_own_line(tmp_path):
    write(tmp_path, **{"s.aek": 'strategy "s"\nimport "l.aek"\n' + BODY,
                       "l.aek": 'library "l"\nconst V = WRONG\n'})
    r = aek("check", "s.aek", "l.aek", cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.count("error[E201]") == 1
    assert " --> l.aek:2:11\n  |\n2 | const V = WRONG\n  |           ^^^^^" in r.stderr
    assert "error[E703]: `l.aek` has 1 error, shown under its name (l.aek)\n --> s.aek:2:1" in r.stderr
    assert r.stderr.rstrip().endswith("2 files checked: 2 errors")


def test_json_output_names_the_librarys_file(tmp_path):
    write(tmp_path, **{"s.aek": 'strategy "s"\nimport "l.aek"\n' + BODY,
                       "l.aek": 'library "l"\nconst V = WRONG\n'})
    r = aek("check", "--format", "json", "s.aek", cwd=tmp_path)
    files = {d["range"]["filename"] for d in json.loads(r.stdout)["diagnostics"]}
    assert files == {"s.aek", "l.aek"}


def test_lint_reports_a_librarys_finding_under_its_name_and_honours_its_suppressions(tmp_path):
    lib = 'library "l"\nlight {\n  white 5\n  black 2000\n}\n'
    write(tmp_path, **{"s.aek": STRATEGY.replace("common.aek", "l.aek").replace("    correct O\n", "")
                       .replace("    speed   FAST", "    speed   80"),
                       "l.aek": lib + 'profile sim {\n  wheel_radius 40 mm\n  half_tread 81 mm\n}\n'})
    found = [(d.code, Path(d.span.file).name) for d in lint_loaded(load(str(tmp_path / "s.aek")))
             if d.code == "L032"]
    assert found and {f for _, f in found} == {"l.aek"}
    quiet = lib.replace("black 2000", "black 2000  # aek: ignore[L032] a test rig")
    quiet = quiet.replace("white 5", "white 5  # aek: ignore[L032] a test rig")
    (tmp_path / "l.aek").write_text(quiet + 'profile sim {\n  wheel_radius 40 mm\n  half_tread 81 mm\n}\n',
                                    encoding="utf-8")
    assert not [d for d in lint_loaded(load(str(tmp_path / "s.aek"))) if d.code == "L032"]


def test_fmt_keeps_import_lines_and_the_library_header(tmp_path):
    write(tmp_path, **{"common.aek": LIBRARY, "main.aek": STRATEGY})
    for name in ("common.aek", "main.aek"):
        loaded = load(str(tmp_path / name))
        assert format_strategy(loaded.strategy) == (tmp_path / name).read_text(encoding="utf-8")
    messy = STRATEGY.replace('import "common.aek"', 'import   "common.aek"   # shared')
    again = format_strategy(load(str(tmp_path / "main.aek"), messy).strategy)
    assert 'import "common.aek"  # shared\n' in again


def test_run_takes_imported_definitions_and_sets_an_imported_constant(tmp_path):
    write(tmp_path, **{"common.aek": LIBRARY, "main.aek": STRATEGY.replace("time 2 s", "time 1 s")})
    for name, extra in (("as_is", []), ("slow", ["--set", "FAST=20"])):
        r = aek("run", "main.aek", *extra, "--out", name, cwd=tmp_path)
        assert r.returncode in (0, 1), r.stderr
    summary = json.loads((tmp_path / "as_is" / "summary.json").read_text(encoding="utf-8"))
    assert summary["imports_sha256"] == load(str(tmp_path / "main.aek")).imports_digest
    as_is, slow = ((tmp_path / n / "trace.csv").read_text() for n in ("as_is", "slow"))
    assert as_is != slow  # the imported FAST was set
    r = aek("run", "main.aek", "--set", "FASTER=20", "--out", "x", cwd=tmp_path)
    assert r.returncode == 2 and "FAST" in r.stderr


def test_view_warns_when_a_library_changed_since_the_run(tmp_path):
    write(tmp_path, **{"common.aek": LIBRARY, "main.aek": STRATEGY.replace("time 2 s", "time 1 s")})
    assert aek("run", "main.aek", "--out", "run", cwd=tmp_path).returncode in (0, 1)
    (tmp_path / "common.aek").write_text(LIBRARY.replace("FAST = 80", "FAST = 70"), encoding="utf-8")
    r = aek("view", "run", "-o", "page.html", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "main.aek imports has changed since the run; the tables show it as it is now" in r.stderr


def test_sweep_workers_run_the_libraries_the_user_had(tmp_path):
    from aekrunner.sweep.jobs import Spec, loaded_for

    write(tmp_path, **{"common.aek": LIBRARY, "main.aek": STRATEGY})
    item = load(str(tmp_path / "main.aek"))
    spec = Spec(path=str(tmp_path / "main.aek"), text=item.text or "",
                imports=tuple(sorted(item.imported.items())))
    (tmp_path / "common.aek").write_text("library broken", encoding="utf-8")  # changed meanwhile
    assert loaded_for(spec).ok


@pytest.mark.parametrize("command", ["run", "graph", "sweep"])
def test_a_library_is_refused_where_a_strategy_is_needed(tmp_path, command):
    write(tmp_path, **{"common.aek": LIBRARY})
    r = aek(command, "common.aek", *(["--runs", "1"] if command == "sweep" else []), cwd=tmp_path)
    assert r.returncode == 1
    assert (f"aek {command}: common.aek is a library: it holds definitions for strategies to "
            "import and has no sections; give a strategy that imports it") in r.stderr


def test_check_and_lint_of_a_library_alone(tmp_path):
    write(tmp_path, **{"common.aek": LIBRARY})
    r = aek("check", "common.aek", cwd=tmp_path)
    assert r.returncode == 0 and "1 file checked: no problems" in r.stderr
    r = aek("lint", "common.aek", cwd=tmp_path)
    assert r.returncode == 0 and "no `course` line" not in r.stderr, r.stderr


def test_a_chain_twenty_deep_is_followed_to_its_end(tmp_path):
    """benchmarks/bench_imports.py times this chain; here, that every link is taken in."""
    for i in range(20):
        nxt = f'import "l{i + 1}.aek"\n' if i < 19 else ""
        write(tmp_path, **{f"l{i}.aek": f'library "l{i}"\n{nxt}const C{i} = {i}\n'})
    write(tmp_path, **{"s.aek": 'strategy "s"\nimport "l0.aek"\n' + BODY})
    loaded = load(str(tmp_path / "s.aek"))
    assert loaded.ok, loaded.diagnostics
    assert sorted(loaded.checked.symbols.consts) == sorted(f"C{i}" for i in range(20))
    assert len(loaded.imported) == 20


def test_graph_and_ast_follow_the_strategys_imports(tmp_path):
    write(tmp_path, **{"common.aek": LIBRARY, "main.aek": STRATEGY})
    r = aek("graph", "main.aek", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "走る" in r.stdout
    r = aek("ast", "main.aek", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert '"kind": "import"' in r.stdout  # the file's own tree, with its import line
