"""Yamamoto's design of the balancer's gains, re-run: K_F and K_I of `balance_control` for a plant.

The nxtOSEK gains (`balancer.NXT_STD_TIRE_K_F`, `RCX_MOTORCYCLE_TIRE_K_F`, `K_I`) come out of
the controller design in Yorihisa Yamamoto's "NXTway-GS (Self-Balancing Two-Wheeled Robot)
Controller Design" (section 4, and the controller part of the package's parameter script). The
recipe, restated:

1. The pitch subsystem of section 3 linearised at rest: state x = [theta, psi, theta', psi']
   (mean wheel angle, body pitch, and their rates; rad, rad/s), input the two motor voltages
   [v_l, v_r], x' = A x + B v, with the DC motor model folded in (alpha = n Kt / Rm,
   beta = n Kt Kb / Rm + fm, no inductance).
2. A servo state: the integral of theta's error, so the augmented state is [x, int(theta)] and
   A_bar = [[A, 0], [1 0 0 0, 0]], B_bar = [B; 0 0].
3. A continuous-time LQR on the augmented system with Q = diag(1, 6e5, 1, 1, 4e2) and
   R = 1e3 * I2: the large weight is on the pitch, the integral's weight sets how hard the wheels
   hold their position. The gain matrix is K = R^-1 B_bar' X, X the stabilising solution of the
   Riccati equation A_bar' X + X A_bar - X B_bar R^-1 B_bar' X + Q = 0.
4. K_F is the first row's four state gains, K_I its fifth; then K_F's theta' gain is scaled by
   0.85 ("suppress velocity gain because it fluctuates" in the script). Both wheels get the same
   row (the plant is symmetric), so the balancer keeps one.

The signs are the balancer's: `balance_control` computes v = sum((ref - x) * K_F) + K_I * int(err),
i.e. v = -K x at the reference, which is the LQR's law.

The Riccati equation is solved from the stable invariant subspace of the Hamiltonian matrix
(numpy's eigenvectors; for a 5-state system this is accurate to ~1e-12 relative, which the tests
check through the equation's residual), so no scipy is needed.

The plant is read by its shape (`Plant`): `aekrunner.sim.params.PlantParams` has these attributes,
and so may anything else; the runtime does not import the simulator. With the nominal plant
(R = 40 mm) this gives K_F = (-0.8351, -34.19, -1.0995, -2.814) and K_I = -0.44721 (K_I depends
on the weights alone: -sqrt(4e2 / (2 * 1e3))). Where each nxtOSEK preset fits is in
`balancer.PRESET_TYRES`; tests/runtime/test_lqr.py derives those ranges with `fit_range`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

Q_WEIGHTS = (1.0, 6e5, 1.0, 1.0, 4e2)
"""The diagonal of Yamamoto's state weight: theta, psi, theta', psi', int(theta)."""
R_WEIGHT = 1e3
"""Yamamoto's input weight, on each motor voltage."""
VELOCITY_SCALE = 0.85
"""The factor on K_F's theta' gain after the LQR (the script's "suppress velocity gain")."""


class Plant(Protocol):
    """What the design reads of a plant, in SI units (`sim.params.PlantParams` has it all)."""

    @property
    def gravity(self) -> float: ...
    @property
    def wheel_mass(self) -> float: ...
    @property
    def wheel_radius(self) -> float: ...
    @property
    def body_mass(self) -> float: ...
    @property
    def motor_inertia(self) -> float: ...
    @property
    def motor_resistance(self) -> float: ...
    @property
    def back_emf(self) -> float: ...
    @property
    def torque_constant(self) -> float: ...
    @property
    def gear_ratio(self) -> float: ...
    @property
    def friction_motor(self) -> float: ...
    @property
    def friction_floor(self) -> float: ...
    @property
    def L(self) -> float: ...  # axle to centre of mass
    @property
    def Jw(self) -> float: ...  # one wheel's inertia
    @property
    def Jpsi(self) -> float: ...  # the body's pitch inertia


@dataclass(frozen=True, slots=True)
class ServoGains:
    """The balancer's state-feedback and integral gains, as `BalancerParams` takes them."""

    k_f: tuple[float, float, float, float]  # [theta, psi, theta', psi'], V/rad and V s/rad
    k_i: float  # on int(theta error), V/(rad s)


