"""Parse + validate speed on a generated 10,000-line strategy, against bare Lark parsing.

Prints lines/s for aek (parse, AST, validate) and for Lark alone on the same
text, and their ratio; then the wall time of `aek check` on a shipped file as a
whole process, next to a bare `python -c pass` start-up as its baseline.
Targets: at least 10,000 lines/s, and at least 0.6 of Lark's speed (Lark's own LALR parser of
the grammar with its basic lexer, which is what `aek check`'s fast path reproduces with its own
lexer and Lark's stand-alone parser: dsl/fastparse.py); `aek check` at most 0.15 s
(bench_startup.py measures it more carefully). The process figure is for the README's install
(`pip install .`); an editable install adds its import hook to every start-up.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

from aekrunner.dsl.grammar import build_lark
from aekrunner.dsl.load import load

ROOT = Path(__file__).resolve().parents[1]

SECTION = '''section s{n} {{
  # section {n}: trace, navigate, turn, then branch onward
  block "トレース{n}" trace left {{
    speed FAST
    pd 0.8 20.0
    target 50 %
    pwm_offset 2
    correct O
    until {{
      distance 1200 mm
      color gray for 3 -> s{next}
      time 8 s -> abort "lost the line"
    }}
  }}
  block "ナビ{n}" navigate to ({x} mm, {y} mm) {{
    speed 50
    pd 0.8 20.0
    until {{
      area circle ({x} mm, {y} mm) r 30 mm
      time 5 s -> s{next}."トレース{next}"
    }}
  }}
  block "旋回{n}" turn by 90 deg {{
    speed 30
    tolerance 2 deg
    until turned 90 deg
  }}
}}
'''

HEADER = '''strategy "generated"
course etrobo2010 out
const FAST = 80
light { white 420 black 780 gray 610 smoothing 4 }
correction O { heading 180 deg y 3405 mm within rect (900 mm, 3340 mm) .. (2600 mm, 3470 mm) }
'''


def generate(lines: int) -> str:
    parts, n = [HEADER], 0
    per = SECTION.count("\n")
    while (n + 1) * per + HEADER.count("\n") <= lines:
        parts.append(SECTION.format(n=n, next=n + 1, x=100 + n % 50, y=200 + n % 70))
        n += 1
    parts.append(f'section s{n} {{ block "トレース{n}" stop {{ until time 1 s -> finish }} }}\n')
    return "".join(parts)


def best_of(fn, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    text = generate(10_000)
    n_lines = text.count("\n")
    lark = build_lark("basic")  # bare Lark: the tree `aek check`'s fast path builds
    lark.parse(text)  # warm up
    loaded = load("bench.aek", text)
    assert loaded.ok, loaded.diagnostics[:3]
    t_lark = best_of(lambda: lark.parse(text))
    t_aek = best_of(lambda: load("bench.aek", text))
    print(f"text: {n_lines} lines")
    print(f"lark parse only (baseline): {n_lines / t_lark:10,.0f} lines/s")
    print(f"aek parse + validate:       {n_lines / t_aek:10,.0f} lines/s   (target >= 10,000)")
    print(f"ratio aek / lark:           {t_lark / t_aek:10.2f}   (target >= 0.6)")

    shipped = str(ROOT / "courses" / "out_2010.aek")
    cmd = [sys.executable, "-m", "aekrunner.cli", "check", "-q", shipped]
    base = [sys.executable, "-c", "pass"]
    subprocess.run(cmd, check=True)  # warm the grammar cache

    def wall(argv):
        samples = []
        for _ in range(9):
            t = time.perf_counter()
            subprocess.run(argv, check=True)
            samples.append(time.perf_counter() - t)
        return statistics.median(samples)

    t_check, t_python = wall(cmd), wall(base)
    print(f"python start-up (baseline): {t_python:10.3f} s")
    print(f"aek check out_2010.aek:     {t_check:10.3f} s   (target <= 0.15 s)")


if __name__ == "__main__":
    main()
