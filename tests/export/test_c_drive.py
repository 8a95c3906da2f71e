"""The portable C runtime's balancer, odometry and light modules give the Python runtime's results
bit for bit (aekrunner/export/c/runtime/aek_{balancer,odometry,light}.c), the IMU's heading
(update_yaw) and the colour sensor's hue, saturation, brightness and hue classes included.

The host library is built as `aek run --runtime c` builds it (doubles, no contraction) and driven
through ctypes next to the Python classes with the same inputs. Floats are compared by their bit
patterns, which is stricter than `==`: it tells -0.0 from 0.0 and accepts NaN only where the Python
has NaN too (any NaN, see `same`). Where the Python raises, the C must return the matching error
code and leave the same state behind.
"""

from __future__ import annotations

import ctypes
import math
import random

import pytest
from c_helpers import load_library, same
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aekrunner import plan as PL
from aekrunner.export.cbuild import RUNTIME_DIR
from aekrunner.export.cstructs import (
    MOVING_AVERAGE_MAX_WINDOW,
    CBalancer,
    CBalancerParams,
    CCalibration,
    CDirectDrive,
    CDrive,
    CHue,
    CHueClasses,
    CMovingAverage,
    COdometry,
    real,
)
from aekrunner.runtime.balancer import PRESETS, Balancer, BalancerParams, DirectDrive, Drive
from aekrunner.runtime.light import (
    COLOR_CODES,
    COLOR_NAMES,
    NXT_NOMINAL,
    HueClasses,
    LightCalibration,
    MovingAverage,
    hsv,
)
from aekrunner.runtime.odometry import Odometry

MODULES = ("aek_balancer", "aek_odometry", "aek_light")
SOURCES = [RUNTIME_DIR / f"{m}.c" for m in MODULES]

# status codes, as the headers define them
OK = 0
B_EZERODIV, B_ENAN = 1, 2
O_EINVAL, O_EZERODIV, O_EDOM = 1, 2, 3
L_EWINDOW, L_EEQUAL, L_EGRAY, L_EHUE = 1, 2, 3, 4
MAX_WINDOW = MOVING_AVERAGE_MAX_WINDOW


def props(examples: int) -> settings:
    """Hypothesis settings for these tests (no deadline: a ctypes call's first run is slow)."""
    return settings(max_examples=examples, deadline=None, suppress_health_check=[HealthCheck.too_slow])


P = ctypes.POINTER
INT_P = P(ctypes.c_int)
REAL_P = P(real)
SIGNATURES: dict[str, tuple[object, ...]] = {  # name: (restype, *argtypes)
    "aek_balancer_params_init": (None, P(CBalancerParams)),
    "aek_balancer_params_nxt": (None, P(CBalancerParams)),
    "aek_balancer_params_rcx": (None, P(CBalancerParams)),
    "aek_balancer_init": (None, P(CBalancer), P(CBalancerParams)),
    "aek_balancer_reset": (None, P(CBalancer)),
    "aek_balancer_step": (ctypes.c_int, P(CBalancer), *[real] * 7, INT_P, INT_P),
    "aek_direct_drive_init": (None, P(CDirectDrive), real),
    "aek_direct_drive_reset": (None, P(CDirectDrive)),
    "aek_direct_drive_step": (ctypes.c_int, P(CDirectDrive), real, real, INT_P, INT_P),
    "aek_drive_init": (None, P(CDrive), ctypes.c_int),
    "aek_drive_apply": (ctypes.c_int, P(CDrive), real, real, real, ctypes.c_int, INT_P, INT_P),
    "aek_drive_saturation_pct": (real, P(CDrive)),
    "aek_drive_reset_counts": (None, P(CDrive)),
    "aek_odometry_init": (ctypes.c_int, P(COdometry), real, real, real, real, real),
    "aek_odometry_heading_deg": (real, P(COdometry)),
    "aek_odometry_reset_encoders": (None, P(COdometry), real, real),
    "aek_odometry_update": (ctypes.c_int, P(COdometry), real, real),
    "aek_odometry_reset_yaw": (None, P(COdometry), real),
    "aek_odometry_update_yaw": (ctypes.c_int, P(COdometry), real, real, real),
    "aek_odometry_set_pose": (None, P(COdometry), REAL_P, REAL_P, REAL_P),
    "aek_moving_average_init": (ctypes.c_int, P(CMovingAverage), ctypes.c_int),
    "aek_moving_average_reset": (None, P(CMovingAverage)),
    "aek_moving_average_add": (real, P(CMovingAverage), real),
    "aek_moving_average_value": (real, P(CMovingAverage)),
    "aek_light_calibration_init": (ctypes.c_int, P(CCalibration), real, real, ctypes.c_int, real),
    "aek_light_calibration_nxt_nominal": (None, P(CCalibration)),
    "aek_light_calibration_polarity": (ctypes.c_int, P(CCalibration)),
    "aek_light_calibration_thresholds": (None, P(CCalibration), REAL_P, REAL_P),
    "aek_light_calibration_normalise": (real, P(CCalibration), real),
    "aek_light_calibration_classify_norm": (ctypes.c_int, P(CCalibration), real),
    "aek_light_calibration_normalise_classify": (ctypes.c_int, P(CCalibration), real, REAL_P),
    "aek_light_calibration_classify": (ctypes.c_int, P(CCalibration), real),
    "aek_light_color_name": (ctypes.c_char_p, ctypes.c_int),
    "aek_hsv": (None, real, real, real, REAL_P, REAL_P, REAL_P),
    "aek_hue_classes_init": (ctypes.c_int, P(CHueClasses), P(CHue), ctypes.c_int, real, real),
    "aek_hue_classes_classify": (ctypes.c_int, P(CHueClasses), real, real, real),
}


@pytest.fixture(scope="module")
def lib() -> ctypes.CDLL:
    return load_library(SOURCES, "aek_drive_test", SIGNATURES)


def ref(x: float | None) -> object:
    return None if x is None else ctypes.byref(real(x))


# ------------------------------------------------------------------------------------------------
# wrappers: the C port behind the Python classes' interface, plus the comparison of every state