def pitch_model(p: Plant) -> tuple[np.ndarray, np.ndarray]:
    """A (4 x 4) and B (4 x 2, one column per motor voltage) of the linearised pitch subsystem."""
    g, m, r, big_m, ell = p.gravity, p.wheel_mass, p.wheel_radius, p.body_mass, p.L
    n, jm = p.gear_ratio, p.motor_inertia
    alpha = n * p.torque_constant / p.motor_resistance
    beta = n * p.torque_constant * p.back_emf / p.motor_resistance + p.friction_motor
    beta_w = beta + p.friction_floor
    e11 = (2 * m + big_m) * r ** 2 + 2 * p.Jw + 2 * n ** 2 * jm
    e12 = big_m * ell * r - 2 * n ** 2 * jm
    e22 = big_m * ell ** 2 + p.Jpsi + 2 * n ** 2 * jm
    det = e11 * e22 - e12 ** 2
    a = np.zeros((4, 4))
    a[0, 2] = a[1, 3] = 1.0
    a[2, 1] = -g * big_m * ell * e12 / det
    a[3, 1] = g * big_m * ell * e11 / det
    a[2, 2] = -2 * (beta_w * e22 + beta * e12) / det
    a[3, 2] = 2 * (beta_w * e12 + beta * e11) / det
    a[2, 3] = 2 * beta * (e22 + e12) / det
    a[3, 3] = -2 * beta * (e11 + e12) / det
    b = np.zeros((4, 2))
    b[2, :] = alpha * (e22 + e12) / det
    b[3, :] = -alpha * (e11 + e12) / det
    return a, b


