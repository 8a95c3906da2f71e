"""Fixtures shared by the simulator's tests."""

from __future__ import annotations

import pytest

from aekrunner.sim import raster, spot


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A private disk cache and empty memory caches (rasters and spot tables), counters from zero."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    raster.clear_memory_cache()
    monkeypatch.setattr(raster, "STATS", raster.CacheStats())
    monkeypatch.setattr(spot, "STATS", raster.CacheStats())
    yield tmp_path / "xdg" / "aekrunner"
    raster.clear_memory_cache()
