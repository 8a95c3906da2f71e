"""The C runtime's places: regions, coordinate corrections and the partition search give the
Python runtime's results bit for bit (aekrunner/export/c/runtime/aek_{geometry,correction,partition}.c
against aekrunner/runtime/{geometry,correction,partition}.py).

Floats are compared by their bits (stricter than ==: -0.0 is not 0.0, and a NaN must be the same
NaN). No C compiler is a failure here, not a skip: CI installs gcc.
"""

from __future__ import annotations

import ctypes
import functools
import math
from ctypes import POINTER, byref, c_double, c_int, c_int32, c_size_t, c_uint

import pytest
from c_helpers import load_library, same
from hypothesis import given, settings
from hypothesis import strategies as st

from aekrunner.export.cbuild import RUNTIME_DIR
from aekrunner.export.cstructs import (
    CORRECTION_EVENTS_MAX,
    CORRECTIONS_MAX,
    HITS_MAX,
    POLYGON_MAX,
    WINDOWS_MAX,
    CAdjust,
    CCorrection,
    CCorrectionSet,
    CPose,
    CRegion,
    CSearch,
    CWindow,
)
from aekrunner.field import turned_rect
from aekrunner.plan import Adjust, CircleArea, Correction, PolygonArea, RectArea
from aekrunner.runtime.correction import CorrectionSet, corrected
from aekrunner.runtime.geometry import Region, wrap180
from aekrunner.runtime.partition import PartitionSearch

SOURCES = ("aek_geometry.c", "aek_correction.c", "aek_partition.c")

EVENTS_MAX = CORRECTION_EVENTS_MAX  # the headers' default maxima (cstructs)

GEOMETRY_OK, E_RADIUS, E_CORNERS, E_POLY_TOO_MANY = 0, -1, -2, -3
CORRECTION_OK, E_CORRECTIONS_TOO_MANY = 0, -1
POSE_X, POSE_Y, POSE_HEADING = 1, 2, 4
MISS, HIT, E_FULL, E_WINDOWS = 0, 1, -1, -2

EXAMPLES = settings(max_examples=200, deadline=None)


SIGNATURES: dict[str, tuple[object, ...]] = {  # name: (restype, *argtypes)
    "aek_wrap180": (c_double, c_double),
    "aek_region_init_rect": (c_int, POINTER(CRegion), c_double, c_double, c_double, c_double),
    "aek_region_init_circle": (c_int, POINTER(CRegion), c_double, c_double, c_double),
    "aek_region_init_polygon": (c_int, POINTER(CRegion), POINTER(c_double), POINTER(c_double), c_int),
    "aek_region_contains": (c_int, POINTER(CRegion), c_double, c_double),
    "aek_region_sizeof": (c_size_t,),
    "aek_adjust_apply": (c_double, POINTER(CAdjust), c_double),
    "aek_corrected": (None, POINTER(CCorrection), c_double, c_double, c_double, POINTER(CPose)),
    "aek_correction_set_init": (None, POINTER(CCorrectionSet)),
    "aek_correction_set_armed_count": (c_int, POINTER(CCorrectionSet)),
    "aek_correction_set_arm": (c_int, POINTER(CCorrectionSet), POINTER(CCorrection), c_int,
                               POINTER(CPose)),
    "aek_correction_set_disarm": (None, POINTER(CCorrectionSet)),
    "aek_correction_set_check": (c_int, POINTER(CCorrectionSet), POINTER(CPose), c_int32,
                                 POINTER(c_uint)),
    "aek_pose_sizeof": (c_size_t,),
    "aek_correction_sizeof": (c_size_t,),
    "aek_correction_set_sizeof": (c_size_t,),
    "aek_partition_search_init": (None, POINTER(CSearch), c_double, c_double),
    "aek_partition_search_begin": (None, POINTER(CSearch), c_double),
    "aek_partition_search_sample": (c_int, POINTER(CSearch), c_double, c_double),
    "aek_partition_search_observations": (c_int, POINTER(CSearch), POINTER(CWindow), c_int,
                                          POINTER(c_int)),
    "aek_partition_search_sizeof": (c_size_t,),
}


@functools.cache
def lib() -> ctypes.CDLL:
    """The three modules built as one shared library (cached by cbuild), with typed functions."""
    return load_library([RUNTIME_DIR / name for name in SOURCES], "aek_places_test", SIGNATURES)


