"""The shipped strategies as one text each, for the tests that edit one as a single file.

The shipped IN and OUT strategies import their robot from courses/robot_2010.aek. A test that
changes a profile, the light or a constant by editing the text, and loads it under another name
or from another folder, gets here the strategy with the library written in place of its import
line: the same definitions, so the same meaning (tests/dsl/test_imports.py shows that an
imported definition means what it means written in place).
"""

from __future__ import annotations

import re
from pathlib import Path

COURSES = Path(__file__).resolve().parents[1] / "courses"
IMPORT = re.compile(r'^import "([^"]+)"\n', re.M)


def standalone(name: str) -> str:
    """courses/NAME with each library it imports written in place of the import line."""
    def inline(m: re.Match) -> str:
        library = (COURSES / m.group(1)).read_text(encoding="utf-8")
        return re.sub(r'^library "[^"]*"\n', "", library, count=1, flags=re.M)

    return IMPORT.sub(inline, (COURSES / name).read_text(encoding="utf-8"))
