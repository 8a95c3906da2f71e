"""Yamamoto's gain design re-run (runtime/lqr.py): what it gives on the simulated plant, and the
wheel radii each nxtOSEK preset was made for (balancer.PRESET_TYRES), derived here."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from aekrunner.runtime import lqr
from aekrunner.runtime.balancer import (
    FIT_TOLERANCE,
    NXT_STD_TIRE_K_F,
    PRESET_TYRES,
    PRESETS,
    RCX_MOTORCYCLE_TIRE_K_F,
)
from aekrunner.sim.dynamics import make_accelerations
from aekrunner.sim.params import PlantParams

NOMINAL = PlantParams()  # the paper's plant, R = 40 mm: the simulated robot


def at(radius_m: float) -> PlantParams:
    return replace(NOMINAL, wheel_radius=radius_m)


def misfit_at(radius_mm: float, preset) -> float:
    return lqr.misfit(lqr.servo_gains(at(radius_mm / 1000)).k_f, preset)


def test_the_linear_model_is_the_simulated_plant_linearised():
    a, b = lqr.pitch_model(NOMINAL)
    f = make_accelerations(NOMINAL)
    eps = 1e-7
    # variables of f: psi, thetadot, psidot, phidot, v_left, v_right; state columns 1..3, inputs
    for row, acc in ((2, 0), (3, 1)):
        for col, var in ((1, 0), (2, 1), (3, 2)):
            lo, hi = [0.0] * 6, [0.0] * 6
            lo[var], hi[var] = -eps, eps
            d = (f(*hi, 0.0, 1.0)[acc] - f(*lo, 0.0, 1.0)[acc]) / (2 * eps)
            assert d == pytest.approx(a[row, col], rel=1e-6)
        for wheel in (0, 1):
            lo, hi = [0.0] * 6, [0.0] * 6
            lo[4 + wheel], hi[4 + wheel] = -eps, eps
            d = (f(*hi, 0.0, 1.0)[acc] - f(*lo, 0.0, 1.0)[acc]) / (2 * eps)
            assert d == pytest.approx(b[row, wheel], rel=1e-6)
    assert a[0].tolist() == [0, 0, 1, 0] and a[1].tolist() == [0, 0, 0, 1] and not a[:, 0].any()


def test_the_riccati_solution_solves_the_equation_and_stabilises():
    a, b = lqr.pitch_model(NOMINAL)
    a_bar = np.block([[a, np.zeros((4, 1))], [np.array([[1.0, 0, 0, 0, 0]])]])
    b_bar = np.vstack([b, np.zeros((1, 2))])
    q, r = np.diag(lqr.Q_WEIGHTS), lqr.R_WEIGHT * np.eye(2)
    x = lqr.care(a_bar, b_bar, q, r)
    residual = a_bar.T @ x + x @ a_bar - x @ b_bar @ np.linalg.solve(r, b_bar.T) @ x + q
    assert np.abs(residual).max() < 1e-8 * np.abs(x).max()
    assert np.all(np.linalg.eigvalsh(x) > 0)
    k = np.linalg.solve(r, b_bar.T @ x)
    assert np.all(np.linalg.eigvals(a_bar - b_bar @ k).real < 0)
    with pytest.raises(ValueError, match="stabilising"):
        lqr.care(np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), np.eye(1))


def test_the_nominal_plant_gives_the_packages_gains():
    """On the paper's plant (R = 40 mm) the recipe gives the gain matrix that the parameter script
    of the NXTway-GS package lists as pre-calculated, K_I = -0.44721 of nxtOSEK, and the theta'
    gain after the 0.85."""
    g = lqr.servo_gains(NOMINAL)
    assert g.k_f == pytest.approx((-0.8351, -34.1896, -1.2935 * 0.85, -2.8141), abs=1e-4)
    assert g.k_i == pytest.approx(PRESETS["rcx"].k_i, abs=1e-5) == -math.sqrt(4e2 / (2 * 1e3))


def test_at_40_mm_the_recipe_gives_the_rcx_gains_not_the_nxt_ones():
    k_f = lqr.servo_gains(NOMINAL).k_f
    off = [x / y - 1 for x, y in zip(k_f, RCX_MOTORCYCLE_TIRE_K_F)]
    # -4.0 %, +6.8 %, -4.9 %, +0.9 %: the RCX preset within 7 % on every gain
    assert off == pytest.approx([-0.040, 0.068, -0.049, 0.009], abs=0.001)
    assert lqr.misfit(k_f, RCX_MOTORCYCLE_TIRE_K_F) < 0.07
    # the NXT preset's pitch-rate gain is 26 % stronger than what a 40 mm wheel calls for
    assert lqr.misfit(k_f, NXT_STD_TIRE_K_F) > 0.20
    assert misfit_at(40.8, RCX_MOTORCYCLE_TIRE_K_F) < 0.06  # the RCX tyre's own 81.6 mm / 2


@pytest.mark.parametrize(("preset", "best_mm", "residual"),
                         [("nxt", 32.1, 0.036), ("rcx", 42.4, 0.041)])
def test_where_each_preset_is_reproduced_best(preset, best_mm, residual):
    """NXT_STD_TIRE at 32 mm (between 31 and 34), the RCX tyre's gains at 42 mm (40 to 45)."""
    k_f = PRESETS[preset].k_f
    radii = np.arange(25.0, 50.0, 0.1)
    errors = [misfit_at(r, k_f) for r in radii]
    best = float(radii[int(np.argmin(errors))])
    assert best == pytest.approx(best_mm, abs=0.05)
    assert min(errors) == pytest.approx(residual, abs=0.001)
    assert 2 * min(errors) < FIT_TOLERANCE  # the tolerance is well above the best residual


