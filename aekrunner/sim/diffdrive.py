"""A simulated two-wheeled robot with a rear caster (today's SPIKE Prime robots): the robot
interface (HAL) for profiles that say `drive direct`.

Why a model of its own: such a robot does not balance, so the pendulum's 4 ms RK4 plant is not
needed, and a lap runs several hundred times faster than real time. Each physics step (up to
4 ms) takes, in order:

1. each motor's response to its voltage, exactly over the step: first order, the no-load speed
   times the drive (a dead band of static friction taken off), with the motor's free time
   constant; a wheel whose gear play is being crossed gets no torque;
2. the ground's impulses on the two wheels that make each tyre roll without slip on the body
   (a 2 x 2 solve with the robot's mass and yaw inertia), each clipped to the tyre's grip, so a
   hard start or a skid spins a wheel; the caster's rolling resistance and the slope's pull;
3. the lateral impulse that stops sideways sliding, clipped to the grip of both tyres;
4. the pose, and the planar pymunk world (walls, partitions) and the field's edge as for the
   pendulum. Terrain is flat here except for its grade and the step events (docs/sim.md §13).

Sensors reuse `sensors.Sensors`: the light sensor reads the colour sensor's reflection, gyro_raw
is the yaw rate (the hub's IMU) in deg/s plus the offset. `color_rgb` reads the colour sensor's
raw red, green and blue counts from the map's three channel rasters (1024 on reflectance 1).
All randomness comes from one generator seeded by the run's seed, drawn in the same order as the
pendulum robot's.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from . import disturb
from .diffparams import DiffDriveParams, G
from .maps import CourseMap
from .raster import floor_raster, floor_rgb_raster
from .real import PLANTS, Imperfections
from .robot import STEEP_RAD, WALL_KINDS, Event, TerrainIndex
from .seesaw import SeesawBoard
from .sensors import LightModel, Sensors
from .spot import spot_table
from .world import World

MAX_STEP_MS = 4
DEG = 180.0 / math.pi
NXT_CONTRAST = 400.0  # the disturbance profiles' light figures are in NXT raw counts of this contrast
RGB_FULL = 1024.0     # the colour sensor's raw count of each channel on reflectance 1 (a perfect white)


RGB_NOISE_BLOCK = 1024  # colour reads whose noise is drawn at once


def _count(raw: float) -> float:
    """A colour channel as the sensor reports it: whole counts, 0 .. 1024."""
    if raw <= 0.0:
        return 0.0
    if raw >= RGB_FULL:
        return RGB_FULL
    return float(round(raw))


def _drive(d: float, band: float, stretch: float) -> float:
    """A drive `d` (share of the nominal voltage) less the dead band, stretched back to 0..1."""
    if d > band:
        return (d - band) * stretch
    if d < -band:
        return (d + band) * stretch
    return 0.0


def _motor(w: float, target: float, gap: float, play: float, free_step: float, decay: float,
           quiet: float) -> tuple[float, float]:
    """One motor over a step, before the ground acts: (wheel speed, gear gap). The speed moves
    toward `target` by the exact first-order response (`decay` = exp(-dt / tau)); while the
    torque's sign has just changed, the motor first crosses the play (2 x `play`) at its free
    speed (`free_step` rad a step) and the wheel gets no torque. A torque within `quiet` of
    zero (in rad/s of speed error) leaves the gap where it is."""
    if play:
        push = target - w  # the motor's torque, in units of stall torque / no-load speed
        side = play if push > quiet else (-play if push < -quiet else gap)
        if gap != side:
            if side - gap > free_step:
                return w, gap + free_step
            if gap - side > free_step:
                return w, gap - free_step
            return w, side
    return target + (w - target) * decay, gap


class DiffDriveRobot:
    """A differential-drive robot on ``cmap``'s ``side`` course, seeded by ``seed``."""

    def __init__(self, cmap: CourseMap, side: str, *, seed: int = 1,
                 disturbance: str | disturb.DisturbanceProfile = "none",
                 params: DiffDriveParams | None = None, layout: int | str | None = None,
                 start: tuple[float, float, float] | None = None, realtime: float | None = None,
                 real: str | Imperfections = "real", colour: bool = False) -> None:
        self.map = cmap
        self.side = side
        self.rng = np.random.default_rng(seed)
        self.real = PLANTS[real] if isinstance(real, str) else real
        layouts = len(cmap.partitions.layouts) if cmap.partitions is not None else 0
        self.faults = disturb.draw(disturbance, self.rng, layouts=layouts if side == "in" else 0)
        if layout is None:
            layout = self.faults.layout
        self.layout = cmap.partitions.layout(layout).name if cmap.partitions is not None else None
        p = params or DiffDriveParams.spike()
        if self.real.is_ideal:  # the ideal robot: no gear play, no static friction
            p = dataclasses.replace(p, slack_deg=0.0, dead_band=0.0)
        self.params = p
        ls, rs = self.faults.wheel_radius_scale
        self._r = (p.wheel_radius * ls, p.wheel_radius * rs)
        self._hb = p.tread * self.faults.tread_scale / 2.0
        self._m = p.mass
        self._inertia = p.yaw_inertia
        self._j = p.wheel_inertia
        self._w0 = p.no_load_rad_s
        self._tau = p.free_time_constant
        self._decay: dict[int, float] = {}  # per step length in ms: exp(-dt / tau)
        self._slack_rad = math.radians(p.slack_deg)
        self._grip_n = p.grip * p.wheel_load  # the most one tyre's contact can push [N]
        self._roll_per_s = p.caster_rolling * G * p.caster_share  # the caster's deceleration
        self._quiet = 1e-3 * self._w0
        self._per_pwm_mv = 1.0 / (100.0 * 1000.0 * p.nominal_v)
        self._stretch = 1.0 / (1.0 - p.dead_band)
        q = self._hb * self._hb / self._inertia
        al = self._r[0] ** 2 / self._j + 1.0 / p.mass + q
        ar = self._r[1] ** 2 / self._j + 1.0 / p.mass + q
        b = 1.0 / p.mass - q
        self._solve = (al, ar, b, al * ar - b * b, self._j)  # the tyres' 2 x 2 system, fixed
        course = cmap.line_of(side)
        x, y, h = start if start is not None else (course.start.x_mm, course.start.y_mm,
                                                   course.start.heading_deg)
        self._x, self._y, self._phi = x / 1000.0, y / 1000.0, math.radians(h)
        self._vx = self._vy = self._rz = 0.0
        self._u = 0.0  # forward speed [m/s], for the trace
        self.wheel_l = self.wheel_r = 0.0  # wheel speeds [rad/s]
        self._theta_l = self._theta_r = 0.0  # wheel angles [rad]
        self._gap_l = self._gap_r = 0.0  # encoder minus wheel, within the play [rad]
        self._slip = [0.0, 0.0]    # encoder degrees spun on step edges
        self._enc_at = -1
        self._enc = (0.0, 0.0)
        self.push_n = (0.0, 0.0)   # an outside force on the body, world frame [N] (tests)
        self.world = World(footprint=(p.length * 1000.0, p.width * 1000.0))
        for w in cmap.walls(self.layout):
            if w.kind == "edge":
                continue
            self.world.add_segment(w.a, w.b, WALL_KINDS[w.kind], w.name, radius=w.thickness_mm / 2)
        self.world.place(x, y, h)
        self.raster = floor_raster(cmap)
        f = cmap.floor
        self._white, self._contrast = f.white, f.white - f.black
        self.light_model = LightModel(white_raw=p.white_reflect, black_raw=p.black_reflect,
                                      spot_mm=p.light_spot_mm, mount_ahead_mm=p.light_ahead_mm,
                                      battery_drift_per_v=0.0)
        k = p.contrast / NXT_CONTRAST  # the day's light errors, on the reflection's scale
        seen = dataclasses.replace(self.faults, light_offset=self.faults.light_offset * k,
                                   light_noise=self.faults.light_noise * k,
                                   flicker_amplitude=self.faults.flicker_amplitude * k)
        self.sensors = Sensors(seen, self.rng, self.light_model, gyro_offset=p.gyro_offset,
                               sonar_max_mm=p.sonar_max_mm, sonar_beam_deg=p.sonar_beam_deg)
        self._spot = spot_table(self.raster, p.light_spot_mm).sample
        self._rgb_spots: tuple | None = None   # the channels' spot tables, on the first color_rgb
        self._rgb_noise: list[float] = []  # the colour reads' noise, drawn ahead
        self._rgb_next = 0
        if colour:  # a strategy that reads the colour sensor: the tables now, not in the run
            self._rgb_spots = self._colour_tables()
        # the day's light errors on the RGB counts' scale: an NXT count is this many of them
        self._rgb_k = RGB_FULL * self._contrast / NXT_CONTRAST
        self._battery = self.sensors.battery_mv
        # the IMU's own noise and the day's, independent (none on the ideal robot)
        own = 0.0 if self.real.is_ideal else p.imu_noise_dps
        self._imu_noise = math.hypot(own, p.imu_residual * self.faults.gyro_noise)
        self._field = (cmap.field.width_mm, cmap.field.height_mm)
        self.terrain = TerrainIndex(cmap)
        rim_mm = p.wheel_radius * 1000.0
        self._rim = [(d, math.sqrt(rim_mm * rim_mm - d * d) - rim_mm)
                     for d in (rim_mm * k / 6 for k in range(-6, 7))]
        self._tilts = {ob.name: SeesawBoard(ob.length_mm, ob.tip_deg, ob.pivot_height_mm).angle_deg
                       for ob in cmap.obstacles if ob.kind == "seesaw"}
        self._grade = 0.0
        self._on_edge = False
        self._pwm = (0, 0)
        self._t_ms = 0
        self._phys_ms = 0
        self._pending = 0
        self.step_sizes: dict[int, int] = {}
        self.physics_wall_s = 0.0
        self.realtime = realtime
        self._wall0 = time.perf_counter()
        self.events: list[Event] = []
        self.contact: str | None = None
        self.left_field = False
        self.diverged = False

    # ---- the robot interface ----------------------------------------------
    def time_ms(self) -> int:
        return self._t_ms

    def encoders(self) -> tuple[float, float]:
        """Whole degrees, 360 a turn, of each motor's shaft: the wheel plus the gear play."""
        if self._pending:
            self._sync()
        if self._enc_at != self._phys_ms:  # balance and localization read them at one instant
            slip = self._slip
            self._enc = (float(math.floor((self._theta_l + self._gap_l) * DEG + slip[0])),
                         float(math.floor((self._theta_r + self._gap_r) * DEG + slip[1])))
            self._enc_at = self._phys_ms
        return self._enc

    def gyro_raw(self) -> float:
        """The hub IMU's yaw rate: offset + deg/s counter-clockwise, in the gyro's steps of
        0.07 deg/s, with its own noise and what the start-up calibration leaves of the day's
        offset error and drift (docs/sim.md, section 13)."""
        if self._pending:
            self._sync()
        p, f = self.params, self.faults
        t = self._t_ms / 1000
        rate = math.degrees(self._rz) + p.imu_residual * (f.gyro_offset_error + f.gyro_drift_per_s * t)
        if self._imu_noise:
            rate += self._imu_noise * self.sensors.normal()
        return p.gyro_offset + round(rate / p.imu_lsb_dps) * p.imu_lsb_dps

    def battery_mv(self) -> float:
        return self._battery(self._t_ms / 1000)

    def light_raw(self) -> float:
        """The colour sensor's reflection in whole percent (94 white .. 6 black)."""
        if self._pending:
            self._sync()
        c, s = math.cos(self._phi), math.sin(self._phi)
        ahead = self.params.light_ahead_mm
        refl = self._spot(self._x * 1000.0 + ahead * c, self._y * 1000.0 + ahead * s)
        t = self._t_ms / 1000
        return self.sensors.light((self._white - refl) / self._contrast, t, self._battery(t))

    def color_rgb(self) -> tuple[float, float, float]:
        """The colour sensor's raw (red, green, blue) counts: each channel's reflectance over the
        spot times 1024 (reflectance 1 reads 1024), with the day's light errors (gain, offset,
        flicker and noise, on the reflection's scale: NXT counts times 1024 x contrast / 400),
        rounded to whole counts and clipped to 0 .. 1024. Its noise comes from the run's
        generator, three normals a call, drawn ahead in blocks (one numpy call per 1024 reads)."""
        if self._pending:
            self._sync()
        if self._rgb_spots is None:
            self._rgb_spots = self._colour_tables()
        red, green, blue = self._rgb_spots
        c, s = math.cos(self._phi), math.sin(self._phi)
        ahead = self.params.light_ahead_mm
        x, y = self._x * 1000.0 + ahead * c, self._y * 1000.0 + ahead * s
        f, k = self.faults, self._rgb_k
        shift = f.light_offset * k
        if f.flicker_amplitude:
            t = self._t_ms / 1000
            shift += f.flicker_amplitude * k * math.sin(2 * math.pi * f.flicker_hz * t + f.flicker_phase)
        gain = RGB_FULL * f.light_gain
        r = gain * red(x, y) + shift
        g = gain * green(x, y) + shift
        b = gain * blue(x, y) + shift
        if f.light_noise:
            i = self._rgb_next
            ahead_noise = self._rgb_noise
            if i + 3 > len(ahead_noise):
                ahead_noise = self._rgb_noise = self.rng.standard_normal(3 * RGB_NOISE_BLOCK).tolist()
                i = 0
            sd = f.light_noise * k
            r += ahead_noise[i] * sd
            g += ahead_noise[i + 1] * sd
            b += ahead_noise[i + 2] * sd
            self._rgb_next = i + 3
        return _count(r), _count(g), _count(b)

    def _colour_tables(self) -> tuple:
        spot = self.params.light_spot_mm
        return tuple(spot_table(r, spot).sample for r in floor_rgb_raster(self.map))

    def sonar_mm(self) -> float:
        if self._pending:
            self._sync()
        p = self.params
        c, s = math.cos(self._phi), math.sin(self._phi)
        start = (self._x * 1000.0 + p.sonar_ahead_mm * c, self._y * 1000.0 + p.sonar_ahead_mm * s)
        d = self.sensors.sonar(self.world.sonar(start, math.degrees(self._phi), p.sonar_max_mm,
                                                p.sonar_beam_deg) + 0.0)
        return d if d >= 50.0 else 50.0  # the SPIKE sensor's nearest reading

    def set_pwm(self, left: int, right: int) -> None:
        if self._pending:
            self._sync()
        self._pwm = (left, right)

    def advance(self, dt_ms: int) -> None:
        """The clock moves now; the physics catches up lazily, in steps of up to 4 ms."""
        self._t_ms += dt_ms
        self._pending += dt_ms
        if self._pending >= MAX_STEP_MS:
            self._sync()
        if self.realtime:
            lag = self._t_ms / 1000 / self.realtime - (time.perf_counter() - self._wall0)
            if lag > 0:
                time.sleep(lag)

    def _sync(self) -> None:
        t0 = time.perf_counter()
        sizes = self.step_sizes
        while self._pending > 0:
            dt_ms = self._pending if self._pending < MAX_STEP_MS else MAX_STEP_MS
            sizes[dt_ms] = sizes.get(dt_ms, 0) + 1
            self._step(dt_ms)
            self._phys_ms += dt_ms
            self._pending -= dt_ms
        self.physics_wall_s += time.perf_counter() - t0

    # ---- physics ------------------------------------------------------------
    def drive(self, pwm: float, battery_mv: float) -> float:
        """The motor's drive: its steady speed as a share of the no-load speed at 7.2 V. The
        PWM's share of the battery voltage, less the dead band, stretched so that full drive at
        the nominal voltage is 1."""
        return _drive(pwm * battery_mv * self._per_pwm_mv, self.params.dead_band, self._stretch)

    def _step(self, dt_ms: int) -> None:
        dt = dt_ms / 1000.0
        decay = self._decay.get(dt_ms)
        if decay is None:
            decay = self._decay[dt_ms] = math.exp(-dt / self._tau)
        k = self._battery(self._phys_ms / 1000) * self._per_pwm_mv
        band, stretch, w0 = self.params.dead_band, self._stretch, self._w0
        # 1. the motors
        wl, gl = _motor(self.wheel_l, w0 * _drive(self._pwm[0] * k, band, stretch), self._gap_l,
                        self._slack_rad, w0 * dt, decay, self._quiet)
        wr, gr = _motor(self.wheel_r, w0 * _drive(self._pwm[1] * k, band, stretch), self._gap_r,
                        self._slack_rad, w0 * dt, decay, self._quiet)
        self._gap_l, self._gap_r = gl, gr
        phi = self._phi
        c, s = math.cos(phi), math.sin(phi)
        m = self._m
        vx, vy = self._vx, self._vy
        u = vx * c + vy * s
        v = vy * c - vx * s
        fx, fy = self.push_n
        grade = self._grade
        if fx or fy or grade:
            fu = fx * c + fy * s - m * G * grade / math.sqrt(1.0 + grade * grade)
            u += fu / m * dt
            v += (fy * c - fx * s) / m * dt
        roll = self._roll_per_s * dt  # the caster's rolling resistance, never reversing
        u = u - roll if u > roll else (u + roll if u < -roll else 0.0)
        # 2. the tyres: impulses P that make each contact roll with its wheel, within grip
        hb = self._hb
        rz = self._rz
        rl, rr = self._r
        al, ar, b, det, j = self._solve
        el = rl * wl - (u - rz * hb)
        er = rr * wr - (u + rz * hb)
        pl = (ar * el - b * er) / det
        pr = (al * er - b * el) / det
        lim = self._grip_n * dt
        if pl > lim or pl < -lim:
            pl = lim if pl > 0.0 else -lim
            pr = (er - b * pl) / ar
            if pr > lim or pr < -lim:
                pr = lim if pr > 0.0 else -lim
        elif pr > lim or pr < -lim:
            pr = lim if pr > 0.0 else -lim
            pl = (el - b * pr) / al
            if pl > lim or pl < -lim:
                pl = lim if pl > 0.0 else -lim
        wl -= rl * pl / j
        wr -= rr * pr / j
        u += (pl + pr) / m
        rz += hb * (pr - pl) / self._inertia
        # 3. across: the tyres hold the body up to the grip of both
        lat = 2.0 * lim / m
        v = v - lat if v > lat else (v + lat if v < -lat else 0.0)
        # 4. the pose
        self.wheel_l, self.wheel_r = wl, wr
        self._theta_l += wl * dt
        self._theta_r += wr * dt
        self._u = u
        self._rz = rz
        self._vx = vx = u * c - v * s
        self._vy = vy = u * s + v * c
        self._x += vx * dt
        self._y += vy * dt
        self._phi = phi + rz * dt
        self._after_move(dt)

    def _after_move(self, dt: float) -> None:
        """Terrain under the axle, walls and the field's edge, for the pose just reached."""
        x, y = self._x * 1000.0, self._y * 1000.0
        h = math.degrees(self._phi)
        if not (math.isfinite(x) and math.isfinite(y)):
            self.diverged = True
            return
        if self.terrain.near(x, y):
            _, path, _, floor = self.terrain.contact(x, y, math.cos(self._phi), math.sin(self._phi),
                                                     self._rim, self._tilts)
            self._grade = floor
            slope = math.atan(path)
            if abs(slope) > STEEP_RAD and not self._on_edge:
                self._on_edge = True
                self.events.append(Event(self._phys_ms, "step_up" if slope > 0 else "step_down",
                                         {"x": round(x, 1), "y": round(y, 1)}))
                slip = self.faults.slip_on_step_deg
                if slip:
                    way = 1.0 if self._u >= 0 else -1.0
                    self._slip[0] += way * slip * float(self.rng.uniform(0.5, 1.5))
                    self._slip[1] += way * slip * float(self.rng.uniform(0.5, 1.5))
            elif abs(slope) < STEEP_RAD / 2:
                self._on_edge = False
        else:
            self._grade = 0.0
        if self.world.follow(x, y, h, dt):
            if self.contact is None:
                last = self.world.contacts[-1] if self.world.contacts else None
                self.contact = f"{last.kind} {last.name}" if last else "an obstacle"
                self.events.append(Event(self._phys_ms, "contact", {"with": self.contact}))
            bx, by, _ = self.world.pose()
            self._x, self._y = bx / 1000.0, by / 1000.0
            self._vx = self._vy = 0.0
            x, y = bx, by
        fw, fh = self._field
        if not (0 <= x <= fw and 0 <= y <= fh):
            self.left_field = True

    # ---- what the run reports -------------------------------------------------
    @property
    def x_mm(self) -> float:
        return self._x * 1000.0

    @property
    def y_mm(self) -> float:
        return self._y * 1000.0

    @property
    def heading_deg(self) -> float:
        return math.degrees(self._phi)

    @property
    def yaw_rate_rad_s(self) -> float:
        return self._rz

    @property
    def lateral_mm_s(self) -> float:
        """Sideways speed of the axle's centre (positive to the left)."""
        return (self._vy * math.cos(self._phi) - self._vx * math.sin(self._phi)) * 1000.0

    def truth(self) -> tuple[float, float, float, float, float]:
        """(x mm, y mm, heading deg, pitch deg (always 0), forward speed mm/s)."""
        if self._pending:
            self._sync()
        return self._x * 1000.0, self._y * 1000.0, math.degrees(self._phi), 0.0, self._u * 1000.0

    def monitor(self, state) -> tuple[str, str, dict] | None:
        """The run's verdict when the robot left the field, hit something, or blew up."""
        if not (self.diverged or self.left_field or self.contact is not None):
            return None
        t = self._t_ms / 1000
        x, y = self._x * 1000.0, self._y * 1000.0
        where = {"x": round(x, 1), "y": round(y, 1)}
        if self.diverged:
            return "error", f"the simulation diverged at {t:.2f} s", where
        if self.left_field:
            return "fell", f"drove off the field at {t:.2f} s, x {x:.0f} mm, y {y:.0f} mm", where
        return "collided", f"hit {self.contact} at {t:.2f} s", where

    def in_garage(self) -> bool:
        g = self.map.line_of(self.side).garage
        if g is None:
            return False
        (x0, y0), (x1, y1) = g.min, g.max
        return x0 <= self._x * 1000.0 <= x1 and y0 <= self._y * 1000.0 <= y1