def c_params(lib: ctypes.CDLL, p: BalancerParams) -> CBalancerParams:
    return CBalancerParams(p.a_d, p.a_r, (real * 4)(*p.k_f), p.k_i, p.k_phidot, p.k_thetadot,
                   p.battery_gain, p.battery_offset, p.exec_period_s)


class CB:
    def __init__(self, lib: ctypes.CDLL, params: BalancerParams | None = None) -> None:
        self.lib = lib
        self.s = CBalancer()
        lib.aek_balancer_init(ctypes.byref(self.s), None if params is None else c_params(lib, params))

    def step(self, *args: float) -> tuple[int, tuple[int, int] | None]:
        left, right = ctypes.c_int(-999), ctypes.c_int(-999)
        code = self.lib.aek_balancer_step(ctypes.byref(self.s), *args, ctypes.byref(left),
                                          ctypes.byref(right))
        return code, ((left.value, right.value) if code == OK else None)


def py_balancer_step(b: Balancer, *args: float) -> tuple[int, tuple[int, int] | None]:
    try:
        return OK, b.step(*args)
    except ZeroDivisionError:
        return B_EZERODIV, None
    except ValueError:  # int(nan)
        return B_ENAN, None


BALANCER_STATES = ("err_theta", "psi", "theta_lpf", "theta_ref", "thetadot_cmd_lpf")


def same_balancer(py: Balancer, c: CB, where: str) -> None:
    for name in BALANCER_STATES:
        same(getattr(py, name), getattr(c.s, name), f"{where} {name}")
    assert int(py.saturated) == c.s.saturated, f"{where} saturated"


def run_balancer(lib: ctypes.CDLL, params: BalancerParams, inputs: list[tuple[float, ...]]) -> None:
    py, c = Balancer(params), CB(lib, params)
    same_balancer(py, c, "init")
    for k, args in enumerate(inputs):
        got_py, got_c = py_balancer_step(py, *args), c.step(*args)
        assert got_py == got_c, f"step {k} {args}"
        same_balancer(py, c, f"step {k}")


class CDD:
    def __init__(self, lib: ctypes.CDLL, turn_gain: float) -> None:
        self.lib = lib
        self.s = CDirectDrive()
        lib.aek_direct_drive_init(ctypes.byref(self.s), turn_gain)

    def step(self, forward: float, turn: float) -> tuple[int, tuple[int, int] | None]:
        left, right = ctypes.c_int(-999), ctypes.c_int(-999)
        code = self.lib.aek_direct_drive_step(ctypes.byref(self.s), forward, turn,
                                              ctypes.byref(left), ctypes.byref(right))
        return code, ((left.value, right.value) if code == OK else None)


class CD:
    def __init__(self, lib: ctypes.CDLL, limit: int = 100) -> None:
        self.lib = lib
        self.s = CDrive()
        lib.aek_drive_init(ctypes.byref(self.s), limit)

    def apply(self, left: float, right: float, offset: float = 0.0,
              mixer_saturated: bool = False) -> tuple[int, tuple[int, int] | None]:
        out_l, out_r = ctypes.c_int(-999), ctypes.c_int(-999)
        code = self.lib.aek_drive_apply(ctypes.byref(self.s), left, right, offset,
                                        int(mixer_saturated), ctypes.byref(out_l), ctypes.byref(out_r))
        return code, ((out_l.value, out_r.value) if code == OK else None)

    @property
    def saturation_pct(self) -> float:
        return self.lib.aek_drive_saturation_pct(ctypes.byref(self.s))


def py_call(fn, *args) -> tuple[int, object]:
    try:
        return OK, fn(*args)
    except ValueError:  # int(nan)
        return B_ENAN, None


def same_drive(py: Drive, c: CD, where: str) -> None:
    assert (py.limit, py.ticks, py.saturated_ticks) == (c.s.limit, c.s.ticks, c.s.saturated_ticks), where
    same(py.saturation_pct, c.saturation_pct, f"{where} saturation_pct")


class CO:
    def __init__(self, lib: ctypes.CDLL, radius: float, tread: float, x: float = 0.0, y: float = 0.0,
                 heading_deg: float = 0.0) -> None:
        self.lib = lib
        self.s = COdometry()
        self.code = lib.aek_odometry_init(ctypes.byref(self.s), radius, tread, x, y, heading_deg)

    def update(self, left: float, right: float) -> int:
        return self.lib.aek_odometry_update(ctypes.byref(self.s), left, right)

    def update_yaw(self, left: float, right: float, yaw_deg: float) -> int:
        return self.lib.aek_odometry_update_yaw(ctypes.byref(self.s), left, right, yaw_deg)

    def reset_yaw(self, yaw_deg: float) -> None:
        self.lib.aek_odometry_reset_yaw(ctypes.byref(self.s), yaw_deg)

    def reset_encoders(self, left: float, right: float) -> None:
        self.lib.aek_odometry_reset_encoders(ctypes.byref(self.s), left, right)

    def set_pose(self, x: float | None, y: float | None, heading_deg: float | None) -> None:
        self.lib.aek_odometry_set_pose(ctypes.byref(self.s), ref(x), ref(y), ref(heading_deg))

    @property
    def heading_deg(self) -> float:
        return self.lib.aek_odometry_heading_deg(ctypes.byref(self.s))


def py_odometry_update(o: Odometry, left: float, right: float) -> int:
    try:
        o.update(left, right)
    except ZeroDivisionError:
        return O_EZERODIV
    except ValueError:  # math.cos(inf)
        return O_EDOM
    return OK


def py_odometry_update_yaw(o: Odometry, left: float, right: float, yaw_deg: float) -> int:
    try:
        o.update_yaw(left, right, yaw_deg)
    except ValueError:  # math.cos(inf)
        return O_EDOM
    return OK


ODOMETRY_STATES = {  # Python attribute: C field
    "wheel_radius_mm": "wheel_radius_mm", "d_mm": "d_mm", "_k": "k", "_e0_left": "e0_left",
    "_e0_right": "e0_right", "_yaw0": "yaw0", "distance": "distance", "x": "x", "y": "y",
    "omega_rad": "omega_rad",
    "min_x": "min_x", "max_x": "max_x", "min_y": "min_y", "max_y": "max_y",
}