@pytest.mark.parametrize("preset", sorted(PRESET_TYRES))
def test_each_presets_declared_radii_are_where_the_recipe_fits_it(preset):
    lo, hi = lqr.fit_range(at, PRESETS[preset].k_f, tolerance=FIT_TOLERANCE)
    declared = PRESET_TYRES[preset].fit_mm
    # declared: the derived range in mm, rounded inwards to 0.1 mm
    assert declared == (math.ceil(lo * 1e4) / 10, math.floor(hi * 1e4) / 10)
    assert misfit_at(declared[0], PRESETS[preset].k_f) <= FIT_TOLERANCE
    assert misfit_at(declared[1], PRESETS[preset].k_f) <= FIT_TOLERANCE
    assert misfit_at(declared[0] - 0.1, PRESETS[preset].k_f) > FIT_TOLERANCE
    assert misfit_at(declared[1] + 0.1, PRESETS[preset].k_f) > FIT_TOLERANCE


def test_the_tolerance_keeps_the_presets_apart():
    ranges = sorted(PRESET_TYRES[k].fit_mm for k in PRESET_TYRES)
    assert ranges[0][1] < ranges[1][0]  # at 10 %: apart
    wide = sorted(lqr.fit_range(at, PRESETS[k].k_f, tolerance=0.15) for k in PRESETS)
    assert wide[0][1] > wide[1][0]  # at 15 % they would overlap


def test_the_tyres_named_sizes():
    assert PRESET_TYRES["rcx"].diameter_mm / 2 == 40.8  # within its range
    lo, hi = PRESET_TYRES["rcx"].fit_mm
    assert lo <= 40.8 <= hi
    # the NXT tyre's 28 mm is below the range where the recipe gives its preset: 14.7 % off
    assert PRESET_TYRES["nxt"].diameter_mm / 2 < PRESET_TYRES["nxt"].fit_mm[0]
    assert misfit_at(28.0, NXT_STD_TIRE_K_F) == pytest.approx(0.147, abs=0.001)


def test_fit_range_says_none_when_nothing_fits():
    assert lqr.fit_range(at, (-10.0, -10.0, -10.0, -10.0)) is None


# ---- the balance loop as the robot runs it (lint rule L034) --------------------------------

PROFILE_K_F = (-0.870303, -31.9978, -1.1566, -1.673238)  # the shipped strategies' own gains
K_I = -0.44721


