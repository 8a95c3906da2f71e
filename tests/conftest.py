"""What tests in several folders share."""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest

import aekrunner.common  # noqa: F401  # registers the map's places with the language (dsl/places.py)

NO_DAC = "-dac_override,-dac_read_search"  # the capabilities that let root read a mode-000 file


@pytest.fixture(scope="session")
def unprivileged() -> list[str] | None:
    """A prefix that runs a command without the right to ignore file modes: [] when we are not
    root (the mode alone stops a read), `setpriv` dropping root's capabilities, or None when root
    cannot drop them (a mode-000 file stays readable)."""
    if os.geteuid() != 0:
        return []
    if shutil.which("setpriv") is None:
        return None
    r = subprocess.run(["setpriv", f"--bounding-set={NO_DAC}", "true"], capture_output=True)
    return ["setpriv", f"--bounding-set={NO_DAC}"] if r.returncode == 0 else None
