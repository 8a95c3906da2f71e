"""`aek export`: the plan's tables as C source mean what `Tables` means, and the folder builds.

The source (export/csource.py) of each shipped strategy and of every strategy example of the
language reference (one per construct) is compiled, loaded, and compared with `Tables` in ctypes
memory member by member, pointers followed, doubles by their bits. The command writes a folder
that `make` builds with every warning an error (the robot's float and the plan's fitted sizes);
a strategy with errors writes nothing, and a folder that `aek export` did not write is never
replaced. No C compiler is a failure here, not a skip.
"""

from __future__ import annotations

import ast
import ctypes
import math
import re
import shutil
import struct
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import pytest
from c_helpers import require_compiler
from hypothesis import example, given
from hypothesis import strategies as st

from aekrunner.common import load_strategy, map_places
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.load import load
from aekrunner.export import cbuild
from aekrunner.export import cstructs as S
from aekrunner.export.bundle import MARKER, sizes
from aekrunner.export.csource import COUNTS, PLAN_SYMBOL, _union_member, c_real, c_string, plan_source
from aekrunner.export.tables import Tables
from aekrunner.runtime.light import COLOR_CODES

ROOT = Path(__file__).resolve().parents[2]
DOCS_FENCE = re.compile(r"^```aek\n(.*?)^```", re.M | re.S)


def aek(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aekrunner.cli", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=600)


# ---- the source means the tables ------------------------------------------------------------------

def same_memory(a: Any, b: Any, ctype: Any, path: str) -> None:
    """Two values of `ctype` hold the same: scalars (doubles by bits), strings, structs member by
    member (a union by its member in use), pointers by what they point to."""
    if ctype is S.real:
        assert struct.pack("<d", a) == struct.pack("<d", b), f"{path}: {a!r} != {b!r}"
    elif ctype is ctypes.c_char_p:
        assert a == b, f"{path}: {a!r} != {b!r}"
    elif isinstance(ctype, type) and issubclass(ctype, ctypes.Array):
        for k in range(ctype._length_):
            same_memory(a[k], b[k], ctype._type_, f"{path}[{k}]")
    elif isinstance(ctype, type) and issubclass(ctype, ctypes.Structure):
        for field, ftype, *_ in ctype._fields_:
            here = f"{path}.{field}"
            x, y = getattr(a, field), getattr(b, field)
            if isinstance(ftype, type) and issubclass(ftype, ctypes.Union):
                member = _union_member(a, field)
                assert member == _union_member(b, field), here
                if member is not None:
                    mtype = dict((f, t) for f, t, *_ in ftype._fields_)[member]
                    same_memory(getattr(x, member), getattr(y, member), mtype, f"{here}.{member}")
            elif isinstance(ftype, type) and issubclass(ftype, ctypes._Pointer):
                n = COUNTS[(ctype, field)](a)
                assert n == COUNTS[(ctype, field)](b), here
                for k in range(n):
                    same_memory(x[k], y[k], ftype._type_, f"{here}[{k}]")
            else:
                same_memory(x, y, ftype, here)
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def compiled_plan(plan: Any, profile: str | None = None) -> tuple[ctypes.CDLL, Any]:
    require_compiler()
    header, source = plan_source(plan, profile)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "aek_strategy.h").write_text(header, encoding="utf-8")
        (folder / "aek_strategy.c").write_text(source, encoding="utf-8")
        lib = ctypes.CDLL(str(cbuild.build([folder / "aek_strategy.c"], "aek_plan_test",
                                           includes=(folder,))))
    return lib, S.CPlan.in_dll(lib, PLAN_SYMBOL)


def doc_strategies() -> list[tuple[str, str]]:
    """The language reference's examples that are runnable strategies (not libraries)."""
    text = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
    out = []
    for m in DOCS_FENCE.finditer(text):
        source = m.group(1)
        if source.startswith("# file:") or "\nsection " not in "\n" + source:
            continue
        out.append((f"language.md:{text[:m.start()].count(chr(10)) + 1}", source))
    return out


def _all_doc_examples() -> list[str]:
    return [m.group(1) for md in sorted((ROOT / "docs").rglob("*.md"))
            for m in DOCS_FENCE.finditer(md.read_text(encoding="utf-8"))]


# an example whose first line is `# file: NAME.aek` is a library that other examples import
NAMED = {m.group(1): s for s in _all_doc_examples() if (m := re.match(r"# file: (\S+\.aek)\n", s))}


def plan_of(where: str, source: str) -> Any:
    loaded = load(where, source, NAMED, places=map_places)
    assert loaded.ok and loaded.checked is not None, loaded.diagnostics
    return compile_plan(loaded.checked)


DOC_PLANS = doc_strategies()


def test_the_reference_gives_many_strategies() -> None:
    assert len(DOC_PLANS) >= 30