def growth(k_f, radius_m: float = 0.040, delay_s: float = 0.003) -> float:
    return lqr.balance_loop_growth(at(radius_m), k_f, K_I, 0.8, period_s=0.004, delay_s=delay_s)


def test_the_presets_and_the_shipped_gains_keep_the_robot_up_with_the_nxt_delay():
    assert growth(PROFILE_K_F) < 0.997
    assert growth(RCX_MOTORCYCLE_TIRE_K_F) < 0.997
    assert growth(NXT_STD_TIRE_K_F, radius_m=0.032) < 0.997  # on the tyre it was made for


@pytest.mark.parametrize(("edit", "k_f", "expected"), [
    ("pitch gain's sign lost", (-0.870303, 31.9978, -1.1566, -1.673238), 1.0771),
    ("pitch-rate gain 0", (-0.870303, -31.9978, -1.1566, 0.0), 1.0347),
    ("wheel-rate gain halved", (-0.870303, -31.9978, -0.5783, -1.673238), 1.0011),
])
def test_gains_that_fall_in_the_dry_run_make_the_loop_grow(edit, k_f, expected):
    """The figures of docs/rules/L034.md; the dry runs of those edits fall (tests/dsl/test_lint.py,
    the campaign's mutants)."""
    assert growth(k_f) == pytest.approx(expected, abs=5e-5), edit


def test_less_delay_leaves_more_margin():
    """`nxt` on the 40 mm wheel (lint rule L019's case) stands with the NXT's 3 ms, and with 4 ms
    it grows: the delay is in the model, and it costs margin."""
    assert growth(NXT_STD_TIRE_K_F, delay_s=0.003) < 1.0 < growth(NXT_STD_TIRE_K_F, delay_s=0.004)


def _balancer_on_the_linear_plant(k_f, steps: int, psi0: float, delay_s: float = 0.003):
    """The runtime's own Balancer closing the loop on the linear pitch model, the command applied
    ``delay_s`` late: |psi| and the PWM after each period."""
    from aekrunner.runtime.balancer import Balancer, BalancerParams

    params = BalancerParams(k_f=k_f, k_i=K_I, a_d=0.8)
    bal = Balancer(params)
    period = params.exec_period_s
    a, b = lqr.pitch_model(NOMINAL)
    both = b.sum(axis=1, keepdims=True)
    ad, b_all = lqr._hold(a, both, period)
    _, b_now = lqr._hold(a, both, period - delay_s)
    volts = 0.02  # the battery term: 1 PWM count is 0.2 mV, so small pitches give many counts
    battery_mv = (volts + params.battery_offset) / params.battery_gain
    x, last, out = np.array([0.0, psi0, 0.0, 0.0]), 0.0, []
    for _ in range(steps):
        enc = math.degrees(x[0] - x[1])  # the encoders turn with the wheel against the body
        pwm, _ = bal.step(0.0, 0.0, math.degrees(x[3]), 0.0, enc, enc, battery_mv)
        u = pwm / 100.0 * volts
        x = ad @ x + b_now[:, 0] * u + (b_all - b_now)[:, 0] * last
        last = u
        out.append((abs(float(x[1])), pwm))
    return out


def test_the_balancer_itself_grows_as_the_model_says():
    """The model's loop against runtime/balancer.py's step, run on the same linear plant: the
    sign-lost gains grow at the model's rate (within the PWM's truncation to whole counts, which
    takes about 1 % off), and the shipped gains settle."""
    k_f = (-0.870303, 31.9978, -1.1566, -1.673238)
    run = _balancer_on_the_linear_plant(k_f, 60, 1e-4)
    window = [(k, p) for k, (p, pwm) in enumerate(run) if 40 <= abs(pwm) <= 95]
    (k0, p0), (k1, p1) = window[0], window[-1]
    measured = (p1 / p0) ** (1.0 / (k1 - k0))
    assert measured == pytest.approx(growth(k_f), rel=0.02)
    settled = _balancer_on_the_linear_plant(PROFILE_K_F, 1000, 1e-4)
    assert settled[-1][0] < 1e-5 and max(p for p, _ in settled) < 2e-4
