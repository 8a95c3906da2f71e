"""`aek map import` end to end, in a subprocess: the map written, and every bad drawing's code."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aekrunner import common
from aekrunner.mapimport import command
from aekrunner.sim.maps import load_map

from .drawings import course_svg, loop_length, loop_path

ROOT = Path(__file__).resolve().parents[2]
EXACT = loop_length(500, 400, 3500, 1600, 300)


def aek(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aekrunner.cli", "map", "import", *args],
                          capture_output=True, text=True, cwd=cwd, timeout=120,
                          env={**os.environ, "AEK_DEBUG": ""})


def test_the_exit_codes_are_the_commons():
    assert (command.OK, command.DRAWING_ERRORS, command.USAGE) == \
        (common.EXIT_OK, common.EXIT_FINDINGS, common.EXIT_USAGE)


def test_a_3_mb_drawing_imports_in_under_5_s_to_the_true_length(tmp_path):
    svg = course_svg(noise_count=21000)
    assert 2.8e6 < len(svg) < 3.5e6
    (tmp_path / "course.svg").write_text(svg)
    began = time.perf_counter()
    r = aek("course.svg", "--out", "course.toml", cwd=tmp_path)
    took = time.perf_counter() - began
    assert r.returncode == 0, r.stderr
    assert took < 5.0
    m = load_map(tmp_path / "course.toml")
    assert abs(m.line_of("l").length_mm - EXACT) <= 0.005 * EXACT
    assert (m.field.width_mm, m.field.height_mm, m.line.width_mm) == (4000, 2000, 20)
    start = m.line_of("l").start
    assert (start.x_mm, start.y_mm, start.heading_deg) == (800, 1600, 0)  # y up: the path's start
    assert m.floor.mat == "#2e8b3a" and "green" in m.description
    assert [(a.name, a.kind, a.colour) for a in m.areas] == [
        ("l band", "band", "#ffffff"), ("red 1", "circle", "#e60012"), ("blue 2", "circle", "#005aff")]
    band, red = m.areas[0], m.areas[1]
    assert band.width_mm == 320 and not band.over_line
    assert red.center == (2000, 1000) and red.radius_mm == 50 and red.over_line
    assert m.landmarks == ()


def test_coloured_shapes_become_areas_that_the_simulator_paints(tmp_path):
    extra = ('<rect x="100" y="100" width="80" height="40" fill="#ffd700"/>'
             '<rect x="300" y="100" width="80" height="40" fill="#ffd700" transform="rotate(30 340 120)"/>'
             '<polygon points="3700,100 3900,100 3800,250" fill="#0000ff"/>'
             '<ellipse cx="3000" cy="300" rx="40" ry="10" fill="#ff0000"/>'
             '<circle cx="3990" cy="1000" r="50" fill="#ff0000"/>'       # off the sheet: left out
             '<rect x="10" y="10" width="20" height="20" fill="#808080"/>')  # gray: no area
    (tmp_path / "c.svg").write_text(course_svg(extra=extra))
    r = aek("c.svg", "--out", "c.toml", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "7 coloured areas" in r.stdout
    m = load_map(tmp_path / "c.toml")
    kinds = [(a.name, a.kind) for a in m.areas]
    assert kinds == [("l band", "band"), ("red 1", "circle"), ("blue 2", "circle"), ("yellow 3", "rect"),
                     ("yellow 4", "polygon"), ("blue 5", "polygon"), ("red 6", "circle")]
    rect, turned, tri, ellipse = m.areas[3], m.areas[4], m.areas[5], m.areas[6]
    assert (rect.min, rect.max) == ((100, 1860), (180, 1900))     # y up
    assert len(turned.points) == 4 and len(tri.points) == 3
    assert ellipse.radius_mm == pytest.approx(20)
    from aekrunner.sim.raster import render_floor_rgb

    rgb = render_floor_rgb(m)
    assert tuple(int(rgb[k][int(1880 // 2), int(140 // 2)]) for k in range(3)) == (0xFF, 0xD7, 0x00)
    assert tuple(int(rgb[k][int(1800 // 2), int(3800 // 2)]) for k in range(3)) == (0x00, 0x00, 0xFF)
    assert tuple(int(rgb[k][int(1600 // 2), int(1000 // 2)]) for k in range(3)) == (15, 15, 15)   # line
    assert tuple(int(rgb[k][int(1700 // 2), int(1000 // 2)]) for k in range(3)) == (255, 255, 255)  # band


def test_transforms_px_units_start_and_side(tmp_path):
    (tmp_path / "c.svg").write_text(course_svg(units="px", group_transform="rotate(7 2000 1000)"))
    r = aek("c.svg", "--out", "c.toml", "--side", "r", "--start", "3450,1000", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    c = load_map(tmp_path / "c.toml").line_of("r")
    assert c.length_mm == pytest.approx(EXACT, rel=1e-3)
    assert c.nearest(3450, 1000)[0] == pytest.approx(0, abs=1) or c.nearest(3450, 1000)[1] > 10


def test_a_mirrored_pair_is_l_and_r(tmp_path):
    d = loop_path(300, 400, 1700, 1600, 300)
    mirror = (f'<path d="{d}" transform="matrix(-1 0 0 1 4000 0)" '
              'style="fill:none;stroke:#000;stroke-width:20"/>')
    (tmp_path / "pair.svg").write_text(course_svg(loop=(300, 400, 1700, 1600, 300), extra=mirror))
    r = aek("pair.svg", "--out", "pair.toml", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    m = load_map(tmp_path / "pair.toml")
    left, right = m.line_of("l"), m.line_of("r")
    assert left.length_mm == pytest.approx(right.length_mm, rel=1e-6)
    assert right.start.x_mm == pytest.approx(4000 - left.start.x_mm)
    assert right.start.heading_deg == pytest.approx((180 - left.start.heading_deg) % 360)


GOOD = course_svg()
BAD = [
    ("not-xml", "this is not a drawing", "I001", 1),
    ("unclosed", GOOD.replace("</svg>", ""), "I001", 1),
    ("not-svg", '<html xmlns="http://www.w3.org/1999/xhtml"><body/></html>', "I001", 1),
    ("entity", '<?xml version="1.0"?>\n<!DOCTYPE svg [<!ENTITY a "aaaa">]>\n<svg/>', "I002", 1),
    ("units", GOOD.replace('width="4000mm"', 'width="4000em"'), "I003", 1),
    ("path-data", GOOD.replace('id="line" d="M 800', 'id="line" d="M 800 X'), "I004", 1),
    ("transform", GOOD.replace('<g inkscape:label="course"', '<g transform="spin(3)"'), "I004", 1),
    ("no-line", GOOD.replace("stroke-width:20", "stroke-width:2"), "I005", 1),
    ("off-sheet", GOOD.replace('<g inkscape:label="course"', '<g transform="translate(3000 0)"'),
     "I006", 1),
    ("edge", GOOD.replace('width="4000mm"', 'width="3505mm"').replace("0 0 4000 2000", "0 0 3505 2000"),
     "I007", 1),
]


@pytest.mark.parametrize("name, text, code, status", BAD, ids=[b[0] for b in BAD])
def test_a_bad_drawing_is_a_diagnostic(tmp_path, name, text, code, status):
    (tmp_path / "bad.svg").write_text(text)
    r = aek("bad.svg", "--out", "bad.toml", cwd=tmp_path)
    assert r.returncode == status, r.stderr
    assert f"error[{code}]" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "bad.toml").exists()


def test_malformed_path_data_is_shown_at_its_line_and_column(tmp_path):
    text = GOOD.replace('id="line" d="M 800', 'id="line" d="M 800 X')
    (tmp_path / "bad.svg").write_text(text)
    r = aek("bad.svg", "--out", "bad.toml", cwd=tmp_path)
    line = next(n for n, s in enumerate(text.splitlines(), 1) if 'id="line"' in s)
    col = text.splitlines()[line - 1].index("X") + 1
    assert f"bad.svg:{line}:{col}" in r.stderr and "unexpected `X`" in r.stderr


def test_the_line_width_option_finds_a_thinner_line(tmp_path):
    (tmp_path / "thin.svg").write_text(GOOD.replace("stroke-width:20", "stroke-width:2"))
    r = aek("thin.svg", "--out", "thin.toml", "--line-width", "2", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert load_map(tmp_path / "thin.toml").line.width_mm == 2


@pytest.mark.parametrize("args", [["missing.svg", "--out", "x.toml"],
                                  ["good.svg", "--out", "no/such/dir/x.toml"],
                                  ["good.svg", "--out", "x.toml", "--line-width", "-3"],
                                  ["good.svg", "--out", "x.toml", "--start", "a,b"],
                                  ["good.svg"]])
def test_usage_and_os_errors_exit_2(tmp_path, args):
    (tmp_path / "good.svg").write_text(GOOD)
    r = aek(*args, cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
