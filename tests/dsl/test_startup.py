"""`aek check` starts quickly: it imports only the DSL stack, never the runtime, the simulator or
their heavy dependencies, and never asks whether the compiled build is stale (that hashes the
compiled modules' sources: aekrunner/native.py). benchmarks/bench_startup.py measures the time."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
STRATEGY = ROOT / "courses" / "out_2010.aek"

# runs `aek check` in a fresh process and reports what it loaded and whether it hashed anything
PROBE = """
import json, sys
from aekrunner import native

hashed = []
digest = native.digest
native.digest = lambda path: hashed.append(str(path)) or digest(path)
from aekrunner.cli import main

status = main(sys.argv[1:])
from aekrunner.dsl import grammar

built = [name for name in ("fast_parser", "parser") if getattr(grammar, name).cache_info().currsize]
print(json.dumps({"status": status, "modules": sorted(sys.modules), "hashed": hashed,
                  "parsers": built,
                  "decided": native.CHOOSER.compiled is not None,
                  "interegular": type(sys.modules.get("interegular")).__name__}))
"""

HEAVY = ("matplotlib", "numpy", "pymunk", "tqdm", "dask", "aekrunner.runtime", "aekrunner.sim",
         "aekrunner.plan")  # the plan: some thirty dataclasses to build, which check never uses
# other commands' modules, imported by their handlers only
OTHER_COMMANDS = ("aekrunner.sweep", "aekrunner.calibrate", "aekrunner.viewer", "aekrunner.run")


def _probe(tmp_path: Path, *args: str, pure: bool = False) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "AEK_PURE_PYTHON"}
    if pure:
        env["AEK_PURE_PYTHON"] = "1"
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")  # a grammar cache of the test's own
    r = subprocess.run([sys.executable, "-c", PROBE, *args], capture_output=True, text=True,
                       cwd=ROOT, env=env, timeout=120, check=False)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.splitlines()[-1])


def _loaded(modules: list[str], names: tuple[str, ...]) -> list[str]:
    return [m for m in modules if any(m == n or m.startswith(n + ".") for n in names)]


# what the first check of a strategy that names its map's places (`map.loop`) loads to read them:
# the map format and the places' builder, once; then they come from the cache (placecache.py)
MAP_FORMAT = ["aekrunner.run", "aekrunner.run.places", "aekrunner.sim", "aekrunner.sim.maps"]


@pytest.mark.parametrize("pure", [False, True], ids=["as-installed", "pure-python"])
def test_check_imports_nothing_heavy_and_hashes_nothing(tmp_path, pure):
    first = _probe(tmp_path, "check", "-q", str(STRATEGY), pure=pure)
    assert first["status"] == 0
    assert sorted(_loaded(first["modules"], HEAVY + OTHER_COMMANDS)) == MAP_FORMAT
    got = _probe(tmp_path, "check", "-q", str(STRATEGY), pure=pure)  # the same cache, now warm
    assert got["status"] == 0
    assert _loaded(got["modules"], HEAVY) == []
    assert _loaded(got["modules"], OTHER_COMMANDS) == []
    assert got["hashed"] == [] and not got["decided"]  # the compiled build was never consulted


def test_check_with_errors_and_json_output_stays_light(tmp_path):
    bad = tmp_path / "bad.aek"
    bad.write_text(STRATEGY.read_text(encoding="utf-8").replace("section", "sectoin", 1),
                   encoding="utf-8")
    got = _probe(tmp_path, "check", "--format", "json", str(bad))
    assert got["status"] == 1
    assert _loaded(got["modules"], HEAVY + OTHER_COMMANDS) == []
    assert got["hashed"] == []


def test_check_reads_a_map_file_with_the_map_format_alone(tmp_path):
    """A strategy that names a map file has it checked: sim.maps is loaded for that (it needs
    neither numpy nor pymunk), and nothing else of the simulator. A built-in map name is only
    looked up (the first test above)."""
    garage = ROOT / "tests" / "data" / "garage.aek"
    got = _probe(tmp_path, "check", "-q", str(garage))
    assert got["status"] == 0
    assert _loaded(got["modules"], ("aekrunner.sim",)) == ["aekrunner.sim", "aekrunner.sim.maps"]
    assert _loaded(got["modules"], tuple(h for h in HEAVY if h != "aekrunner.sim") + OTHER_COMMANDS) == []


def test_check_of_a_clean_file_loads_only_the_fast_parser(tmp_path):
    """Each parser's tables cost a cache load (about 10 ms): a text the basic lexer parses never
    needs the contextual parser, which only a keyword used as a name or an error calls for."""
    got = _probe(tmp_path, "check", "-q", str(STRATEGY))
    assert got["status"] == 0 and got["parsers"] == ["fast_parser"]
    named = tmp_path / "named.aek"
    named.write_text('strategy "s"\nconst time = 5 s\nsection main { block "b" stop '
                     '{ until time time -> finish } }\n', encoding="utf-8")
    got = _probe(tmp_path, "check", "-q", str(named))
    assert got["status"] == 0 and got["parsers"] == ["fast_parser", "parser"]


def test_a_clean_file_is_checked_without_lark_once_the_fast_parser_is_cached(tmp_path):
    """The first check generates the fast path's module with Lark (fastparse.py); every later
    one imports that module alone: neither Lark nor interegular."""
    first = _probe(tmp_path, "check", "-q", str(STRATEGY))
    assert first["status"] == 0 and "lark" in first["modules"]
    assert list((tmp_path / "cache" / "aekrunner").glob("aek_fastparse_*.py"))
    second = _probe(tmp_path, "check", "-q", str(STRATEGY))
    assert second["status"] == 0
    assert _loaded(second["modules"], ("lark",)) == []
    assert second["interegular"] == "_Deferred"  # the stand-in of grammar.py, never used


def test_the_contextual_parser_from_its_cache_needs_no_interegular(tmp_path):
    """Lark imports interegular for strict mode's terminal collision check, which only building
    the tables runs: the first check that needs the contextual parser builds them (and needs
    it), the next loads them."""
    named = tmp_path / "named.aek"
    named.write_text('strategy "s"\nconst time = 5 s\nsection main { block "b" stop '
                     '{ until time time -> finish } }\n', encoding="utf-8")
    first = _probe(tmp_path, "check", "-q", str(named))
    assert first["status"] == 0
    assert list((tmp_path / "cache" / "aekrunner").glob("grammar-*.cache"))
    second = _probe(tmp_path, "check", "-q", str(named))
    assert second["status"] == 0 and "lark" in second["modules"]
    assert second["interegular"] == "_Deferred"  # the stand-in, never used
    assert [m for m in second["modules"] if m.startswith("interegular.")] == []


def test_strict_mode_still_checks_collisions_after_the_deferral():
    code = """
import aekrunner.dsl.grammar
from lark import Lark
from lark.exceptions import LexError
try:
    Lark('start: A B\\nA: /a/\\nB: /a+/', parser='lalr', lexer='basic', strict=True)
except LexError as exc:
    print('collision' if 'Collision' in str(exc) else exc)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                       timeout=120, check=False)
    assert r.stdout.strip() == "collision", r.stderr