def same_odometry(py: Odometry, c: CO, where: str) -> None:
    for name, field in ODOMETRY_STATES.items():
        same(getattr(py, name), getattr(c.s, field), f"{where} {name}")
    same(py.heading_deg, c.heading_deg, f"{where} heading_deg")


def py_odometry(radius: float, tread: float, x: float, y: float, heading: float) -> Odometry | None:
    try:
        return Odometry(radius, tread, x=x, y=y, heading_deg=heading)
    except ValueError:
        return None


class CMA:
    def __init__(self, lib: ctypes.CDLL, window: int) -> None:
        self.lib = lib
        self.s = CMovingAverage()
        self.code = lib.aek_moving_average_init(ctypes.byref(self.s), window)

    def add(self, sample: float) -> float:
        return self.lib.aek_moving_average_add(ctypes.byref(self.s), sample)

    def reset(self) -> None:
        self.lib.aek_moving_average_reset(ctypes.byref(self.s))

    @property
    def value(self) -> float:
        return self.lib.aek_moving_average_value(ctypes.byref(self.s))


def same_average(py: MovingAverage, c: CMA, where: str) -> None:
    assert (py.window, py._i, py._n) == (c.s.window, c.s.i, c.s.n), where
    same(py._sum, c.s.sum, f"{where} sum")
    for k in range(py.window):
        same(py._buf[k], c.s.buf[k], f"{where} buf[{k}]")
    same(py.value, c.value, f"{where} value")


class CCal:
    def __init__(self, lib: ctypes.CDLL, white: float, black: float, gray: float | None) -> None:
        self.lib = lib
        self.s = CCalibration()
        self.p = ctypes.byref(self.s)
        self.code = lib.aek_light_calibration_init(self.p, white, black, int(gray is not None),
                                                   0.0 if gray is None else gray)

    def thresholds(self) -> tuple[float, float]:
        low, high = real(), real()
        self.lib.aek_light_calibration_thresholds(self.p, ctypes.byref(low), ctypes.byref(high))
        return low.value, high.value

    def normalise_classify(self, raw: float) -> tuple[float, int]:
        norm = real()
        code = self.lib.aek_light_calibration_normalise_classify(self.p, raw, ctypes.byref(norm))
        return norm.value, code


def py_calibration(white: float, black: float, gray: float | None) -> tuple[int, LightCalibration | None]:
    try:
        return OK, LightCalibration(white, black, gray)
    except ValueError as e:
        return (L_EEQUAL if "differ" in str(e) else L_EGRAY), None


def same_calibration(lib: ctypes.CDLL, py: LightCalibration, c: CCal, probes: list[float]) -> None:
    for name, field in (("white", "white"), ("black", "black"), ("_scale", "scale"),
                        ("_t_low", "t_low"), ("_t_high", "t_high")):
        same(getattr(py, name), getattr(c.s, field), name)
    assert int(py.has_gray) == c.s.has_gray
    if py.gray is not None:
        same(py.gray, c.s.gray, "gray")
    assert py.polarity == lib.aek_light_calibration_polarity(c.p)
    for a, b in zip(py.thresholds, c.thresholds(), strict=True):
        same(a, b, "thresholds")
    for raw in probes:
        norm = py.normalise(raw)
        same(norm, lib.aek_light_calibration_normalise(c.p, raw), f"normalise({raw!r})")
        assert py.classify_norm(norm) == lib.aek_light_calibration_classify_norm(c.p, norm)
        assert py.classify(raw) == lib.aek_light_calibration_classify(c.p, raw)
        py_norm, py_cls = py.normalise_classify(raw)
        c_norm, c_cls = c.normalise_classify(raw)
        same(py_norm, c_norm, f"normalise_classify({raw!r})")
        assert py_cls == c_cls


# ------------------------------------------------------------------------------------------------
# input generators: hypothesis draws the seed and the parameters, a seeded Random the 200-step
# sequences (a sequence of 1400 hypothesis floats would not fit its example buffer); the `wild`
# tests below let hypothesis draw every float of shorter sequences, infinities and NaN included


def pick(r: random.Random, lo: float, hi: float, specials: tuple[float, ...] = ()) -> float:
    if specials and r.random() < 0.08:
        return r.choice(specials)
    return r.uniform(lo, hi)


CMD_SPECIALS = (0.0, -0.0, 100.0, -100.0, 150.0, -150.0, 1e-300, -1e-300)


def balancer_inputs(seed: int, n: int = 200) -> list[tuple[float, ...]]:
    r = random.Random(seed)
    enc_l = enc_r = 0.0
    offset = r.uniform(550.0, 650.0)
    out = []
    for _ in range(n):
        enc_l += pick(r, -15.0, 15.0, (0.0, 360.0, -360.0))
        enc_r += pick(r, -15.0, 15.0, (0.0, 360.0, -360.0))
        out.append((pick(r, -100.0, 100.0, CMD_SPECIALS), pick(r, -100.0, 100.0, CMD_SPECIALS),
                    pick(r, offset - 200.0, offset + 200.0, (offset, 0.0, 1023.0)), offset,
                    enc_l, enc_r, pick(r, 6000.0, 9500.0, (8000.0, 7000.0))))
    return out


finite = st.floats(allow_nan=False, allow_infinity=False)
wild = st.floats(allow_nan=True, allow_infinity=True)
params_strategy = st.one_of(
    st.sampled_from(list(PRESETS.values())),
    st.builds(BalancerParams, a_d=st.floats(0.0, 1.0), a_r=st.floats(0.0, 1.0),
              k_f=st.tuples(*[st.floats(-60.0, 60.0)] * 4), k_i=st.floats(-2.0, 2.0),
              k_phidot=st.floats(0.0, 60.0), k_thetadot=st.floats(0.0, 20.0),
              battery_gain=st.floats(1e-4, 1e-2), battery_offset=st.floats(0.0, 2.0),
              exec_period_s=st.floats(1e-3, 0.1)),
)
seeds = st.integers(0, 2**64 - 1)


# ------------------------------------------------------------------------------------------------
# balancer