def care(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The stabilising solution X of A'X + XA - XBR^-1B'X + Q = 0 (A n x n, B n x m)."""
    n = a.shape[0]
    s = b @ np.linalg.solve(r, b.T)
    hamiltonian = np.block([[a, -s], [-q, -a.T]])
    w, v = np.linalg.eig(hamiltonian)
    stable = np.argsort(w.real)[:n]
    if not np.all(w.real[stable] < 0.0):
        raise ValueError("the Hamiltonian has eigenvalues on the imaginary axis: no stabilising "
                         "solution (is the system stabilisable?)")
    u = v[:, stable]
    x = np.real(np.linalg.solve(u[:n].T, u[n:].T).T)  # U2 U1^-1
    return (x + x.T) / 2.0


def servo_gains(p: Plant, *, q: tuple[float, ...] = Q_WEIGHTS, r: float = R_WEIGHT,
                velocity_scale: float = VELOCITY_SCALE) -> ServoGains:
    """K_F and K_I by Yamamoto's recipe (see the module docstring) for the plant `p`."""
    a, b = pitch_model(p)
    a_bar = np.zeros((5, 5))
    a_bar[:4, :4] = a
    a_bar[4, 0] = 1.0  # int(theta)' = theta
    b_bar = np.vstack([b, np.zeros((1, 2))])
    r_mat = r * np.eye(2)
    x = care(a_bar, b_bar, np.diag(q), r_mat)
    k = np.linalg.solve(r_mat, b_bar.T @ x)[0]
    k_f = (float(k[0]), float(k[1]), float(k[2]) * velocity_scale, float(k[3]))
    return ServoGains(k_f, float(k[4]))


def misfit(k_f: tuple[float, ...], preset: tuple[float, ...]) -> float:
    """The largest relative difference between two K_F, gain by gain (0.1 is 10 %)."""
    return max(abs(x / y - 1.0) for x, y in zip(k_f, preset, strict=True))


def fit_range(plant_at: Callable[[float], Plant], preset: tuple[float, ...], *,
              tolerance: float = 0.10, lo: float = 0.015, hi: float = 0.08,
              step: float = 0.0005) -> tuple[float, float] | None:
    """The wheel radii [m] at which the recipe's K_F is within `tolerance` of `preset`.

    `plant_at(R)` is the plant with wheel radius R. The radii are scanned from `lo` to `hi` in
    `step`s and the two ends of the fitting stretch refined by bisection to 1e-6 m; None when no
    radius fits. (The misfit has one minimum in radius for the nxtOSEK presets, so the radii that
    fit form one interval; a second stretch would be ignored.)
    """
    def err(radius: float) -> float:
        return misfit(servo_gains(plant_at(radius)).k_f, preset)

    grid = [lo + i * step for i in range(int(round((hi - lo) / step)) + 1)]
    fits = [rad for rad in grid if err(rad) <= tolerance]
    if not fits:
        return None

    def edge(inside: float, outside: float) -> float:
        while abs(outside - inside) > 1e-6:
            mid = (inside + outside) / 2.0
            inside, outside = (mid, outside) if err(mid) <= tolerance else (inside, mid)
        return inside

    first, last = fits[0], fits[-1]
    low = edge(first, first - step) if first > lo else first
    high = edge(last, last + step) if last < hi else last
    return low, high


# ---- the balance loop as the robot runs it ------------------------------------------------------

def expm(m: np.ndarray) -> np.ndarray:
    """e^M by scaling and squaring a Taylor series (the small, well-scaled matrices of this
    module: 13 terms after scaling to a norm under 1 are exact to rounding)."""
    norm = float(np.abs(m).sum(axis=1).max())
    squarings = max(0, int(np.ceil(np.log2(norm))) + 1) if norm > 0.0 else 0
    a = m / 2.0 ** squarings
    out = np.eye(len(m))
    term = np.eye(len(m))
    for k in range(1, 14):
        term = term @ a / k
        out = out + term
    for _ in range(squarings):
        out = out @ out
    return out


def _hold(a: np.ndarray, b: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(e^{A t}, the integral of e^{A s} B over 0..t): a constant input held for t seconds."""
    n, m = b.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n] = a
    big[:n, n:] = b
    e = expm(big * t)
    return e[:n, :n], e[:n, n:]


def balance_loop_growth(p: Plant, k_f: tuple[float, float, float, float], k_i: float, a_d: float,
                        *, period_s: float, delay_s: float) -> float:
    """How much the worst disturbance of the balance loop grows in one period, linearised at rest:
    above 1 the robot falls, below it the loop settles.

    Why: a gain that destabilises the balance (a sign lost, a pitch-rate gain dropped) is found
    by solving a small eigenvalue problem, not by a dry run. The loop is the one `balancer.step`
    closes, sampled every `period_s`: the pitch integrated from the gyro, the wheel angle from the
    encoders and that estimate, its rate from the low-passed angle (`a_d`), the integral of its
    error, and the command applied `delay_s` after the sensors were read (held until the next
    one), on the pitch model of `p` with the battery compensation taken as exact. The loop has
    one mode that neither grows nor decays (the pitch estimate's offset, which the controller
    cannot see); it is left out. tests/runtime/test_lqr.py runs `balancer.Balancer` itself on
    the linear plant and finds the same growth."""
    a, b = pitch_model(p)
    both = b.sum(axis=1, keepdims=True)  # the two motors get the same voltage when going straight
    ad, b_all = _hold(a, both, period_s)
    _, b_now = _hold(a, both, period_s - delay_s)  # this command, from the delay to the period's end
    b_late = b_all - b_now  # the previous command, still applied until the delay has passed
    k0, k1, k2, k3 = k_f
    # state: theta, psi, theta', psi' | pitch estimate, low-passed angle, error integral, last command
    def unit(i: int) -> np.ndarray:
        v = np.zeros(8)
        v[i] = 1.0
        return v
    theta = unit(0) - unit(1) + unit(4)  # the encoders measure the wheel against the body
    lpf = (1.0 - a_d) * theta + a_d * unit(5)
    rate = (lpf - unit(5)) / period_s
    u = -k0 * theta - k1 * unit(4) - k2 * rate - k3 * unit(3) + k_i * unit(6)
    m = np.zeros((8, 8))
    m[:4, :4] = ad
    m[:4, :] += b_now @ u[None, :]
    m[:4, 7] += b_late[:, 0]
    m[4] = unit(4) + period_s * unit(3)
    m[5] = lpf
    m[6] = unit(6) - period_s * theta
    m[7] = u
    modes = list(np.linalg.eigvals(m))
    modes.remove(min(modes, key=lambda z: abs(z - 1.0)))  # the offset mode: exactly 1
    return float(max(abs(z) for z in modes))
