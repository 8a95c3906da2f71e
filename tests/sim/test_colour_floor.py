"""Colour on the floor: the mat, coloured areas and gates of the map format, the three channel
rasters, the SPIKE robot's colour_rgb, and the 2010 map's unchanged white floor."""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from aekrunner.runtime.fakes import BandFloor, KinematicRobot
from aekrunner.sim import raster as raster_mod
from aekrunner.sim import rastercache
from aekrunner.sim.diffdrive import DiffDriveRobot
from aekrunner.sim.drawing import map_shapes
from aekrunner.sim.maps import BandArea, CircleArea, MapValueError, builtin_map, colour_rgb, parse_map
from aekrunner.sim.raster import floor_raster, floor_rgb_raster, render_floor, render_floor_rgb
from aekrunner.sim.robot import SimRobot
from aekrunner.sim.spot import spot_table
from aekrunner.sim.walls import walls

# rendered by the code before colours were added: a white-floor map must keep exactly this image
ETROBO2010_FLOOR_SHA256 = "12bfa92b8629bed0c941487205d27d11ca5065408451b6ee931aabbe86269409"
ETROBO2010_DIGEST = "53af1ba92235721d6e66dcb6c32946ae3fd8a1b0a328f72b55127b431f113cf4"

LR = builtin_map("lr_practice")
E2010 = builtin_map("etrobo2010")

# a 3000 x 2000 oval, course l, with a long bottom straight at y 500 from x 1000 to 2000
OVAL = """
name = "oval"
[field]
width_mm = 3000
height_mm = 2000
{floor}
[courses.l]
start = {{ x_mm = 1500, y_mm = 500, heading_deg = 0 }}
segments = [
  {{ kind = "line", from = [1500, 500], to = [2000, 500] }},
  {{ kind = "arc", center = [2000, 1000], radius_mm = 500, start_deg = 270, sweep_deg = 180 }},
  {{ kind = "line", from = [2000, 1500], to = [1000, 1500] }},
  {{ kind = "arc", center = [1000, 1000], radius_mm = 500, start_deg = 90, sweep_deg = 180 }},
  {{ kind = "line", from = [1000, 500], to = [1500, 500] }},
]
{rest}
"""


def oval(floor: str = "", rest: str = ""):
    return parse_map(OVAL.format(floor=floor, rest=rest))