def test_params_presets_match(lib):
    for fn, py in (("aek_balancer_params_init", BalancerParams()),
                   ("aek_balancer_params_nxt", PRESETS["nxt"]),
                   ("aek_balancer_params_rcx", PRESETS["rcx"])):
        c = CBalancerParams()
        getattr(lib, fn)(ctypes.byref(c))
        for name in ("a_d", "a_r", "k_i", "k_phidot", "k_thetadot", "battery_gain", "battery_offset",
                     "exec_period_s"):
            same(getattr(py, name), getattr(c, name), f"{fn} {name}")
        for k in range(4):
            same(py.k_f[k], c.k_f[k], f"{fn} k_f[{k}]")
    # NULL params are the defaults, and init resets
    b = CB(lib)
    assert list(b.s.params.k_f) == list(BalancerParams().k_f)
    assert (b.s.err_theta, b.s.psi, b.s.theta_lpf, b.s.theta_ref, b.s.thetadot_cmd_lpf,
            b.s.saturated) == (0.0, 0.0, 0.0, 0.0, 0.0, 0)


def test_balancer_first_steps_from_rest(lib):
    py, c = Balancer(), CB(lib)
    # gyro 10 deg/s above offset, wheels at zero, no commands, 8000 mV (see tests/runtime)
    assert c.step(0.0, 0.0, 610.0, 600.0, 0.0, 0.0, 8000.0) == (OK, (7, 7))
    assert py.step(0.0, 0.0, 610.0, 600.0, 0.0, 0.0, 8000.0) == (7, 7)
    same_balancer(py, c, "step 1")
    assert c.s.psi > 0.0 and c.s.theta_lpf == 0.0 and c.s.err_theta == 0.0
    assert c.step(0.0, 0.0, 610.0, 600.0, 0.0, 0.0, 8000.0) == (OK, (8, 8))
    py.step(0.0, 0.0, 610.0, 600.0, 0.0, 0.0, 8000.0)
    same_balancer(py, c, "step 2")
    # a positive turn turns left; reset clears every state
    lib.aek_balancer_reset(ctypes.byref(c.s))
    assert c.step(0.0, 100.0, 610.0, 600.0, 0.0, 0.0, 8000.0) == (OK, (-17, 32))
    lib.aek_balancer_reset(ctypes.byref(c.s))
    same_balancer(Balancer(), c, "reset")


def test_balancer_forward_truncates_toward_zero(lib):
    c = CB(lib)
    assert c.step(100.0, 0.0, 600.0, 600.0, 0.0, 0.0, 8000.0) == (OK, (0, 0))  # int(-0.41) is 0


def test_balancer_saturation_at_both_limits(lib):
    for gyro, pwm in ((1600.0, 100), (-400.0, -100)):
        py, c = Balancer(), CB(lib)
        assert c.step(0.0, 0.0, gyro, 600.0, 0.0, 0.0, 8000.0) == (OK, (pwm, pwm))
        assert c.s.saturated == 1
        py.step(0.0, 0.0, gyro, 600.0, 0.0, 0.0, 8000.0)
        same_balancer(py, c, f"gyro {gyro}")
    c = CB(lib)
    c.step(0.0, 0.0, 610.0, 600.0, 0.0, 0.0, 8000.0)
    assert c.s.saturated == 0


def test_balancer_errors_where_python_raises(lib):
    # a zero divisor (battery gain * 0 mV - 0 offset): Python raises before changing any state
    params = BalancerParams(battery_offset=0.0)
    py, c = Balancer(params), CB(lib, params)
    py.step(10.0, 0.0, 610.0, 600.0, 1.0, 2.0, 8000.0)
    c.step(10.0, 0.0, 610.0, 600.0, 1.0, 2.0, 8000.0)
    before = bytes(c.s)
    with pytest.raises(ZeroDivisionError):
        py.step(10.0, 0.0, 610.0, 600.0, 1.0, 2.0, 0.0)
    assert c.step(10.0, 0.0, 610.0, 600.0, 1.0, 2.0, 0.0) == (B_EZERODIV, None)
    assert bytes(c.s) == before
    same_balancer(py, c, "after zero division")
    # a NaN gyro: Python updates the states, then int(nan) raises
    with pytest.raises(ValueError):
        py.step(0.0, 0.0, math.nan, 600.0, 0.0, 0.0, 8000.0)
    assert c.step(0.0, 0.0, math.nan, 600.0, 0.0, 0.0, 8000.0) == (B_ENAN, None)
    same_balancer(py, c, "after NaN")
    assert math.isnan(c.s.psi)


@given(params_strategy, seeds)
@props(150)
def test_balancer_matches_python_over_200_steps(lib, params, seed):
    run_balancer(lib, params, balancer_inputs(seed))


@given(params_strategy, st.lists(st.tuples(*[wild] * 7), min_size=1, max_size=30))
@props(300)
def test_balancer_matches_python_on_any_floats(lib, params, inputs):
    run_balancer(lib, params, inputs)


# ------------------------------------------------------------------------------------------------
# direct drive and the drive stage


def test_direct_drive_examples(lib):
    c = CDD(lib, 1.0)
    assert c.step(100.0, 0.0) == (OK, (100, 100)) and c.s.saturated == 0  # exactly 100 is no clip
    assert c.step(100.5, 0.0) == (OK, (100, 100)) and c.s.saturated == 1
    assert c.step(-150.0, 0.0) == (OK, (-100, -100)) and c.s.saturated == 1
    assert c.step(20.0, 10.0) == (OK, (10, 30)) and c.s.saturated == 0  # positive turn: left
    c.step(200.0, 0.0)
    lib.aek_direct_drive_reset(ctypes.byref(c.s))
    assert c.s.saturated == 0
    assert c.step(math.nan, 0.0) == (B_ENAN, None)


@given(st.one_of(st.floats(-3.0, 3.0), wild), seeds)
@props(150)
def test_direct_drive_matches_python(lib, gain, seed):
    r = random.Random(seed)
    py, c = DirectDrive(gain), CDD(lib, gain)
    for k in range(200):
        fwd, turn = pick(r, -150.0, 150.0, CMD_SPECIALS), pick(r, -150.0, 150.0, CMD_SPECIALS)
        assert py_call(py.step, fwd, turn) == c.step(fwd, turn), f"step {k}"
        assert int(py.saturated) == c.s.saturated
    py.reset()
    lib.aek_direct_drive_reset(ctypes.byref(c.s))
    assert int(py.saturated) == c.s.saturated == 0