# ---- helpers --------------------------------------------------------------------------------------


def assert_same(c: float, py: float, what: str = "") -> None:
    """The same double, bit for bit (a NaN too: the same NaN)."""
    same(py, c, what, any_nan=False)


def c_region(area: RectArea | CircleArea | PolygonArea) -> tuple[int, CRegion]:
    r = CRegion()
    if isinstance(area, CircleArea):
        rc = lib().aek_region_init_circle(byref(r), area.cx, area.cy, area.r)
    elif isinstance(area, PolygonArea):
        n = len(area.points)
        xs = (c_double * n)(*(p[0] for p in area.points))
        ys = (c_double * n)(*(p[1] for p in area.points))
        rc = lib().aek_region_init_polygon(byref(r), xs, ys, n)
    else:
        rc = lib().aek_region_init_rect(byref(r), area.x1, area.y1, area.x2, area.y2)
    return rc, r


def made_region(area: RectArea | CircleArea | PolygonArea) -> CRegion:
    rc, r = c_region(area)
    assert rc == GEOMETRY_OK
    return r


def assert_region_state(c: CRegion, py: Region) -> None:
    assert bool(c.circle) == py.circle
    for name in "abcd":
        assert_same(getattr(c, name), getattr(py, name), name)
    assert c.n == len(py.xs) == len(py.ys)
    for i in range(c.n):
        assert_same(c.xs[i], py.xs[i], f"xs[{i}]")
        assert_same(c.ys[i], py.ys[i], f"ys[{i}]")


def c_contains(r: CRegion, x: float, y: float) -> bool:
    got = lib().aek_region_contains(byref(r), x, y)
    assert got in (0, 1)
    return bool(got)


def c_adjust(a: Adjust | None) -> CAdjust:
    return CAdjust(0, 0, 0.0) if a is None else CAdjust(1, int(a.relative), a.value)


def c_correction(spec: Correction, ident: int) -> CCorrection:
    return CCorrection(ident, made_region(spec.area), c_adjust(spec.heading), c_adjust(spec.x),
                       c_adjust(spec.y))


def c_array(items: list[CCorrection]) -> ctypes.Array[CCorrection]:
    return (CCorrection * max(len(items), 1))(*items)


class PlainPose:
    """The Pose protocol as plain fields, like the C struct aek_pose (Odometry keeps the heading
    in radians, which the C correction module does not know about)."""

    def __init__(self, x: float, y: float, heading_deg: float) -> None:
        self.x = x
        self.y = y
        self.heading_deg = heading_deg

    def set_pose(self, x: float | None = None, y: float | None = None,
                 heading_deg: float | None = None) -> None:
        if x is not None:
            self.x = x
        if y is not None:
            self.y = y
        if heading_deg is not None:
            self.heading_deg = heading_deg


def assert_pose(c: CPose, py: tuple[float, float, float], what: str = "pose") -> None:
    assert_same(c.x, py[0], f"{what}.x")
    assert_same(c.y, py[1], f"{what}.y")
    assert_same(c.heading, py[2], f"{what}.heading")


def assert_set_state(c: CCorrectionSet, py: CorrectionSet, names: list[str]) -> None:
    assert lib().aek_correction_set_armed_count(byref(c)) == c.n_armed == len(py.armed)
    assert [bool(c.inside[i]) for i in range(c.n_armed)] == py._inside
    assert [bool(c.done[i]) for i in range(c.n_armed)] == py._done
    assert c.n_events == len(py.events) and c.events_lost == 0
    for i, e in enumerate(py.events):
        ce = c.events[i]
        assert ce.time_ms == e.time_ms and names[ce.id] == e.name
        assert_pose(ce.before, e.before, f"events[{i}].before")
        assert_pose(ce.after, e.after, f"events[{i}].after")


def assert_search_state(c: CSearch, py: PartitionSearch) -> None:
    assert_same(c.angle_window_deg, py.angle_window_deg, "angle_window_deg")
    assert_same(c.range_mm, py.range_mm, "range_mm")
    assert_same(c.start_heading, py.start_heading, "start_heading")
    assert c.samples == py.samples
    assert c.n_hits == len(py.hits) and c.hits_lost == 0
    for i, (rel, mm) in enumerate(py.hits):
        assert_same(c.hits[i].rel_deg, rel, f"hits[{i}].rel")
        assert_same(c.hits[i].mm, mm, f"hits[{i}].mm")