@pytest.mark.parametrize("name", ["out_2010", "in_2010"])
def test_the_shipped_strategies_source_is_their_tables(name: str) -> None:
    plan = compile_plan(load_strategy(str(ROOT / "courses" / f"{name}.aek")).checked)
    _lib, c = compiled_plan(plan)
    tables = Tables(plan)
    same_memory(c, tables.c, S.CPlan, "plan")
    assert c.n_items == len(plan.items) > 20
    assert [c.item_names[k].decode() for k in range(c.n_item_names)] == tables.names


def test_the_colour_and_imu_fields_are_in_the_source_as_in_the_tables() -> None:
    plan = compile_plan(load_strategy(str(ROOT / "tests" / "data" / "spike_colour.aek")).checked)
    _lib, c = compiled_plan(plan)
    same_memory(c, Tables(plan).c, S.CPlan, "plan")
    assert (c.heading, c.rgb, c.n_hues) == (1, 1, len(plan.light.hues))
    assert [(c.hues[k].color, c.hues[k].lo_deg, c.hues[k].hi_deg) for k in range(c.n_hues)] == \
        [(COLOR_CODES[h.name], h.lo_deg, h.hi_deg) for h in plan.light.hues]
    _header, source = plan_source(plan)
    for text in (".heading = AEK_HEADING_IMU", ".rgb = 1", ".color = AEK_LIGHT_RED, .lo_deg = 330.0",
                 ".saturation_pct = 35.0", ".brightness_pct = 10.0"):
        assert text in source, text
    # a strategy that names no hue's colour: the wheels' heading, the colour sensor unread
    plan = compile_plan(load_strategy(str(ROOT / "courses" / "out_2010.aek")).checked)
    assert (Tables(plan).c.heading, Tables(plan).c.rgb) == (0, 0)
    source = plan_source(plan)[1]
    assert "AEK_HEADING_" not in source and ".rgb =" not in source


def test_every_reference_example_exports_to_its_tables() -> None:
    kinds: set[str] = set()
    for where, source in DOC_PLANS:
        plan = plan_of(where, source)
        for profile in plan.profiles:
            _lib, c = compiled_plan(plan, profile)
            same_memory(c, Tables(plan, profile).c, S.CPlan, where)
        kinds |= {it.method.kind for it in plan.items if hasattr(it, "method")}
        kinds |= {e.kind for it in plan.items for e in getattr(it, "conditions", ())}
    # every method and every end condition is among them
    assert {"trace", "navigate", "turn", "straight", "stop", "scan"} <= kinds
    assert {"area", "distance", "time", "color", "step", "turned", "sonar", "pitch"} <= kinds


def test_the_source_names_its_blocks_and_escapes_their_utf8() -> None:
    plan = compile_plan(load_strategy(str(ROOT / "courses" / "in_2010.aek")).checked)
    _header, source = plan_source(plan, origin="in_2010.aek")
    assert source.isascii() is False  # the comments show the names as text
    literals = [line for line in source.splitlines() if '"' in line and "/*" not in line.split('"')[0]]
    assert all(line.split("/*")[0].isascii() for line in literals)
    first = plan.items[0]
    assert f'/* 0: block "{first.name}" in section {first.section} */' in source
    assert c_string(first.name.encode()) in source


@given(st.floats(allow_nan=False))
@example(-0.0)
@example(5e-324)
@example(math.inf)
def test_a_real_constant_reads_back_as_the_same_double(x: float) -> None:
    text = c_real(x)
    if math.isinf(x):
        assert text == ("HUGE_VAL" if x > 0 else "-HUGE_VAL")
    else:
        assert struct.pack("<d", float(text)) == struct.pack("<d", x)
        assert re.fullmatch(r"-?\d+(\.\d+)?(e[-+]?\d+)?|-?\d\.?\d*e[-+]?\d+", text), text


def test_a_nan_is_no_constant() -> None:
    with pytest.raises(ValueError, match="NaN"):
        c_real(math.nan)


@given(st.binary(max_size=40) | st.text(max_size=20).map(lambda s: s.encode("utf-8")))
@example(b'??=')
@example(b'"\\\n\0')
def test_a_string_literal_is_ascii_and_reads_back_as_its_bytes(raw: bytes) -> None:
    literal = c_string(raw)
    assert literal.isascii() and "?" not in literal[1:-1] and "\n" not in literal
    assert ast.literal_eval("b" + literal) == raw  # C's and Python's escapes agree on these


def test_the_source_compiles_for_the_robot_and_the_host(tmp_path: Path) -> None:
    cc = require_compiler()
    plan = compile_plan(load_strategy(str(ROOT / "courses" / "out_2010.aek")).checked)
    header, source = plan_source(plan)
    (tmp_path / "aek_strategy.h").write_text(header, encoding="utf-8")
    (tmp_path / "aek_strategy.c").write_text(source, encoding="utf-8")
    for real in ([], ["-DAEK_REAL_DOUBLE"]):
        done = subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", *real,
                               "-I", str(cbuild.RUNTIME_DIR), "-I", str(tmp_path), "-c",
                               str(tmp_path / "aek_strategy.c"), "-o", str(tmp_path / "s.o")],
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr


# ---- the command ------------------------------------------------------------------------------------