def pixel(image: np.ndarray, x: float, y: float, px: float = 2.0) -> int:
    return int(image[int(y // px), int(x // px)])


# ---- the white floor is unchanged -----------------------------------------------------------


def test_etrobo2010_renders_the_same_image_and_digest_as_before():
    assert not E2010.coloured
    image = render_floor(E2010)
    assert image.dtype == np.uint8 and image.shape == (1820, 2730)
    assert hashlib.sha256(image.tobytes()).hexdigest() == ETROBO2010_FLOOR_SHA256
    assert E2010.digest() == ETROBO2010_DIGEST


def test_the_new_keys_at_their_defaults_leave_the_digest_alone():
    plain = oval()
    assert oval("[floor]\nwhite = 0.9").digest() == plain.digest()
    assert oval('[floor]\nmat = "#4db85e"').digest() != plain.digest()
    band = '[[areas]]\nname = "b"\nkind = "band"\ncourse = "l"\nwidth_mm = 320\ncolour = "#ffffff"'
    assert oval(rest=band).digest() != plain.digest()


def test_the_nxt_robot_reads_grey_and_draws_no_random_numbers():
    a, b = SimRobot(E2010, "out", seed=5), SimRobot(E2010, "out", seed=5)
    r, g, bl = a.color_rgb()
    assert r == g == bl
    x, y, h = E2010.line_of("out").start.x_mm, E2010.line_of("out").start.y_mm, 180.0
    ahead = a.light_model.mount_ahead_mm
    spot = spot_table(a.raster, a.light_model.spot_mm).sample
    assert r == pytest.approx(1024 * spot(x + ahead * math.cos(math.radians(h)), y), abs=30)
    assert a.rng.bit_generator.state == b.rng.bit_generator.state
    a.set_pwm(30, 30)
    b.set_pwm(30, 30)
    for _ in range(50):
        a.advance(4)
        b.advance(4)
        a.color_rgb()
        assert a.light_raw() == b.light_raw()
    assert a.rng.bit_generator.state == b.rng.bit_generator.state


def test_the_fake_robot_reads_its_white_as_1024_and_its_black_as_0():
    bot = KinematicRobot(light=BandFloor(y_bands=[(-10, 10)]), light_offset_mm=0.0)
    assert bot.color_rgb() == (0.0, 0.0, 0.0)
    bot.y_mm = 100.0
    assert bot.color_rgb() == (1024.0, 1024.0, 1024.0)


# ---- painting -------------------------------------------------------------------------------


def test_a_colour_map_renders_three_channels_and_their_mean():
    m = oval('[floor]\nmat = "#4db85e"',
             '[[areas]]\nname = "red"\nkind = "circle"\ncenter = [1200, 1000]\nradius_mm = 100\n'
             'colour = "#dc2828"')
    rgb = render_floor_rgb(m)
    mono = render_floor(m)
    assert rgb.shape == (3, *mono.shape) and rgb.dtype == np.uint8
    assert [pixel(rgb[k], 2500, 1800) for k in range(3)] == [0x4D, 0xB8, 0x5E]
    assert [pixel(rgb[k], 1200, 1000) for k in range(3)] == [0xDC, 0x28, 0x28]
    exact = raster_mod._render_rgb(m, 2.0)
    assert np.array_equal(mono, np.rint(exact.mean(axis=0) * 255).astype(np.uint8))
    assert np.abs(mono.astype(int) - rgb.astype(int).mean(axis=0)).max() <= 1.0
    assert pixel(mono, 1500, 500) == round(0.06 * 255)   # the line: black in every channel


def test_paint_order_mat_under_areas_lines_over_areas_markers():
    # a blue rectangle under the line, a red circle over it, a gray marker over the circle
    m = oval('[floor]\nmat = "#00ff00"',
             '[[markers]]\ncourse = "l"\ncenter = [1000, 500]\nheading_deg = 0\nlength_mm = 40\n'
             'width_mm = 40\n'
             '[[areas]]\nname = "red"\nkind = "circle"\ncenter = [1000, 500]\nradius_mm = 60\n'
             'colour = "#ff0000"\n'
             '[[areas]]\nname = "under"\nkind = "rect"\nmin = [1400, 400]\nmax = [1600, 600]\n'
             'colour = "#0000ff"\nover_line = false\n'
             '[[areas]]\nname = "over"\nkind = "polygon"\npoints = [[1700, 450], [1800, 450], [1750, 560]]\n'
             'colour = "#ffffff"')
    rgb = render_floor_rgb(m)
    black, gray = round(0.06 * 255), round(0.48 * 255)
    at = lambda x, y: tuple(pixel(rgb[k], x, y) for k in range(3))  # noqa: E731
    assert at(1500, 500) == (black,) * 3           # the line over the rectangle
    assert at(1500, 450) == (0, 0, 255)            # the rectangle off the line
    assert at(1000, 550) == (255, 0, 0)            # the circle over the line, beside the marker
    assert at(1040, 501) == (255, 0, 0)            # ... and on the line: interrupted
    assert at(1000, 500) == (gray,) * 3            # the marker over the circle
    assert at(1750, 501) == (255, 255, 255)        # the polygon over the line
    assert at(1750, 580) == (0, 255, 0)            # beyond its tip: the mat
    assert not m.areas[1].over_line and m.areas[0].over_line and m.areas[2].over_line


def test_edges_are_anti_aliased_and_cover_the_area():
    m = oval('[floor]\nmat = "#000000"',
             '[[areas]]\nname = "c"\nkind = "circle"\ncenter = [1201, 1001]\nradius_mm = 50.3\n'
             'colour = "#ff0000"')
    red = raster_mod._render_rgb(m, 2.0)[0][450:551, 550:651]   # 100 mm round the circle
    assert red.sum() * 4.0 == pytest.approx(math.pi * 50.3 ** 2, rel=2e-3)
    row = red[50]                                    # y 1001, through the centre
    edge = row[(row > 0) & (row < 1)]
    assert 1 <= len(edge) <= 4                       # a one-pixel ramp on each side
    assert np.all(np.diff(row[:50]) >= 0) and row[0] == 0 and row[50] == 1   # mat to paint


def test_a_band_is_its_width_across_the_line():
    m = oval('[floor]\nmat = "#000000"',
             '[[areas]]\nname = "band"\nkind = "band"\ncourse = "l"\nwidth_mm = 320.6\n'
             'colour = "#ffffff"')
    rgb = raster_mod._render_rgb(m, 2.0)
    column = rgb[0][:, int(1500 // 2)]               # across the bottom straight at x 1500
    # white over 320.6 mm, less the black line's 20 mm (0.06 of white)
    assert column[:500].sum() * 2.0 == pytest.approx(320.6 - 20 * (1 - 0.06), abs=0.5)
    assert isinstance(m.areas[0], BandArea) and not m.areas[0].over_line


@settings(max_examples=30, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_the_colour_spot_tables_agree_with_the_rasters(u, v):
    x, y = 600 + 1800 * u, 300 + 1400 * v
    for r in (*floor_rgb_raster(LR, disk=False), floor_raster(LR, disk=False)):
        table = spot_table(r, 8.0, disk=False)
        assert table.sample(x, y) == pytest.approx(r.sample(x, y, 8.0), abs=1e-9)


def test_a_colour_table_keeps_plain_tiles_of_every_shade():
    table = spot_table(floor_rgb_raster(LR, disk=False)[1], 8.0, disk=False)
    plain = {t for t in table.tiles if t.__class__ is float}
    assert {0xB8 / 255, 0xE6 / 255} <= plain                     # the mat and the band
    assert len([t for t in table.tiles if t.__class__ is float]) > 0.8 * table.tile_count


def test_the_channel_rasters_are_cached_on_disk(cache):
    m = oval('[floor]\nmat = "#4db85e"')
    first = floor_rgb_raster(m)
    assert raster_mod.STATS.renders == 1 and floor_raster(m) is floor_raster(m)
    assert (cache / f"floor-rgb-v{raster_mod.RASTER_VERSION}-2mm-{m.digest()}.npz").exists()
    rastercache.clear_memory_cache()
    again = floor_rgb_raster(m)
    assert raster_mod.STATS.disk_hits == 1 and raster_mod.STATS.renders == 1
    assert all(np.array_equal(a.image, b.image) for a, b in zip(first, again))
    assert [r.digest for r in again] == [f"{m.digest()}-{c}" for c in "rgb"]


def test_a_white_floor_has_three_equal_channels():
    r, g, b = floor_rgb_raster(E2010, disk=False)
    mono = floor_raster(E2010, disk=False)
    assert r.image is mono.image and g.image is mono.image and b.image is mono.image


# ---- the SPIKE robot's colour sensor ----------------------------------------------------------


def robot_at(x, y, h=0.0, **kw) -> DiffDriveRobot:
    p = DiffDriveRobot(LR, "l", start=(0.0, 0.0, 0.0)).params
    ahead = p.light_ahead_mm
    return DiffDriveRobot(LR, "l", start=(x - ahead * math.cos(math.radians(h)),
                                          y - ahead * math.sin(math.radians(h)), h), **kw)


def test_the_green_mat_reads_48_and_the_band_94():
    assert robot_at(3000, 3200).light_raw() == pytest.approx(48, abs=3)
    assert robot_at(1200, 800).light_raw() == pytest.approx(94, abs=1)
    r, g, b = colour_rgb(LR.floor.mat)
    assert (r + g + b) / 3 == pytest.approx(0.464, abs=0.01)


def test_color_rgb_reads_the_circles_and_the_band():
    red = next(a for a in LR.areas if a.name == "l red")
    assert isinstance(red, CircleArea)
    r, g, b = robot_at(*red.center, 90.0).color_rgb()
    assert r > 3 * g and r > 3 * b
    blue = next(a for a in LR.areas if a.name == "l blue")
    r, g, b = robot_at(*blue.center).color_rgb()
    assert b > 2 * r and b > g
    for v in robot_at(1200, 800).color_rgb():
        assert v == pytest.approx(1024 * 0.9, abs=8)
    r, g, b = robot_at(3000, 3200).color_rgb()
    assert g > r and g > b


def test_color_rgb_is_whole_counts_with_the_days_noise_drawn_in_blocks():
    from aekrunner.sim.diffdrive import RGB_NOISE_BLOCK
    a = robot_at(3000, 3200, seed=3, disturbance="harsh")
    b = robot_at(3000, 3200, seed=3, disturbance="harsh")
    readings = [a.color_rgb() for _ in range(20)]
    assert all(v == round(v) and 0 <= v <= 1024 for rgb in readings for v in rgb)
    assert len(set(readings)) > 1
    b.rng.standard_normal(3 * RGB_NOISE_BLOCK)  # one block of three normals a read, drawn at once
    assert a.rng.bit_generator.state == b.rng.bit_generator.state
    more = [a.color_rgb() for _ in range(RGB_NOISE_BLOCK)]  # the block runs out: the next drawn
    b.rng.standard_normal(3 * RGB_NOISE_BLOCK)
    assert a.rng.bit_generator.state == b.rng.bit_generator.state and len(set(more)) > 1
    quiet = robot_at(3000, 3200)
    assert len({quiet.color_rgb() for _ in range(5)}) == 1


def test_robots_that_never_read_colour_build_no_channel_tables():
    bot = robot_at(3000, 3200)
    assert bot._rgb_spots is None
    bot.light_raw()
    assert bot._rgb_spots is None
    bot.color_rgb()
    assert bot._rgb_spots is not None


# ---- gates ----------------------------------------------------------------------------------


def test_gate_posts_are_walls_and_stop_a_robot():
    posts = [w for w in walls(LR) if w.kind == "gate"]
    assert len(posts) == 4 and {w.name for w in posts} >= {"l gate left post", "r gate right post"}
    gate = next(ob for ob in LR.obstacles if ob.name == "l gate")
    into = DiffDriveRobot(LR, "l", start=(860.0, 1700.0, 270.0))
    through = DiffDriveRobot(LR, "l", start=(700.0, 1700.0, 270.0))
    for bot in (into, through):
        bot.set_pwm(60, 60)
        for _ in range(400):
            bot.advance(5)
    assert into.contact is not None and into.contact.startswith("gate l gate")
    assert into.monitor(None)[0] == "collided"
    assert through.contact is None and through.y_mm < gate.center[1] - 100


def test_the_gates_leave_room_for_a_line_follower_and_are_drawn():
    for ob in LR.obstacles:
        assert ob.kind == "gate"
        for corners in ob.posts():
            nearest = min(LR.line_of(ob.course).nearest(x, y)[1] for x, y in corners)
            assert nearest >= 120 + 10
    shapes = map_shapes(LR, "l")
    assert len([sh for sh in shapes if sh.role == "gate"]) == 4
    assert shapes[0].role == "field" and shapes[0].colour == "#4db85e"
    roles = [sh.role for sh in shapes]
    assert roles.index("area") < roles.index("line") < len(roles) - 1 - roles[::-1].index("area")


# ---- lr_practice -----------------------------------------------------------------------------


def test_lr_practice_colours_are_mirrored_and_on_the_line():
    W = LR.field.width_mm
    areas = {a.name: a for a in LR.areas}
    for colour in ("blue", "red", "yellow"):
        left, right = areas[f"l {colour}"], areas[f"r {colour}"]
        assert isinstance(left, CircleArea) and isinstance(right, CircleArea)
        assert right.center == pytest.approx((W - left.center[0], left.center[1]))
        assert left.radius_mm == right.radius_mm and 40 <= left.radius_mm <= 50
        assert left.colour == right.colour
        for side, a in (("l", left), ("r", right)):
            course = LR.line_of(side)
            s, d = course.nearest(*a.center)
            assert d < 0.01
            ends = [0.0, *(seg_end for seg_end in course._offsets)]
            assert min(abs(s - e) for e in ends) > a.radius_mm + 50   # off the start and the joints
    blue = areas["l blue"]
    assert isinstance(blue, CircleArea) and 1350 <= blue.center[0] <= 1650 and blue.center[1] == 700
    gl, gr = (next(ob for ob in LR.obstacles if ob.name == n) for n in ("l gate", "r gate"))
    assert gr.center == pytest.approx((W - gl.center[0], gl.center[1]))
    assert gr.heading_deg % 360 == pytest.approx((180 - gl.heading_deg) % 360)
    assert {a.name for a in LR.areas if a.kind == "band"} == {"l band", "r band"}


# ---- validation -----------------------------------------------------------------------------

CIRCLE = ('[[areas]]\nname = "{name}"\nkind = "circle"\ncenter = [{x}, 1000]\nradius_mm = 50\n'
          'colour = "{colour}"\n')


def problem(text_floor: str = "", rest: str = ""):
    with pytest.raises(ValidationError) as info:
        oval(text_floor, rest)
    err = info.value.errors()[0]
    where = err["ctx"]["error"].where if isinstance(err.get("ctx", {}).get("error"), MapValueError) else ()
    return err, (*err["loc"], *where)


def test_a_bad_hex_colour_is_an_error_at_its_key():
    err, at = problem('[floor]\nmat = "green"')
    assert at == ("floor", "mat") and err["type"] == "string_pattern_mismatch"
    err, at = problem(rest=CIRCLE.format(name="c", x=1200, colour="#12345"))
    assert at == ("areas", 0, "circle", "colour")


def test_an_area_leaving_the_field_is_an_error():
    err, at = problem(rest=CIRCLE.format(name="c", x=2980, colour="#ff0000"))
    assert at[-2:] == ("areas", 0) and "leaves the 3000 x 2000 mm field" in err["msg"]
    band = '[[areas]]\nname = "b"\nkind = "band"\ncourse = "l"\nwidth_mm = 1100\ncolour = "#ffffff"'
    err, at = problem(rest=band)
    assert at[-3:] == ("areas", 0, "width_mm") and "leaves" in err["msg"]


def test_a_band_on_an_unknown_course_is_an_error():
    band = '[[areas]]\nname = "b"\nkind = "band"\ncourse = "r"\nwidth_mm = 320\ncolour = "#ffffff"'
    err, at = problem(rest=band)
    assert at[-3:] == ("areas", 0, "course") and "names course `r`" in err["msg"]


def test_area_names_are_unique():
    err, at = problem(rest=CIRCLE.format(name="c", x=1200, colour="#ff0000")
                      + CIRCLE.format(name="c", x=1400, colour="#0000ff"))
    assert at[-3:] == ("areas", 1, "name") and "used twice" in err["msg"]


def test_shapes_of_areas_are_checked():
    rect = '[[areas]]\nname = "r"\nkind = "rect"\nmin = [500, 500]\nmax = [400, 600]\ncolour = "#ff0000"'
    err, at = problem(rest=rect)
    assert at[-1] == "min"
    poly = '[[areas]]\nname = "p"\nkind = "polygon"\npoints = [[1, 1], [2, 2]]\ncolour = "#ff0000"'
    err, at = problem(rest=poly)
    assert err["type"] == "too_short"


def test_a_gate_is_checked_like_an_obstacle():
    gate = ('[[obstacles]]\nkind = "gate"\nname = "g"\ncourse = "{c}"\ncenter = [1500, 500]\n'
            'heading_deg = 0\nwidth_mm = {w}\n')
    assert oval(rest=gate.format(c="l", w=300)).terrain_at(1500, 660).obstacle is None
    err, at = problem(rest=gate.format(c="in", w=300))
    assert "names course `in`" in err["msg"]
    err, at = problem(rest=gate.format(c="l", w=1200))
    assert "leaves the 3000 x 2000 mm field" in err["msg"]


def test_the_viewer_draws_the_mat_the_areas_and_the_gates():
    from aekrunner.viewer.mapsvg import field_svg

    svg = field_svg(LR, "l")
    floor = svg[: svg.index('<g id="layer-grid">')]
    assert 'style="fill:#4db85e"' in floor and 'class="area band"' in floor   # bands under the grid
    lines = svg[svg.index('<g id="layer-lines">'):]
    assert lines.index('class="line') < lines.index('style="fill:#1e50c8"')   # circles over the lines
    assert svg.count('class="gate"') == 4
    plain = field_svg(E2010, "out")
    assert 'class="area' not in plain and "style=" not in plain[: plain.index("layer-grid")]