def c_observations(c: CSearch, windows: list[tuple[float, float]]) -> list[bool]:
    arr = (CWindow * max(len(windows), 1))(*(CWindow(a, b) for a, b in windows))
    out = (c_int * max(len(windows), 1))()
    assert lib().aek_partition_search_observations(byref(c), arr, len(windows), out) == 0
    assert all(v in (0, 1) for v in out)
    return [bool(v) for v in out[:len(windows)]]


def near(v: float) -> st.SearchStrategy[float]:
    """v itself or one of its neighbouring doubles: edges, rims and ends are where a port errs."""
    return st.sampled_from([v, math.nextafter(v, math.inf), math.nextafter(v, -math.inf)])


# ---- strategies -----------------------------------------------------------------------------------

coord = st.floats(-6000, 6000, allow_nan=False) | st.integers(-6000, 6000).map(float) | \
    st.sampled_from([0.0, -0.0, 5e-324, -5e-324])
rects = st.builds(RectArea, coord, coord, coord, coord)
circles = st.builds(CircleArea, coord, coord, st.floats(0, 3000) | st.sampled_from([0.0, 1.0]))
grid = st.integers(-4, 4).map(float)  # small grids make horizontal edges and repeated corners
polygons = st.lists(st.tuples(coord, coord) | st.tuples(grid, grid), min_size=3,
                    max_size=POLYGON_MAX).map(lambda ps: PolygonArea(tuple(ps)))
turned = st.builds(turned_rect, rects, st.floats(-720, 720) | st.sampled_from([0.0, 45.0, 90.0, 30.0]))
areas = rects | circles | polygons | turned


def area_coords(area: RectArea | CircleArea | PolygonArea) -> tuple[list[float], list[float]]:
    """The x and y values that bound an area: where its edges are."""
    if isinstance(area, RectArea):
        return [area.x1, area.x2], [area.y1, area.y2]
    if isinstance(area, CircleArea):
        return [area.cx - area.r, area.cx, area.cx + area.r], [area.cy - area.r, area.cy, area.cy + area.r]
    return [p[0] for p in area.points], [p[1] for p in area.points]


def point_near(area: RectArea | CircleArea | PolygonArea) -> st.SearchStrategy[tuple[float, float]]:
    xs, ys = area_coords(area)
    x = coord | st.sampled_from(xs).flatmap(near) | st.floats(min(xs) - 1, max(xs) + 1)
    y = coord | st.sampled_from(ys).flatmap(near) | st.floats(min(ys) - 1, max(ys) + 1)
    return st.tuples(x, y)


# ---- the sizeof functions (the probe, the hygiene and the strict builds: test_c_hygiene.py) -----


def test_the_sizeof_functions_agree_with_the_mirrors():
    """The library's own aek_*_sizeof (for bindings) against the mirrors (the probe checks every
    field: test_c_hygiene.py)."""
    so = lib()
    assert so.aek_region_sizeof() == ctypes.sizeof(CRegion)
    assert so.aek_pose_sizeof() == ctypes.sizeof(CPose)
    assert so.aek_correction_sizeof() == ctypes.sizeof(CCorrection)
    assert so.aek_correction_set_sizeof() == ctypes.sizeof(CCorrectionSet)
    assert so.aek_partition_search_sizeof() == ctypes.sizeof(CSearch)


# ---- geometry -------------------------------------------------------------------------------------


@EXAMPLES
@given(st.floats(allow_nan=False, allow_infinity=False) | st.floats(-1000, 1000)
       | st.integers(-8, 8).map(lambda k: 180.0 * k).flatmap(near))
def test_wrap180_is_pythons(angle):
    assert_same(lib().aek_wrap180(angle), wrap180(angle), f"wrap180({angle!r})")


def test_wrap180_examples_and_where_python_raises():
    for angle, expected in [(180.0, -180.0), (-180.0, -180.0), (540.0, -180.0), (-0.0, -0.0),
                            (725.5, 5.5), (-725.5, -5.5)]:
        assert_same(lib().aek_wrap180(angle), expected, str(angle))
        assert_same(wrap180(angle), expected, str(angle))
    # an infinite or NaN angle: Python's math.floor raises, C's floor lets NaN through
    with pytest.raises(OverflowError):
        wrap180(math.inf)
    with pytest.raises(ValueError):
        wrap180(math.nan)
    assert math.isnan(lib().aek_wrap180(math.inf)) and math.isnan(lib().aek_wrap180(math.nan))


