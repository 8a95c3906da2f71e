"""Checking a chain of imports 20 files deep, against the same definitions in one file.

Each of 20 libraries imports the next and holds a profile, a correction point and ten constants
(the last one the light calibration); the strategy imports the first. Prints the best of several
`aek check` processes on the chain and on one file with every definition written in it (the
baseline, measured in the same run), their ratio, and the in-process load time of each.
Target: the chain checked in under a second (docs: issue "Strategies without copy and paste").
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from aekrunner.dsl.load import load

DEPTH = 20
RUNS = 7

STRATEGY = '''strategy "chain"
course etrobo2010 out
{head}
section start {{
  block "走る" trace left {{
    speed C0_0
    pd    0.8 20.0
    correct O0
    until distance 500 mm -> finish
  }}
}}
'''


def library(i: int) -> str:
    consts = "".join(f"const C{i}_{k} = {10 + k}\n" for k in range(10))
    nxt = f'import "lib{i + 1:02d}.aek"\n' if i + 1 < DEPTH else "light {\n  white 420\n  black 780\n}\n"
    return (f'library "lib{i}"\n{nxt}profile p{i} {{\n  wheel_radius 40 mm\n  half_tread 81 mm\n}}\n'
            f"correction O{i} {{ heading 180 deg  within rect (0 mm, 0 mm) .. (100 mm, 100 mm) }}\n"
            + consts)


def best_check(path: Path) -> float:
    times = []
    for _ in range(RUNS):
        t = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "aekrunner.cli", "check", str(path)],
                           capture_output=True, text=True)
        times.append(time.perf_counter() - t)
        if r.returncode != 0:
            raise SystemExit(f"aek check {path} failed:\n{r.stderr}")
    return min(times)


def best_load(path: Path) -> float:
    times = []
    for _ in range(RUNS):
        t = time.perf_counter()
        loaded = load(str(path))
        times.append(time.perf_counter() - t)
        assert loaded.ok, loaded.diagnostics
    return min(times)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for i in range(DEPTH):
            (folder / f"lib{i:02d}.aek").write_text(library(i), encoding="utf-8")
        (folder / "chain.aek").write_text(STRATEGY.format(head='import "lib00.aek"\n'), encoding="utf-8")
        inline = "".join(library(i).split("\n", 1)[1].replace(f'import "lib{i + 1:02d}.aek"\n', "")
                         for i in range(DEPTH))
        (folder / "one.aek").write_text(STRATEGY.format(head=inline), encoding="utf-8")
        chain, one = best_check(folder / "chain.aek"), best_check(folder / "one.aek")
        chain_in, one_in = best_load(folder / "chain.aek"), best_load(folder / "one.aek")
    print(f"aek check, a chain of {DEPTH} imports: {chain:.3f} s (target: under 1 s)")
    print(f"aek check, the same in one file (baseline): {one:.3f} s")
    print(f"ratio chain / one file: {chain / one:.2f}")
    print(f"in process: load of the chain {1000 * chain_in:.1f} ms, of one file {1000 * one_in:.1f} ms "
          f"(ratio {chain_in / one_in:.2f})")


if __name__ == "__main__":
    main()
