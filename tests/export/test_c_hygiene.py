"""The C runtime's sources themselves: a C compiler is there, the ctypes mirrors
(aekrunner/export/cstructs.py) match the headers byte for byte, and every module is fit for the
robot: no heap, no stdio, no mutable global state, only the includes and libm calls it needs, and
a strict build both with `real` as double (the host) and as float (the robot).

No C compiler is a failure here, not a skip.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from c_helpers import (
    REALS,
    check_compiles_alone,
    check_layout,
    check_no_heap_no_stdio_no_mutable_statics,
    require_compiler,
)

from aekrunner.export.cbuild import RUNTIME_DIR
from aekrunner.export.cstructs import MIRRORS


def _f(*names: str) -> tuple[str, ...]:
    """Each libm function in its double and its float form."""
    return tuple(n + s for n in names for s in ("", "f"))


# module: (the headers it may include, the functions outside the runtime it may call)
MODULES: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "aek_balancer": (("aek_real.h", "math.h", "aek_balancer.h"), ()),
    "aek_odometry": (("aek_real.h", "math.h", "aek_odometry.h"), _f("sin", "cos", "sincos")),
    "aek_light": (("aek_real.h", "math.h", "aek_light.h"), ()),
    "aek_geometry": (("aek_real.h", "math.h", "float.h", "stddef.h", "aek_geometry.h"), _f("floor", "fabs")),
    "aek_correction": (("aek_real.h", "math.h", "float.h", "stddef.h", "stdint.h", "aek_geometry.h",
                        "aek_correction.h"), _f("floor", "fabs")),
    "aek_partition": (("aek_real.h", "math.h", "float.h", "stddef.h", "stdint.h", "aek_partition.h"),
                      _f("floor", "fabs")),
    "aek_controllers": (("aek_real.h", "aek_state.h", "aek_partition.h", "aek_geometry.h",
                         "aek_controllers.h", "math.h", "float.h"), _f("atan2", "fabs", "copysign")),
    # memset: what the compiler makes of a zeroing loop
    "aek_conditions": (("aek_real.h", "aek_state.h", "aek_geometry.h", "aek_light.h", "aek_conditions.h",
                        "math.h", "float.h", "stddef.h", "stdint.h"),
                       (*_f("fabs", "sqrt", "round"), "memset")),
}
HEADERS = sorted(p.name for p in RUNTIME_DIR.glob("*.h"))


def test_a_c_compiler_is_present():
    require_compiler()


def test_struct_mirrors_match_the_headers(tmp_path):
    assert len(MIRRORS) >= 50
    check_layout(MIRRORS, HEADERS, tmp_path)


@pytest.mark.parametrize("path", [RUNTIME_DIR / f"{m}{ext}" for m in MODULES for ext in (".c", ".h")],
                         ids=lambda p: p.name)
def test_no_heap_no_stdio_no_mutable_statics(path: Path):
    check_no_heap_no_stdio_no_mutable_statics(path, MODULES[path.stem][0])


@pytest.mark.parametrize("real_flag", REALS)
@pytest.mark.parametrize("module", list(MODULES))
def test_each_module_compiles_alone_strictly_without_state_or_calls_out(module, real_flag, tmp_path):
    check_compiles_alone(RUNTIME_DIR / f"{module}.c", real_flag, tmp_path, MODULES[module][1])