@EXAMPLES
@given(areas.flatmap(lambda a: st.tuples(st.just(a), st.lists(point_near(a), min_size=1, max_size=30))))
def test_a_region_is_pythons(case):
    area, points = case
    py = Region(area)
    c = made_region(area)
    assert_region_state(c, py)
    for x, y in points:
        assert c_contains(c, x, y) == py.contains(x, y), (x, y)


wild = st.floats() | st.sampled_from([math.inf, -math.inf, math.nan, 0.0, -0.0])


@EXAMPLES
@given(st.lists(st.tuples(wild, wild), min_size=3, max_size=8), st.tuples(wild, wild, wild, wild),
       st.lists(st.tuples(wild, wild), min_size=1, max_size=10))
def test_regions_of_infinities_and_nans_are_pythons(corners, rect, points):
    odd: list[PolygonArea | RectArea] = [PolygonArea(tuple(corners)), RectArea(*rect)]
    for area in odd:
        py = Region(area)
        c = made_region(area)
        assert_region_state(c, py)
        for x, y in points:
            assert c_contains(c, x, y) == py.contains(x, y), (area, x, y)


def test_a_point_on_a_rectangles_edge_is_inside():
    r = made_region(RectArea(1200.0, 2800.0, 1000.0, 2600.0))
    assert (r.a, r.b, r.c, r.d) == (1000.0, 1200.0, 2600.0, 2800.0)
    assert c_contains(r, 1000.0, 2700.0) and c_contains(r, 1200.0, 2800.0) and c_contains(r, 1100.0, 2600.0)
    assert not c_contains(r, math.nextafter(1000.0, 0.0), 2700.0)
    assert not c_contains(r, 1100.0, math.nextafter(2800.0, math.inf))


def test_a_circles_rim_is_inside():
    c = made_region(CircleArea(1200.0, 2700.0, 50.0))
    assert c_contains(c, 1230.0, 2740.0)  # 3-4-5: exactly on the rim
    assert not c_contains(c, 1230.1, 2740.0)


def test_a_turned_rectangle():
    area = turned_rect(RectArea(0.0, 0.0, 100.0, 20.0), 90.0)  # about (50, 10): x 40..60, y -40..60
    c = made_region(area)
    assert_region_state(c, Region(area))
    assert c_contains(c, 50.0, 55.0) and c_contains(c, 45.0, -35.0)
    assert not c_contains(c, 65.0, 10.0) and not c_contains(c, 50.0, 61.0)
    for x, y in [(50.0, 55.0), (45.0, -35.0), (65.0, 10.0), (50.0, 61.0)]:
        assert c_contains(c, x, y) == Region(area).contains(x, y)


def test_bad_areas_are_refused():
    assert c_region(CircleArea(0.0, 0.0, 0.0))[0] == GEOMETRY_OK
    assert lib().aek_region_init_circle(byref(CRegion()), 0.0, 0.0, -1.0) == E_RADIUS
    assert lib().aek_region_init_circle(byref(CRegion()), 0.0, 0.0, math.nan) == E_RADIUS
    xs = (c_double * (POLYGON_MAX + 1))(*range(POLYGON_MAX + 1))
    ys = (c_double * (POLYGON_MAX + 1))(*(i * i for i in range(POLYGON_MAX + 1)))
    assert lib().aek_region_init_polygon(byref(CRegion()), xs, ys, 2) == E_CORNERS
    assert lib().aek_region_init_polygon(byref(CRegion()), xs, ys, POLYGON_MAX + 1) == E_POLY_TOO_MANY
    assert lib().aek_region_init_polygon(byref(CRegion()), xs, ys, POLYGON_MAX) == GEOMETRY_OK


# ---- coordinate corrections -----------------------------------------------------------------------

small = st.floats(-120, 120) | st.integers(-120, 120).map(float) | st.just(-0.0)
small_rects = st.builds(RectArea, small, small, small, small)
small_areas = small_rects | st.builds(CircleArea, small, small, st.floats(0, 80)) | \
    st.builds(turned_rect, small_rects, st.floats(-360, 360)) | \
    st.lists(st.tuples(small, small), min_size=3, max_size=8).map(lambda ps: PolygonArea(tuple(ps)))
