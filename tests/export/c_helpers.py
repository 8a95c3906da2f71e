"""What the C runtime's tests share: the bit comparison of doubles, the library fixture, the layout
probe of the ctypes mirrors (aekrunner/export/cstructs.py) and the C hygiene checks.

Imported as a top-level module (pytest puts this folder on sys.path, as for tests/dsl/dsl_helpers).
No C compiler is a failure in these tests, not a skip: CI installs gcc.
"""

from __future__ import annotations

import ctypes
import math
import re
import struct
import subprocess
from collections.abc import Iterable, Mapping
from pathlib import Path

import pytest

from aekrunner.export.cbuild import FLAGS, RUNTIME_DIR, NoCompiler, build, compiler

Mirror = type[ctypes.Structure | ctypes.Union]


# ---- comparing doubles ----------------------------------------------------------------------------

def bits(x: float) -> bytes:
    return struct.pack("<d", x)


def same(py: float, c: float, what: str = "", *, any_nan: bool = True) -> None:
    """Bit-identical doubles (so -0.0 is not 0.0), except that any NaN matches any NaN unless
    `any_nan` is false (then a NaN must be the same NaN).

    A NaN's sign and payload are not compared by default: when two NaNs with different payloads
    meet in an addition, x86 returns the first operand's, and which operand is first is the
    compiler's choice (it may commute a + b, in CPython's float_add as in the C runtime); IEEE 754
    leaves it open, and CPython's atan2 returns its own NaN.
    """
    if any_nan and math.isnan(py) and math.isnan(c):
        return
    assert bits(py) == bits(c), f"{what}: Python {py!r} ({bits(py).hex()}) != C {c!r} ({bits(c).hex()})"


# ---- the library ----------------------------------------------------------------------------------

def require_compiler() -> str:
    """The C compiler, or the test fails (the C runtime's tests must not pass silently)."""
    try:
        return compiler()
    except NoCompiler as e:
        pytest.fail(f"the C runtime cannot be tested: {e}")


def load_library(sources: Iterable[Path], name: str,
                 signatures: Mapping[str, tuple[object, ...]] = {}) -> ctypes.CDLL:
    """The shared library of `sources` as cbuild builds it (cached), with each function of
    `signatures` ({name: (restype, *argtypes)}) typed; no compiler is a failure."""
    try:
        path = build(list(sources), name)
    except NoCompiler as e:
        pytest.fail(f"the C runtime cannot be tested: {e}")
    dll = ctypes.CDLL(str(path))
    for fn_name, (restype, *argtypes) in signatures.items():
        fn = getattr(dll, fn_name)
        fn.restype = restype
        fn.argtypes = argtypes
    return dll


# ---- the layout probe -----------------------------------------------------------------------------

def member_paths(mirror: Mirror, prefix: str = "", base: int = 0) -> list[tuple[str, int, int]]:
    """(member designator, offset, size) of every field, nested structs and unions included."""
    out = []
    for name, kind, *_ in mirror._fields_:
        path, offset = prefix + name, base + getattr(mirror, name).offset
        out.append((path, offset, ctypes.sizeof(kind)))
        if isinstance(kind, type) and issubclass(kind, ctypes.Structure | ctypes.Union):
            out.extend(member_paths(kind, path + ".", offset))
    return out


def layout_source(mirrors: Mapping[str, Mirror], headers: Iterable[str]) -> str:
    """C that reports sizeof, and offsetof and sizeof of every (nested) member, of every mirrored
    struct, so that a ctypes mirror that drifts from its header fails loudly instead of reading
    the wrong bytes."""
    lines = ["#include <stddef.h>", *[f'#include "{h}"' for h in headers]]
    for cname, mirror in mirrors.items():
        lines.append(f"size_t layout_{cname}__size(void) {{ return sizeof({cname}); }}")
        for k, (path, _, _) in enumerate(member_paths(mirror)):
            lines.append(f"size_t layout_{cname}_{k}_off(void) {{ return offsetof({cname}, {path}); }}")
            lines.append(f"size_t layout_{cname}_{k}_size(void) {{ return sizeof((({cname} *)0)->{path}); }}")
    return "\n".join(lines) + "\n"