def test_drive_offset_clip_and_saturation_pct(lib):
    c = CD(lib)
    assert c.saturation_pct == 0.0  # no tick yet
    assert c.apply(90.0, 95.0, 20.0) == (OK, (100, 100))  # the offset pushed both past the limit
    assert (c.s.ticks, c.s.saturated_ticks) == (1, 1)
    assert c.apply(50.0, -50.0, 10.0) == (OK, (60, -40))
    assert c.apply(-95.0, 0.0, -10.0) == (OK, (-100, -10))
    assert c.apply(10.0, 10.0, 0.0, True) == (OK, (10, 10))  # the mixer had clipped
    assert (c.s.ticks, c.s.saturated_ticks) == (4, 3)
    assert c.saturation_pct == 75.0
    assert c.apply(1.9, -1.9, 0.0) == (OK, (1, -1))  # truncation toward zero
    lib.aek_drive_reset_counts(ctypes.byref(c.s))
    assert (c.s.ticks, c.s.saturated_ticks, c.saturation_pct) == (0, 0, 0.0)
    narrow = CD(lib, 30)
    assert narrow.apply(40.0, -40.0) == (OK, (30, -30)) and narrow.s.saturated_ticks == 1
    # int(nan) raises in Python after the tick was counted
    assert c.apply(0.0, 0.0, math.nan) == (B_ENAN, None) and c.s.ticks == 1


@given(st.integers(-5, 250), seeds)
@props(150)
def test_drive_matches_python(lib, limit, seed):
    r = random.Random(seed)
    py, c = Drive(limit), CD(lib, limit)
    for k in range(200):
        left, right = pick(r, -300.0, 300.0, CMD_SPECIALS), pick(r, -300.0, 300.0, CMD_SPECIALS)
        offset = pick(r, -50.0, 50.0, (0.0, 0.0, 0.0, -0.0, math.nan))
        mixer_sat = r.random() < 0.2
        assert py_call(py.apply, left, right, offset, mixer_sat) == c.apply(left, right, offset, mixer_sat), k
        same_drive(py, c, f"step {k}")
    py.reset_counts()
    lib.aek_drive_reset_counts(ctypes.byref(c.s))
    same_drive(py, c, "reset")


@given(params_strategy, seeds)
@props(100)
def test_balance_task_pipeline_matches_python(lib, params, seed):
    """What BalanceTask does every 4 ms: the balancer, then the drive stage with the PWM offset."""
    r = random.Random(seed)
    py_b, c_b, py_d, c_d = Balancer(params), CB(lib, params), Drive(), CD(lib)
    for k, args in enumerate(balancer_inputs(seed)):
        py_out, c_out = py_balancer_step(py_b, *args), c_b.step(*args)
        assert py_out == c_out, k
        if py_out[1] is None:
            continue
        left, right = py_out[1]
        offset = pick(r, -30.0, 30.0, (0.0,))
        assert (py_call(py_d.apply, left, right, offset, py_b.saturated)
                == c_d.apply(left, right, offset, bool(c_b.s.saturated))), k
        same_balancer(py_b, c_b, f"step {k}")
        same_drive(py_d, c_d, f"step {k}")


# ------------------------------------------------------------------------------------------------
# odometry


def test_odometry_examples(lib):
    assert CO(lib, 0.0, 140.0).code == O_EINVAL
    assert CO(lib, 40.0, -1.0).code == O_EINVAL
    c = CO(lib, 40.0, 140.0, 100.0, 200.0, 0.0)
    assert c.code == OK
    c.reset_encoders(0.0, 0.0)
    assert c.update(360.0, 360.0) == OK  # one turn of both wheels: 2 pi r ahead
    py = Odometry(40.0, 140.0, x=100.0, y=200.0)
    py.reset_encoders(0.0, 0.0)
    py.update(360.0, 360.0)
    same_odometry(py, c, "straight")
    assert c.s.x == pytest.approx(100.0 + 2 * math.pi * 40.0) and c.s.max_x == c.s.x
    # a quarter turn on the spot: right wheel forward, left back, pi/2 * d each
    deg = (math.pi / 2 * 70.0) / (2 * math.pi * 40.0 / 360.0)
    c.update(360.0 - deg, 360.0 + deg)
    assert c.heading_deg == pytest.approx(90.0)
    c.set_pose(None, -5.0, 180.0)
    assert (c.s.y, c.s.min_y, c.heading_deg) == (-5.0, -5.0, 180.0)
    # math.cos(inf) raises in Python: the encoders were taken, nothing else changed
    c.set_pose(None, None, math.inf)
    x_before = c.s.x
    assert c.update(400.0, 400.0) == O_EDOM
    assert (c.s.e0_left, c.s.x) == (400.0, x_before)


def odometry_pair(lib, radius: float, tread: float, pose) -> tuple[Odometry, CO]:
    """The Python odometry and the C one, made alike."""
    py, c = Odometry(radius, tread, x=pose[0], y=pose[1], heading_deg=pose[2]), CO(lib, radius, tread, *pose)
    assert c.code == OK
    return py, c


def random_odometry_session(r: random.Random, py: Odometry, c: CO, n: int = 200) -> None:
    enc_l, enc_r = pick(r, -1e4, 1e4, (0.0,)), pick(r, -1e4, 1e4, (0.0,))
    py.reset_encoders(enc_l, enc_r)
    c.reset_encoders(enc_l, enc_r)
    for k in range(n):
        if r.random() < 0.05:
            pose = [pick(r, -3000.0, 3000.0, (0.0, -0.0)) if r.random() < 0.5 else None for _ in range(3)]
            py.set_pose(*pose)
            c.set_pose(*pose)
        enc_l += pick(r, -20.0, 20.0, (0.0, 1e6, -1e6))
        enc_r += pick(r, -20.0, 20.0, (0.0, 1e6, -1e6))
        assert py_odometry_update(py, enc_l, enc_r) == c.update(enc_l, enc_r), f"step {k}"
        same_odometry(py, c, f"step {k}")