headings = st.floats(-1000, 1000) | st.sampled_from([0.0, -0.0, 90.0, 180.0, -180.0, 270.0, 540.0])
adjusts = st.none() | st.builds(Adjust, st.floats(-1000, 1000) | st.sampled_from([0.0, -0.0, 5.0, 180.0]),
                                st.booleans())
specs = st.builds(lambda area, h, x, y: Correction("", area, h, x, y), small_areas, adjusts, adjusts, adjusts)
moves = st.one_of(
    st.tuples(st.just("jump"), small, small, headings),
    st.tuples(st.just("step"), st.floats(-25, 25), st.floats(-25, 25), st.floats(-40, 40)),
    st.tuples(st.just("edge"), st.integers(0, 1000), st.integers(0, 1000), st.integers(0, 1000),
              st.integers(-1, 1), st.integers(-1, 1)),
    st.tuples(st.just("arm"), st.lists(st.integers(0, 1000), max_size=6), small, small),
    st.tuples(st.just("disarm")),
)


@EXAMPLES
@given(st.lists(specs, min_size=1, max_size=6), small, small, headings, st.lists(moves, max_size=60))
def test_corrections_along_a_random_path_are_pythons(raw_specs, x, y, heading, ops):
    names = [f"c{i}" for i in range(len(raw_specs))]
    plan = [Correction(names[i], s.area, s.heading, s.x, s.y) for i, s in enumerate(raw_specs)]
    c_specs = [c_correction(s, i) for i, s in enumerate(plan)]
    for s, cs_ in zip(plan, c_specs):  # corrected() on its own
        assert_pose(_c_corrected(cs_, x, y, heading), corrected(s, x, y, heading), "corrected")
    pose = PlainPose(x, y, heading)
    cpose = CPose(x, y, heading)
    py = CorrectionSet()
    c = CCorrectionSet()
    lib().aek_correction_set_init(byref(c))
    armed = c_array(c_specs)
    py.arm(plan, pose)
    assert lib().aek_correction_set_arm(byref(c), armed, len(c_specs), byref(cpose)) == CORRECTION_OK
    assert_set_state(c, py, names)
    t = 0
    for op in ops:
        if op[0] == "arm":
            chosen = [i % len(plan) for i in op[1]]
            at = PlainPose(op[2], op[3], 0.0)  # arming may see another pose than the checks
            py.arm([plan[i] for i in chosen], at)
            armed = c_array([c_specs[i] for i in chosen])
            assert lib().aek_correction_set_arm(byref(c), armed, len(chosen),
                                                byref(CPose(op[2], op[3], 0.0))) == CORRECTION_OK
            if chosen:  # arming keeps the caller's array, copies nothing
                assert ctypes.addressof(c.armed.contents) == ctypes.addressof(armed)
            else:
                assert not c.armed
            assert_set_state(c, py, names)
            continue
        if op[0] == "disarm":
            py.disarm()
            lib().aek_correction_set_disarm(byref(c))
            assert_set_state(c, py, names)
            continue
        if op[0] == "jump":
            pose.x, pose.y, pose.heading_deg = op[1], op[2], op[3]
        elif op[0] == "step":
            pose.x, pose.y, pose.heading_deg = pose.x + op[1], pose.y + op[2], pose.heading_deg + op[3]
        else:  # onto an edge or a corner of one of the areas, or just beside it
            xs, ys = area_coords(plan[op[1] % len(plan)].area)
            pose.x = _beside(xs[op[2] % len(xs)], op[4])
            pose.y = _beside(ys[op[3] % len(ys)], op[5])
        cpose.x, cpose.y, cpose.heading = pose.x, pose.y, pose.heading_deg
        before = len(py.events)
        fired = py.check(pose, t)
        written = c_uint(0xFFFF)
        assert lib().aek_correction_set_check(byref(c), byref(cpose), t, byref(written)) == fired
        mask = 0
        for e in py.events[before:]:
            s = plan[names.index(e.name)]
            mask |= (POSE_X if s.x is not None else 0) | (POSE_Y if s.y is not None else 0) | \
                (POSE_HEADING if s.heading is not None else 0)
        assert written.value == mask
        assert_pose(cpose, (pose.x, pose.y, pose.heading_deg))
        assert_set_state(c, py, names)
        t += 10


def _beside(v: float, side: int) -> float:
    return v if side == 0 else math.nextafter(v, math.inf * side)


def _c_corrected(spec: CCorrection, x: float, y: float, heading: float) -> CPose:
    out = CPose()
    lib().aek_corrected(byref(spec), x, y, heading, byref(out))
    return out