def check_layout(mirrors: Mapping[str, Mirror], headers: Iterable[str], folder: Path) -> None:
    """Build the probe of `mirrors` (C struct name -> mirror) against `headers` and compare every
    size and offset with the mirrors'."""
    probe = folder / "aek_layout_probe.c"
    probe.write_text(layout_source(mirrors, headers), encoding="utf-8")
    lib = load_library([probe], "aek_layout_probe")
    for cname, mirror in mirrors.items():
        size = getattr(lib, f"layout_{cname}__size")
        size.restype = ctypes.c_size_t
        assert size() == ctypes.sizeof(mirror), cname
        for k, (path, offset, nbytes) in enumerate(member_paths(mirror)):
            off = getattr(lib, f"layout_{cname}_{k}_off")
            sz = getattr(lib, f"layout_{cname}_{k}_size")
            off.restype = sz.restype = ctypes.c_size_t
            assert (off(), sz()) == (offset, nbytes), f"{cname}.{path}"


# ---- hygiene --------------------------------------------------------------------------------------

def code_only(text: str) -> str:
    """The C text without comments and string literals (a comment may say "no malloc")."""
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    return re.sub(r'"(?:\\.|[^"\\])*"', '""', text)


NOT_EVEN_MENTIONED = ("malloc", "calloc", "realloc", "free", "printf", "fprintf", "puts")
FORBIDDEN = ("malloc", "calloc", "realloc", "free", "alloca", "printf", "fprintf", "sprintf",
             "snprintf", "puts", "fputs", "putchar", "exit", "abort")


def check_no_heap_no_stdio_no_mutable_statics(path: Path, includes: Iterable[str]) -> None:
    """No heap or stdio (not even mentioned in a comment), only the `includes`, and no static
    variable but constants."""
    text = path.read_text(encoding="utf-8")
    for name in NOT_EVEN_MENTIONED:
        assert not re.search(rf"\b{name}\b", text), f"{path.name} mentions {name}"
    code = code_only(text)
    for name in FORBIDDEN:
        assert not re.search(rf"\b{name}\b", code), f"{path.name} uses {name}"
    found = set(re.findall(r"#\s*include\s*[<\"]([^>\"]+)[>\"]", code))
    assert found <= set(includes), f"{path.name} includes {sorted(found - set(includes))}"
    assert not re.search(r"#\s*include\s*<(stdio|stdlib)\.h>", code), path.name
    # a `static` declaration without parentheses is a variable; only constants may be static
    assert not re.findall(r"\bstatic\s+(?!const\b)[^;(){}]*;", code), f"{path.name} has static state"


# the warnings of the strict builds: implicit double promotion, narrowing conversions, VLAs...
STRICT = ("-Wvla", "-Wconversion", "-Wshadow", "-Wstrict-prototypes", "-Wdouble-promotion")
REALS = ("-DAEK_REAL_DOUBLE", "-UAEK_REAL_DOUBLE")  # the host's build and the robot's (float)
STATE_KINDS = "DdBbCGgSsV"  # nm's data, bss, common and the like: mutable global state


def check_compiles_alone(source: Path, real_flag: str, folder: Path, calls: Iterable[str]) -> None:
    """`source` compiled alone and strict (also with `real` as float, where no value may be
    promoted to double): no warning, no data or bss symbol, and calls to nothing but the runtime
    (aek_*) and `calls`."""
    flags = [f for f in FLAGS if f not in ("-shared", "-DAEK_REAL_DOUBLE")]
    obj = folder / (source.stem + ".o")
    done = subprocess.run([require_compiler(), *flags, *STRICT, real_flag, "-c", "-I", str(RUNTIME_DIR),
                           "-o", str(obj), str(source)], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    nm = subprocess.run(["nm", str(obj)], capture_output=True, text=True)
    assert nm.returncode == 0, nm.stderr
    allowed = set(calls)
    for line in nm.stdout.splitlines():
        kind, symbol = line.split()[-2:]
        assert kind not in STATE_KINDS, f"{source.name} has state: {line}"
        if kind == "U":
            assert symbol.startswith("aek_") or symbol in allowed, f"{source.name} calls {line}"


SCAN_DECISION = '''
    strategy "scan"
    profile fake { drive direct }
    section look {
      block "scan" scan left {
        speed 40
        range 45 cm
        detect front from 0 deg to 30 deg
        detect side from 60 deg to 120 deg
        until turned 120 deg
      }
      decide "route" {
        when front and not side -> front_only
        when side or not front -> side_seen
        otherwise -> finish
      }
    }
    section front_only { block "a" stop { until time 10 ms -> finish } }
    section side_seen { block "b" stop { until time 10 ms -> finish } }
'''
"""A scan left and a decision on what it saw, for the tests that run it on both runtimes: a wall
ahead or beside the fake robot picks the section."""