@given(st.tuples(*[wild] * 5), st.lists(st.tuples(wild, wild), max_size=20),
       st.tuples(st.none() | wild, st.none() | wild, st.none() | wild))
@props(300)
def test_odometry_matches_python_on_any_floats(lib, init, encoders, pose):
    py, c = py_odometry(*init), CO(lib, *init)
    assert (py is None) == (c.code == O_EINVAL)
    if py is None:
        return
    same_odometry(py, c, "init")
    for k, (left, right) in enumerate(encoders):
        if k == len(encoders) // 2:
            py.set_pose(*pose)
            c.set_pose(*pose)
        assert py_odometry_update(py, left, right) == c.update(left, right), f"step {k}"
        same_odometry(py, c, f"step {k}")


def test_odometry_tiny_tread_divides_by_zero_as_python_does(lib):
    tread = 5e-324  # half of it rounds to 0.0
    py, c = Odometry(1.0, tread), CO(lib, 1.0, tread)
    assert py_odometry_update(py, 1.0, 2.0) == c.update(1.0, 2.0) == O_EZERODIV
    same_odometry(py, c, "after")


def test_odometry_cos_sin_are_pythons_on_many_angles(lib):
    """gcc merges the update's cos(mid) and sin(mid) into one sincos() call; CPython calls cos and
    sin. On glibc they agree bit for bit: checked here on headings from 1e-300 to 1e22 degrees."""
    r = random.Random(20240601)
    c = CO(lib, 360.0 / (2.0 * math.pi), 100.0)  # 1 mm per encoder degree (to rounding)
    py = Odometry(360.0 / (2.0 * math.pi), 100.0)
    for k in range(20000):
        heading = r.uniform(-1.0, 1.0) * 10.0 ** r.uniform(-300.0, 22.0)
        py.set_pose(0.0, 0.0, heading)
        c.set_pose(0.0, 0.0, heading)
        py.update(k + 1.0, k + 1.0)
        c.update(k + 1.0, k + 1.0)
        same(py.x, c.s.x, f"x at heading {heading!r}")
        same(py.y, c.s.y, f"y at heading {heading!r}")


def test_odometry_update_yaw_examples(lib):
    c, py = CO(lib, 40.0, 140.0, 10.0, 20.0, 30.0), Odometry(40.0, 140.0, x=10.0, y=20.0, heading_deg=30.0)
    for o in (c, py):
        o.reset_encoders(5.0, 5.0)
        o.reset_yaw(12.5)
    same_odometry(py, c, "reset")
    # the wheels say straight on; the IMU says a quarter turn left: the IMU wins
    assert c.update_yaw(365.0, 365.0, 102.5) == OK
    py.update_yaw(365.0, 365.0, 102.5)
    same_odometry(py, c, "quarter turn")
    assert c.heading_deg == pytest.approx(120.0)
    # a spin of the wheels on the spot with the IMU still: no heading change, no distance
    assert c.update_yaw(265.0, 465.0, 102.5) == OK
    py.update_yaw(265.0, 465.0, 102.5)
    same_odometry(py, c, "slip")
    assert c.heading_deg == pytest.approx(120.0)
    # an infinite yaw: math.cos raises; the encoders and the yaw were taken, the pose was not moved
    x_before = c.s.x
    assert c.update_yaw(300.0, 300.0, math.inf) == O_EDOM
    assert py_odometry_update_yaw(py, 300.0, 300.0, math.inf) == O_EDOM
    assert (c.s.e0_left, c.s.x) == (300.0, x_before)
    same_odometry(py, c, "inf")


def random_yaw_session(r: random.Random, py: Odometry, c: CO, n: int = 200) -> None:
    enc_l, enc_r, yaw = pick(r, -1e4, 1e4, (0.0,)), pick(r, -1e4, 1e4, (0.0,)), pick(r, -720.0, 720.0)
    for o in (py, c):
        o.reset_encoders(enc_l, enc_r)
        o.reset_yaw(yaw)
    for k in range(n):
        if r.random() < 0.05:
            pose = [pick(r, -3000.0, 3000.0, (0.0, -0.0)) if r.random() < 0.5 else None for _ in range(3)]
            py.set_pose(*pose)
            c.set_pose(*pose)
        if r.random() < 0.5:  # the two kinds of step, mixed (the heading of either)
            enc_l += pick(r, -20.0, 20.0, (0.0, 1e6))
            enc_r += pick(r, -20.0, 20.0, (0.0, -1e6))
            yaw += pick(r, -5.0, 5.0, (0.0, -0.0, 1e-300))
            assert py_odometry_update_yaw(py, enc_l, enc_r, yaw) == c.update_yaw(enc_l, enc_r, yaw), k
        else:
            enc_l += pick(r, -20.0, 20.0)
            enc_r += pick(r, -20.0, 20.0)
            assert py_odometry_update(py, enc_l, enc_r) == c.update(enc_l, enc_r), f"step {k}"
        same_odometry(py, c, f"step {k}")


@pytest.mark.parametrize("session", [random_odometry_session, random_yaw_session],
                         ids=["update", "update_yaw"])
@given(st.floats(0.5, 100.0), st.floats(10.0, 500.0), st.tuples(*[st.floats(-5000.0, 5000.0)] * 3), seeds)
@props(150)
def test_odometry_matches_python_over_200_steps(lib, session, radius, tread, pose, seed):
    py, c = odometry_pair(lib, radius, tread, pose)
    same_odometry(py, c, "init")
    session(random.Random(seed), py, c)


@given(st.tuples(st.floats(0.5, 100.0), st.floats(10.0, 500.0), wild, wild, wild),
       st.lists(st.tuples(wild, wild, wild), max_size=20), wild)
@props(300)
def test_odometry_update_yaw_matches_python_on_any_floats(lib, init, steps, yaw0):
    py, c = Odometry(init[0], init[1], x=init[2], y=init[3], heading_deg=init[4]), CO(lib, *init)
    py.reset_yaw(yaw0)
    c.reset_yaw(yaw0)
    same_odometry(py, c, "init")
    for k, (left, right, yaw) in enumerate(steps):
        assert py_odometry_update_yaw(py, left, right, yaw) == c.update_yaw(left, right, yaw), k
        same_odometry(py, c, f"step {k}")


