"""The map's places, cached for `aek check`: a cached entry gives the places that building them
gives, a damaged entry is made again, and a changed map file is read again."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from aekrunner.common import MapRef, load_strategy
from aekrunner.placecache import cached_places, places_from, places_to
from aekrunner.run.places import places_in

MAP = Path(__file__).resolve().parents[1] / "aekrunner" / "sim" / "maps" / "etrobo2010.toml"


def _build(calls: list, side: str = "out"):
    def build():
        calls.append(side)
        return places_in(MapRef("etrobo2010").load(), side)
    return build


def test_the_json_form_gives_back_the_same_places():
    for side in ("in", "out"):
        places = places_in(MapRef("etrobo2010").load(), side)
        assert places_from(places_to(places)) == places


def test_an_entry_is_built_once_then_read(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    calls: list = []
    first = cached_places(MAP, "out", _build(calls))
    again = cached_places(MAP, "out", _build(calls))
    assert calls == ["out"] and again == first
    (entry,) = (tmp_path / "aekrunner").glob("aek_places_*.json")
    entry.write_text("{ not json", encoding="utf-8")  # damaged: made again
    assert cached_places(MAP, "out", _build(calls)) == first and calls == ["out", "out"]


def test_a_changed_map_file_is_read_again(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    copy = tmp_path / "home.toml"
    shutil.copyfile(MAP, copy)
    calls: list = []
    cached_places(copy, "out", _build(calls))
    st = copy.stat()
    os.utime(copy, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))
    cached_places(copy, "out", _build(calls))
    assert calls == ["out", "out"]


def test_a_strategy_gets_the_same_plan_from_a_cold_and_a_warm_cache(tmp_path, monkeypatch):
    from aekrunner.dsl.compile import compile_plan

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    text = ('strategy "s"\ncourse etrobo2010 out\nsection start {\n  block "a" navigate to map.loop {\n'
            "    speed 30\n    pd    1.0 1.0\n    until area along 1 m .. 2 m -> finish\n  }\n}\n")
    cold = compile_plan(load_strategy("s.aek", text).checked)
    warm = compile_plan(load_strategy("s.aek", text).checked)
    assert list((tmp_path / "aekrunner").glob("aek_places_*.json"))
    assert cold == warm