def sizeof_runtime(folder: Path, tmp: Path, *defines: str) -> int:
    cc = require_compiler()
    probe = tmp / "probe.c"
    probe.write_text('#include <stdio.h>\n#include "aek_runtime.h"\n'
                     'int main(void) { printf("%lu", (unsigned long)sizeof(aek_runtime)); return 0; }\n')
    exe = tmp / "probe"
    done = subprocess.run([cc, "-std=c99", *defines, "-I", str(folder / "strategy"),
                           "-I", str(folder / "runtime"), str(probe), "-o", str(exe)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return int(subprocess.run([str(exe)], capture_output=True, text=True).stdout)


@pytest.mark.parametrize("name", ["out_2010", "in_2010"])
def test_the_exported_folder_builds_with_make(tmp_path: Path, name: str) -> None:
    require_compiler()
    out = tmp_path / "robot"
    r = aek("export", f"courses/{name}.aek", "--target", "c", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert f"wrote {out}:" in r.stdout
    runtime = sorted(p.name for p in cbuild.RUNTIME_DIR.iterdir() if p.suffix in (".c", ".h"))
    assert sorted(p.name for p in (out / "runtime").iterdir()) == runtime
    for f in runtime:
        assert (out / "runtime" / f).read_bytes() == (cbuild.RUNTIME_DIR / f).read_bytes()
    assert (out / MARKER).is_file() and (out / "README.md").is_file()
    make = shutil.which("make")
    assert make is not None, "make is needed to build an export (CI installs it)"
    done = subprocess.run([make, "-C", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    assert (out / "libaek.a").stat().st_size > 10_000
    # the fitted sizes: the robot's runtime is a small part of the NXT's 64 KB
    plan = compile_plan(load_strategy(str(ROOT / "courses" / f"{name}.aek")).checked)
    fitted = sizeof_runtime(out, tmp_path, "-DAEK_USE_CONFIG")
    host = sizeof_runtime(out, tmp_path)
    assert fitted < 16_000 < 100_000 < host
    assert sizes(plan)["AEK_RUNTIME_ITEMS_MAX"] == len(plan.items)


def test_the_fitted_sizes_fit_the_plan() -> None:
    plan = compile_plan(load_strategy(str(ROOT / "courses" / "in_2010.aek")).checked)
    got = sizes(plan)
    blocks = [it for it in plan.items if hasattr(it, "conditions")]
    assert got["AEK_CONDITIONS_MAX"] == max(len(b.conditions) for b in blocks)
    assert got["AEK_CORRECTIONS_MAX"] == max(len(b.corrections) for b in blocks)
    assert got["AEK_MOVING_AVERAGE_MAX_WINDOW"] == plan.light.smoothing
    assert got["AEK_PARTITION_WINDOWS_MAX"] == 2  # the enigma scan's two windows


def test_a_strategy_with_errors_exports_nothing(tmp_path: Path) -> None:
    bad = tmp_path / "bad.aek"
    bad.write_text('strategy "x"\nsection s { block "b" straight { speed 500 } }\n', encoding="utf-8")
    out = tmp_path / "out"
    r = aek("export", str(bad), "-o", str(out))
    assert r.returncode == 1
    assert "bad.aek:2:" in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


def test_a_foreign_folder_is_never_replaced_and_an_export_is_replaced_whole(tmp_path: Path) -> None:
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me", encoding="utf-8")
    r = aek("export", "courses/out_2010.aek", "-o", str(foreign))
    assert r.returncode == 2 and "not written by `aek export`" in r.stderr
    assert [p.name for p in foreign.iterdir()] == ["notes.txt"]

    out = tmp_path / "robot"
    assert aek("export", "courses/out_2010.aek", "-o", str(out)).returncode == 0
    (out / "strategy" / "stale.c").write_text("old", encoding="utf-8")
    assert aek("export", "courses/in_2010.aek", "-o", str(out)).returncode == 0
    assert not (out / "strategy" / "stale.c").exists()
    assert "IN 2010" in (out / "strategy" / "aek_strategy.c").read_text(encoding="utf-8")
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no staging left


@pytest.mark.parametrize(("args", "message"), [
    (["--profile", "nope"], "unknown profile `nope`"),
    (["--target", "rust"], "invalid choice: 'rust'"),
])
def test_bad_options_are_usage_errors(tmp_path: Path, args: list[str], message: str) -> None:
    r = aek("export", "courses/out_2010.aek", "-o", str(tmp_path / "x"), *args)
    assert r.returncode == 2 and message in r.stderr
    assert not (tmp_path / "x").exists()


def test_an_unwritable_place_is_a_clear_error(tmp_path: Path) -> None:
    afile = tmp_path / "file"
    afile.write_text("", encoding="utf-8")
    r = aek("export", "courses/out_2010.aek", "-o", str(afile / "sub"))
    assert r.returncode == 2 and "cannot be written" in r.stderr and "Traceback" not in r.stderr
    r = aek("export", "courses/out_2010.aek", "-o", str(afile))
    assert r.returncode == 2 and "is not a folder" in r.stderr