def test_absolute_heading_takes_the_nearest_equivalent():
    spec = c_correction(Correction("O", RectArea(0, 0, 1, 1), heading=Adjust(180.0)), 0)
    assert _c_corrected(spec, 0.0, 0.0, 530.0).heading == 540.0
    assert _c_corrected(spec, 0.0, 0.0, -178.0).heading == -180.0  # not +180
    nudge = c_correction(Correction("E", RectArea(0, 0, 1, 1), x=Adjust(5.0, relative=True)), 0)
    got = _c_corrected(nudge, 2311.0, 900.0, 7.0)
    assert (got.x, got.y, got.heading) == (2316.0, 900.0, 7.0)
    assert lib().aek_adjust_apply(byref(CAdjust(1, 1, 5.0)), 2.0) == 7.0
    assert lib().aek_adjust_apply(byref(CAdjust(1, 0, 5.0)), 2.0) == 5.0


def test_a_correction_fires_once_per_arming():
    spec = c_correction(Correction("E", RectArea(100, 3300, 200, 3500), x=Adjust(5.0, relative=True)), 7)
    specs = c_array([spec])
    c = CCorrectionSet()
    lib().aek_correction_set_init(byref(c))
    pose = CPose(0.0, 3400.0, 180.0)
    assert lib().aek_correction_set_arm(byref(c), specs, 1, byref(pose)) == CORRECTION_OK
    fired = []
    for t, x in enumerate([50.0, 90.0, 120.0, 150.0, 190.0, 250.0, 300.0, 150.0, 160.0]):
        pose.x = x
        fired.append(lib().aek_correction_set_check(byref(c), byref(pose), t * 10, None))
    # enters at 120 (-> 125); leaving at 250 and entering again at 150 does not fire again
    assert fired == [0, 0, 1, 0, 0, 0, 0, 0, 0]
    e = c.events[0]
    assert c.n_events == 1 and (e.time_ms, e.id, e.before.x, e.after.x) == (20, 7, 120.0, 125.0)
    lib().aek_correction_set_arm(byref(c), specs, 1, byref(pose))  # the next lap: a new pass
    for t, x in [(20, 250.0), (21, 190.0)]:
        pose.x = x
        lib().aek_correction_set_check(byref(c), byref(pose), t * 10, None)
    e = c.events[1]
    assert c.n_events == 2 and (e.time_ms, e.before.x, e.after.x) == (210, 190.0, 195.0)


def test_inside_when_armed_waits_for_a_fresh_entry():
    specs = c_array([c_correction(Correction("G", RectArea(100, 3300, 200, 3500), x=Adjust(718.0)), 0)])
    c = CCorrectionSet()
    lib().aek_correction_set_init(byref(c))
    pose = CPose(150.0, 3400.0, 180.0)
    lib().aek_correction_set_arm(byref(c), specs, 1, byref(pose))
    assert lib().aek_correction_set_check(byref(c), byref(pose), 0, None) == 0
    pose.x = 300.0
    assert lib().aek_correction_set_check(byref(c), byref(pose), 10, None) == 0
    pose.x = 180.0
    written = c_uint()
    assert lib().aek_correction_set_check(byref(c), byref(pose), 20, byref(written)) == 1
    assert pose.x == 718.0 and written.value == POSE_X


def test_too_many_corrections_disarm_and_too_many_events_are_counted():
    spec = c_correction(Correction("A", CircleArea(0.0, 0.0, 10.0), y=Adjust(1.0, relative=True)), 3)
    specs = c_array([spec] * (CORRECTIONS_MAX + 1))
    c = CCorrectionSet()
    lib().aek_correction_set_init(byref(c))
    far, home = CPose(500.0, 500.0, 0.0), CPose(0.0, 0.0, 0.0)
    assert lib().aek_correction_set_arm(byref(c), specs, 1, byref(far)) == CORRECTION_OK
    assert lib().aek_correction_set_arm(byref(c), specs, CORRECTIONS_MAX + 1, byref(far)) == \
        E_CORRECTIONS_TOO_MANY
    assert lib().aek_correction_set_armed_count(byref(c)) == 0  # nothing stale stays armed
    assert lib().aek_correction_set_check(byref(c), byref(home), 0, None) == 0
    # every one of 64 armed copies fires on the same update, then 64 more: 64 kept, 64 lost
    for t in (0, 10):
        assert lib().aek_correction_set_arm(byref(c), specs, CORRECTIONS_MAX, byref(far)) == CORRECTION_OK
        pose = CPose(0.0, 0.0, 0.0)
        assert lib().aek_correction_set_check(byref(c), byref(pose), t, None) == CORRECTIONS_MAX
        assert pose.y == CORRECTIONS_MAX  # tested on the first position, applied in order
    assert c.n_events == EVENTS_MAX and c.events_lost == 2 * CORRECTIONS_MAX - EVENTS_MAX
    assert c.events[EVENTS_MAX - 1].before.y == EVENTS_MAX - 1.0