# ------------------------------------------------------------------------------------------------
# light


def test_moving_average_examples(lib):
    assert CMA(lib, MAX_WINDOW + 1).code == L_EWINDOW  # larger than the fixed ring: refused
    assert CMA(lib, 0).code == L_EWINDOW
    assert CMA(lib, -3).code == L_EWINDOW
    assert CMA(lib, MAX_WINDOW).code == OK
    c = CMA(lib, 4)
    assert c.code == OK and c.value == 0.0
    assert [c.add(v) for v in (400.0, 420.0, 440.0, 460.0, 480.0)] == [400.0, 410.0, 420.0, 430.0, 450.0]
    c.reset()
    assert (c.s.i, c.s.n, c.s.sum, c.value) == (0, 0, 0.0, 0.0) and list(c.s.buf) == [0.0] * MAX_WINDOW


@given(st.integers(1, MAX_WINDOW), seeds, st.sampled_from([1.0, 1e3, 1e12]))
@props(150)
def test_moving_average_matches_python_over_200_samples(lib, window, seed, spread):
    r = random.Random(seed)
    py, c = MovingAverage(window), CMA(lib, window)
    assert c.code == OK
    same_average(py, c, "init")
    for k in range(200):
        sample = pick(r, 300.0, 900.0, (0.0, -0.0, 1e-7 * spread, -spread, spread))
        if r.random() < 0.3:
            sample *= spread  # magnitudes far apart: the running sum rounds differently from sum()
        same(py.add(sample), c.add(sample), f"add {k}")
        same_average(py, c, f"sample {k}")
        if r.random() < 0.01:
            py.reset()
            c.reset()
            same_average(py, c, f"reset at {k}")


@given(st.integers(1, 8), st.lists(wild, max_size=40))
@props(300)
def test_moving_average_matches_python_on_any_floats(lib, window, samples):
    py, c = MovingAverage(window), CMA(lib, window)
    for k, sample in enumerate(samples):
        same(py.add(sample), c.add(sample), f"add {k}")
        same_average(py, c, f"sample {k}")


def test_calibration_examples(lib):
    nominal = CCal(lib, 0.0, 1.0, None)
    lib.aek_light_calibration_nxt_nominal(nominal.p)
    same_calibration(lib, NXT_NOMINAL, nominal, [400.0, 499.9, 500.0, 600.0, 700.0, 800.0, 900.0])
    assert [nominal.normalise_classify(v)[1] for v in (450.0, 500.0, 650.0, 700.0)] == [0, 1, 1, 2]
    assert CCal(lib, 500.0, 500.0, None).code == L_EEQUAL
    assert CCal(lib, 400.0, 800.0, 900.0).code == L_EGRAY
    assert CCal(lib, 400.0, 800.0, 400.0).code == L_EGRAY  # on white: not strictly between
    ev3 = CCal(lib, 55.0, 0.0, None)  # the EV3 reflect value falls with darkness
    assert ev3.code == OK and lib.aek_light_calibration_polarity(ev3.p) == -1
    assert ev3.thresholds() == (0.5, 0.5)
    assert [lib.aek_light_color_name(k).decode() for k in range(len(COLOR_NAMES))] == list(COLOR_NAMES)
    assert lib.aek_light_color_name(len(COLOR_NAMES)) is None and lib.aek_light_color_name(-1) is None


@given(st.floats(-1000.0, 1000.0), st.floats(-1000.0, 1000.0),
       st.none() | st.floats(-1000.0, 1000.0) | st.floats(0.0, 1.0), seeds)
@props(300)
def test_calibration_matches_python(lib, white, black, gray, seed):
    if gray is not None and gray <= 1.0:  # a fraction of the way from white to black
        gray = white + gray * (black - white)
    code, py = py_calibration(white, black, gray)
    c = CCal(lib, white, black, gray)
    assert code == c.code
    if py is not None:
        r = random.Random(seed)
        probes = [pick(r, min(white, black) - 100.0, max(white, black) + 100.0, (white, black))
                  for _ in range(200)]
        low, high = py.thresholds
        # the thresholds themselves, mapped back to raw, probe the boundaries
        probes += [white + low * (black - white), white + high * (black - white)]
        same_calibration(lib, py, c, probes)


@given(wild, wild, st.none() | wild, st.lists(wild, max_size=20))
@props(300)
def test_calibration_matches_python_on_any_floats(lib, white, black, gray, probes):
    code, py = py_calibration(white, black, gray)
    c = CCal(lib, white, black, gray)
    assert code == c.code
    if py is not None:
        same_calibration(lib, py, c, probes)


@given(st.integers(1, MAX_WINDOW), st.floats(0.0, 1000.0), st.floats(0.0, 1000.0), seeds)
@props(100)
def test_light_task_pipeline_matches_python(lib, window, white, black, seed):
    """What LightTask does every 4 ms: smooth the raw reading, then normalise and classify it."""
    code, cal = py_calibration(white, black, (white + black) / 2.0)
    c_cal = CCal(lib, white, black, (white + black) / 2.0)
    assert code == c_cal.code
    if cal is None:
        return
    r = random.Random(seed)
    py_ma, c_ma = MovingAverage(window), CMA(lib, window)
    for k in range(200):
        raw = float(r.randint(0, 1023)) if r.random() < 0.5 else r.uniform(0.0, 1023.0)
        py_smooth, c_smooth = py_ma.add(raw), c_ma.add(raw)
        same(py_smooth, c_smooth, f"smooth {k}")
        py_norm, py_cls = cal.normalise_classify(py_smooth)
        c_norm, c_cls = c_cal.normalise_classify(c_smooth)
        same(py_norm, c_norm, f"norm {k}")
        assert py_cls == c_cls, k


# ------------------------------------------------------------------------------------------------
# the colour sensor: hsv and the hue classes