# ---- partition search -----------------------------------------------------------------------------

degrees = st.floats(-400, 400) | st.integers(-200, 200).map(float)
sonar = st.floats(0, 1000) | st.sampled_from([math.inf, 0.0, 450.0, 255.0])


@EXAMPLES
@given(st.floats(0, 200) | st.just(120.0), st.floats(0, 800) | st.just(450.0), st.data())
def test_a_scan_is_pythons(window, range_mm, data):
    py = PartitionSearch(window, range_mm)
    c = CSearch()
    lib().aek_partition_search_init(byref(c), window, range_mm)
    assert_search_state(c, py)
    for _ in range(data.draw(st.integers(0, 40), "ops")):
        op = data.draw(st.sampled_from(["begin", "sample", "sample", "sample", "sample", "observe"]))
        if op == "begin":
            h = data.draw(degrees, "start")
            py.begin(h)
            lib().aek_partition_search_begin(byref(c), h)
        elif op == "sample":
            rel = data.draw(degrees | near(window) | near(-window), "rel")
            heading = py.start_heading + rel
            mm = data.draw(sonar | near(range_mm), "mm")
            got = lib().aek_partition_search_sample(byref(c), heading, mm)
            assert got in (MISS, HIT)
            assert bool(got) == py.sample(heading, mm)
        else:
            ends = degrees | (st.sampled_from([r for r, _ in py.hits]).flatmap(near) if py.hits else degrees)
            windows = data.draw(st.lists(st.tuples(ends, ends), max_size=WINDOWS_MAX), "windows")
            named = {f"w{i}": w for i, w in enumerate(windows)}
            assert c_observations(c, windows) == list(py.observations(named).values())
        assert_search_state(c, py)


def test_a_window_outside_the_recorded_angles_is_not_seen():
    c = CSearch()
    lib().aek_partition_search_init(byref(c), 120.0, 450.0)
    lib().aek_partition_search_begin(byref(c), 270.0)
    got = [lib().aek_partition_search_sample(byref(c), 270.0 + rel, mm)
           for rel, mm in [(0, math.inf), (5, 600), (30, 320), (35, 450), (60, 451), (125, 200)]]
    assert got == [MISS, MISS, HIT, HIT, MISS, MISS]  # 450 is in range, 451 is not; 125 > 120
    assert c.samples == 6 and c.n_hits == 2 and (c.hits[1].rel_deg, c.hits[1].mm) == (35.0, 450.0)
    assert c_observations(c, [(10, 50), (70, 110), (35.5, 36), (-50, -10), (29.9, 30)]) == \
        [True, False, False, False, True]
    assert c_observations(c, [(50, 10), (35, 35)]) == [True, True]  # either order, ends included
    assert c_observations(c, []) == []


def test_too_many_hits_or_windows_are_errors():
    c = CSearch()
    lib().aek_partition_search_init(byref(c), 120.0, 450.0)
    lib().aek_partition_search_begin(byref(c), 0.0)
    got = [lib().aek_partition_search_sample(byref(c), 0.25 * i, 100.0) for i in range(HITS_MAX + 3)]
    assert got == [HIT] * HITS_MAX + [E_FULL] * 3
    assert c.samples == HITS_MAX + 3 and c.n_hits == HITS_MAX and c.hits_lost == 3
    too_many = (CWindow * (WINDOWS_MAX + 1))()
    out = (c_int * (WINDOWS_MAX + 1))()
    assert lib().aek_partition_search_observations(byref(c), too_many, WINDOWS_MAX + 1, out) == E_WINDOWS
    lib().aek_partition_search_begin(byref(c), 10.0)  # a fresh record
    assert (c.samples, c.n_hits, c.hits_lost, c.start_heading) == (0, 0, 0, 10.0)