def c_hsv(lib: ctypes.CDLL, r: float, g: float, b: float) -> tuple[float, float, float]:
    h, s, v = real(), real(), real()
    lib.aek_hsv(r, g, b, ctypes.byref(h), ctypes.byref(s), ctypes.byref(v))
    return h.value, s.value, v.value


class CHC:
    """HueClasses in C over a table of plan.Hue (kept alive here, as the plan's tables are)."""

    def __init__(self, lib: ctypes.CDLL, hues: tuple[PL.Hue, ...], saturation: float,
                 brightness: float) -> None:
        self.lib = lib
        self.table = (CHue * max(1, len(hues)))(*[CHue(COLOR_CODES[h.name], h.lo_deg, h.hi_deg)
                                                   for h in hues])
        self.s = CHueClasses()
        self.code = lib.aek_hue_classes_init(ctypes.byref(self.s), self.table, len(hues),
                                             saturation, brightness)

    def classify(self, h: float, s: float, v: float) -> int:
        return self.lib.aek_hue_classes_classify(ctypes.byref(self.s), h, s, v)


def py_hue_classes(hues: tuple[PL.Hue, ...], saturation: float, brightness: float) -> HueClasses:
    return HueClasses([(h.name, h.lo_deg, h.hi_deg) for h in hues], saturation, brightness)


def same_hsv(lib: ctypes.CDLL, r: float, g: float, b: float) -> tuple[float, float, float]:
    py = hsv(r, g, b)
    c = c_hsv(lib, r, g, b)
    for name, a, bb in zip(("hue", "saturation", "brightness"), py, c, strict=True):
        same(a, bb, f"{name} of {(r, g, b)!r}")
    return py


counts = st.floats(0.0, 1024.0) | st.integers(0, 1024).map(float)


def test_hsv_examples(lib):
    assert same_hsv(lib, 1024.0, 0.0, 0.0) == (0.0, 100.0, 100.0)
    assert same_hsv(lib, 0.0, 512.0, 0.0) == (120.0, 100.0, 50.0)
    assert same_hsv(lib, 0.0, 0.0, 1024.0) == (240.0, 100.0, 100.0)
    assert same_hsv(lib, 1024.0, 0.0, 1.0)[0] > 359.0  # a red just past magenta: wraps below 360
    assert same_hsv(lib, 0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)
    assert same_hsv(lib, 300.0, 300.0, 300.0) == (0.0, 0.0, 300.0 * 100.0 / 1024.0)
    for rgb in [(0.0, 0.0, -1.0), (-5.0, -1.0, -2.0), (math.nan, 1.0, 2.0), (1.0, math.inf, 2.0)]:
        same_hsv(lib, *rgb)


@given(counts, counts, counts)
@props(3000)
def test_hsv_matches_python_on_sensor_counts(lib, r, g, b):
    same_hsv(lib, r, g, b)


@given(wild, wild, wild)
@props(500)
def test_hsv_matches_python_on_any_floats(lib, r, g, b):
    same_hsv(lib, r, g, b)


def test_hue_classes_examples(lib):
    py = py_hue_classes(PL.DEFAULT_HUES, 35.0, 10.0)
    c = CHC(lib, PL.DEFAULT_HUES, 35.0, 10.0)
    assert c.code == OK
    probes = {(0.0, 100.0, 100.0): "red", (350.0, 50.0, 50.0): "red", (20.0, 50.0, 50.0): "red",
              (30.0, 50.0, 50.0): None, (50.0, 50.0, 50.0): "yellow", (120.0, 50.0, 50.0): "green",
              (220.0, 50.0, 50.0): "blue", (270.0, 50.0, 50.0): None,
              (220.0, 34.9, 50.0): None, (220.0, 50.0, 9.9): None, (220.0, 35.0, 10.0): "blue"}
    for (h, s, v), name in probes.items():
        want = -1 if name is None else COLOR_CODES[name]
        assert py.classify(h, s, v) == c.classify(h, s, v) == want, (h, s, v)
    assert CHC(lib, (), 35.0, 10.0).classify(220.0, 50.0, 50.0) == -1
    assert lib.aek_hue_classes_init(ctypes.byref(CHueClasses()), None, 1, 0.0, 0.0) == L_EHUE
    assert lib.aek_hue_classes_init(ctypes.byref(CHueClasses()), (CHue * 1)(CHue(7, 0.0, 1.0)), 1,
                                    0.0, 0.0) == L_EHUE
    assert lib.aek_hue_classes_init(ctypes.byref(CHueClasses()), None, -1, 0.0, 0.0) == L_EHUE


hue_deg = st.floats(0.0, 360.0) | st.integers(0, 360).map(float)
hue_ranges = st.lists(st.builds(PL.Hue, st.sampled_from(COLOR_NAMES[3:]), hue_deg, hue_deg),
                      max_size=6).map(tuple)


@given(hue_ranges, st.floats(0.0, 100.0), st.floats(0.0, 100.0), st.lists(st.tuples(counts, counts, counts),
                                                                          min_size=1, max_size=50))
@props(500)
def test_hue_classes_match_python_on_random_rgb(lib, hues, saturation, brightness, readings):
    """What LightTask does with an RGB reading: hsv, then the first hue range that holds."""
    py = py_hue_classes(hues, saturation, brightness)
    c = CHC(lib, hues, saturation, brightness)
    assert c.code == OK
    for r, g, b in readings:
        h, s, v = same_hsv(lib, r, g, b)
        assert py.classify(h, s, v) == c.classify(h, s, v), (hues, (r, g, b))
    for h, s, v in [(hue.lo_deg, 50.0, 50.0) for hue in hues] + [(hue.hi_deg, 50.0, 50.0) for hue in hues]:
        assert py.classify(h, s, v) == c.classify(h, s, v), (hues, h)  # on a range's ends


@given(hue_ranges, wild, wild, st.lists(st.tuples(wild, wild, wild), max_size=20))
@props(300)
def test_hue_classes_match_python_on_any_floats(lib, hues, saturation, brightness, probes):
    py = py_hue_classes(hues, saturation, brightness)
    c = CHC(lib, hues, saturation, brightness)
    for h, s, v in probes:
        assert py.classify(h, s, v) == c.classify(h, s, v)
