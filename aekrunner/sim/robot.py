"""The simulated NXTway-GS on a course map: it implements the runtime's robot interface (HAL).

Physics runs lazily, in 4 ms steps on the flat floor and 2 ms steps near terrain, and integrates:
the terrain under the wheels (slope, stairs, the seesaw board), the NXTway-GS plant driven by the
PWM it was given, and the planar pymunk world that stops the robot at partitions and walls.
Sensors read the true state through the run's disturbances. All randomness comes from one
generator seeded by the run's seed.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from . import disturb
from .dynamics import Plant
from .heights import EDGES, GRADE, HEIGHT
from .maps import CourseMap, Seesaw, Slope, Stairs
from .params import PlantParams
from .raster import floor_raster
from .real import PLANTS, Boot, Imperfections
from .seesaw import SeesawBoard
from .sensors import LightModel, Sensors
from .spot import spot_table
from .world import GATE, PARTITION, WALL, World

STEP_S = 0.004
MAX_STEP_MS = 4
SPIN_S = 0.04  # a wheel spinning on a step edge runs ahead of the ground over about this long
STEEP_RAD = math.radians(15)  # steeper than any ramp: the wheel is rolling over a step's edge
WALL_KINDS = {"partition": PARTITION, "gate": GATE, "garage": WALL, "edge": WALL}


class TerrainIndex:
    """The map's terrain obstacles with their frames, height, grade and corner functions
    precomputed, and a bounding box to skip each fast."""

    def __init__(self, cmap: CourseMap) -> None:
        # per obstacle: its bounding box, frame origin and axis, bare height, grade and corner
        # functions, half width, name
        self.items = []
        for ob in cmap.obstacles:
            height = HEIGHT.get(ob.kind)
            if height is None or not isinstance(ob, (Slope, Seesaw, Stairs)):  # a mystery circle is flat
                continue
            (ox, oy), *_ = ob.box()
            h = math.radians(ob.heading_deg)
            xs, ys = zip(*ob.footprint())
            self.items.append((min(xs) - 1, max(xs) + 1, min(ys) - 1, max(ys) + 1, ox, oy,
                               math.cos(h), math.sin(h), height(ob), GRADE[ob.kind](ob),
                               EDGES[ob.kind](ob), ob.width_mm / 2, ob.name))
        reach = 60.0  # a wheel's radius and then some: nearer than this, the wheel may touch it
        self.boxes = [(x0 - reach, x1 + reach, y0 - reach, y1 + reach) for x0, x1, y0, y1, *_ in self.items]

    def near(self, x: float, y: float) -> bool:
        for x0, x1, y0, y1 in self.boxes:
            if x0 <= x <= x1 and y0 <= y <= y1:
                return True
        return False

    def contact(self, x: float, y: float, c: float, s: float, rim: list[tuple[float, float]],
                tilts: dict[str, float]) -> tuple[float, float, float, float]:
        """Where a wheel at (x, y) heading (c, s) rests: (height of its centre over its flat-floor
        height [mm], grade dz/dx of that centre's path, the path's curvature [1/mm], grade of the
        face under the axle).

        `rim` is the wheel's underside, (d, lift) along the heading at radius rho: the centre
        rests at the highest of (surface at d) + lift. Every face is plane, so it is found from
        the rim's points and then taken where it is tangent to the rim; every corner within reach
        (an obstacle's steps, ramp ends, board ends and sides) is taken where it is, so an edge
        gives the exact arc of radius rho about it. On a face the path's grade is the face's; on
        a corner d ahead it is d / sqrt(rho^2 - d^2), and the path curves down at 1/rho."""
        d0, d1 = rim[0][0], rim[-1][0]
        rho = d1
        xa, xb = sorted((x + d0 * c, x + d1 * c))
        ya, yb = sorted((y + d0 * s, y + d1 * s))
        near = []
        for x0, x1, y0, y1, ox, oy, oc, os_, height, grade, edges, half, name in self.items:
            if xb >= x0 and xa <= x1 and yb >= y0 and ya <= y1:
                dx, dy = x - ox, y - oy
                near.append((dx * oc + dy * os_, dy * oc - dx * os_, c * oc + s * os_,
                             s * oc - c * os_, x0, x1, y0, y1, height, grade, edges, half,
                             tilts.get(name)))
        if not near:  # nothing within reach: the flat floor
            return 0.0, 0.0, 0.0, 0.0
        best = -1e9
        at = 0.0  # the corner's d, if the wheel rests on a corner
        on_corner = False
        floor = 0.0  # the grade under the axle
        slant = 0.0  # the grade of the face the wheel rests on
        tilted: list[tuple[int, float]] = []  # the tilted faces the rim reaches: (obstacle, grade)
        for d, lift in rim:  # _surface, inlined: this is most of the work
            h = 0.0
            g = 0.0
            px, py = x + d * c, y + d * s
            for i, (u0, v0, du, dv, x0, x1, y0, y1, height, grade, _, _, tilt) in enumerate(near):
                if x0 <= px <= x1 and y0 <= py <= y1:
                    found = height(u0 + d * du, v0 + d * dv, tilt)
                    if found is not None:
                        h = found
                        g = grade(u0 + d * du, tilt) * du
                        if g != 0.0 and (i, g) not in tilted:
                            tilted.append((i, g))
                        break
            if d == 0.0:
                floor = g
            if h + lift > best:
                best = h + lift
                slant = g
        for j, g in tilted:  # a tilted face holds the rim where it is the rim's tangent
            d = rho * g / math.sqrt(1.0 + g * g)
            h, i, on = self._surface(near, x + d * c, y + d * s, d)
            lifted = h + math.sqrt(rho * rho - d * d) - rho
            if i == j and on == g and lifted > best:
                best = lifted
                slant = g
        for u0, v0, du, dv, _, _, _, _, _, _, edges, half, tilt in near:
            crossings = []  # where the wheel's section crosses a corner: along the axis, the sides
            if not -1e-9 < du < 1e-9:
                for ue in edges(tilt):
                    crossings.append((ue - u0) / du)
            if not -1e-9 < dv < 1e-9:
                crossings.append((-half - v0) / dv)
                crossings.append((half - v0) / dv)
            for d in crossings:
                if d0 < d < d1:  # the corner's height: the higher side's
                    h = max(self._surface(near, x + (d - 1e-6) * c, y + (d - 1e-6) * s, d - 1e-6)[0],
                            self._surface(near, x + (d + 1e-6) * c, y + (d + 1e-6) * s, d + 1e-6)[0])
                    lifted = h + math.sqrt(rho * rho - d * d) - rho
                    if lifted > best:
                        best = lifted
                        on_corner = True
                        at = d
        if on_corner:
            return best, at / math.sqrt(rho * rho - at * at), -1.0 / rho, floor
        return best, slant, 0.0, floor

    @staticmethod
    def _surface(near: list, px: float, py: float, d: float) -> tuple[float, int, float]:
        """(height, index in `near` of the obstacle there or -1, grade along the heading) of the
        surface at (px, py), d along the heading."""
        for i, (u0, v0, du, dv, x0, x1, y0, y1, height, grade, _, _, tilt) in enumerate(near):
            if x0 <= px <= x1 and y0 <= py <= y1:
                found = height(u0 + d * du, v0 + d * dv, tilt)
                if found is not None:
                    return found, i, grade(u0 + d * du, tilt) * du
        return 0.0, -1, 0.0


@dataclasses.dataclass
class Event:
    t_ms: int
    kind: str
    data: dict


class SimRobot:
    """A balancing robot on ``cmap``'s ``side`` course, seeded by ``seed``."""

    def __init__(self, cmap: CourseMap, side: str, *, seed: int = 1,
                 disturbance: str | disturb.DisturbanceProfile = "none", plant: PlantParams | None = None,
                 light: LightModel | None = None, layout: int | str | None = None,
                 start: tuple[float, float, float] | None = None, realtime: float | None = None,
                 gyro_offset: float = 600.0, real: str | Imperfections = "ideal",
                 pitch_deg: float = 0.0) -> None:
        self.map = cmap
        self.side = side
        self.rng = np.random.default_rng(seed)
        self.real = PLANTS[real] if isinstance(real, str) else real
        self.boot = Boot.draw(self.real, seed)
        self._ideal = self.real.is_ideal
        layouts = len(cmap.partitions.layouts) if cmap.partitions is not None else 0
        self.faults = disturb.draw(disturbance, self.rng, layouts=layouts if side == "in" else 0)
        if layout is None:
            layout = self.faults.layout
        self.layout = cmap.partitions.layout(layout).name if cmap.partitions is not None else None
        nominal = plant or PlantParams.nxt()
        ls, rs = self.faults.wheel_radius_scale
        mean = (ls + rs) / 2
        # the true robot: wheels and tread off by the drawn errors (a bent chassis)
        self.params = dataclasses.replace(nominal, wheel_radius=nominal.wheel_radius * mean,
                                          tread=nominal.tread * self.faults.tread_scale)
        # the plant rolls both wheels on their mean radius; a wheel larger than the mean covers that
        # ground in fewer turns, so its encoder counts fewer degrees
        self._enc_scale = (mean / ls, mean / rs)
        course = cmap.line_of(side)
        x, y, h = start if start is not None else (course.start.x_mm, course.start.y_mm,
                                                   course.start.heading_deg)
        self.plant = Plant(self.params, x_mm=x, y_mm=y, heading_deg=h, pitch_deg=pitch_deg,
                           substep_s=STEP_S, real=self.real, strength=self.boot.strength)
        self._apply_delay_s = self.boot.apply_delay_ms(self.real) / 1000.0
        # physics states of the last few steps, oldest first, for readings the AVR sampled earlier:
        # (ms, pitch rate, x, y, heading, pitch)
        self._past: list[tuple[float, float, float, float, float, float]] = []
        self._battery_at = -1e9  # when ecrobot last polled the battery, and what it read
        self._battery_read = 0.0
        self.world = World(footprint=(90.0, 170.0))
        for w in cmap.walls(self.layout):
            if w.kind == "edge":  # the field lies open: leaving it is a fall, not a contact
                continue
            self.world.add_segment(w.a, w.b, WALL_KINDS[w.kind], w.name, radius=w.thickness_mm / 2)
        self.world.place(x, y, h)
        self.raster = floor_raster(cmap)
        f = cmap.floor
        self._white, self._black = f.white, f.black
        if light is None and not self._ideal:
            light = LightModel.nxt()
        self.sensors = Sensors(self.faults, self.rng, light, gyro_offset=gyro_offset,
                               mains_scale=self.boot.mains_scale,
                               gyro_range=(self.real.gyro_min_dps, self.real.gyro_max_dps),
                               gyro_noise=self.real.gyro_noise_counts, gyro_walk=self.real.gyro_walk)
        self.light_model = self.sensors.light_model
        self._light_ahead, self._light_spot = self.light_model.mount_ahead_mm, self.light_model.spot_mm
        self._light_pitch = self.light_model.height_mm > 0.0
        self._axle_mm = self.params.wheel_radius * 1000.0
        self._spot = spot_table(self.raster, self._light_spot).sample  # the raster's spot mean, tabulated
        # read every 4 ms: bound once
        self._light, self._gyro = self.sensors.light, self.sensors.gyro
        self._battery = self.sensors.battery_mv
        self._pose = self.plant.pose_mm_deg
        self._contrast = self._white - self._black
        self._field = (cmap.field.width_mm, cmap.field.height_mm)
        self.terrain = TerrainIndex(cmap)
        self.seesaws = {}
        for ob in cmap.obstacles:
            if ob.kind == "seesaw":
                origin, u0, u1, hw = ob.box()
                h = math.radians(ob.heading_deg)
                self.seesaws[ob.name] = (ob, SeesawBoard(ob.length_mm, ob.tip_deg, ob.pivot_height_mm),
                                         (origin, u0, u1, hw, math.cos(h), math.sin(h)))
        self._tilts = {name: board.angle_deg for name, (_, board, _) in self.seesaws.items()}
        self._mass = self.params.body_mass + 2 * self.params.wheel_mass
        # the tyre, squashed by its load, wraps an edge at this distance from the wheel's centre
        r = (self.params.wheel_radius - self.params.tyre_squash) * 1000
        self.rim_radius_mm = r
        self._rim = [(d, math.sqrt(r * r - d * d) - r) for d in (r * k / 6 for k in range(-6, 7))]
        self._ground_set = (0.0, 0.0, 0.0, 0.0)  # what the plant was last told of the ground
        self._board_moving = False
        self._on_edge = False
        self._air = False
        self._enc_at = -1         # the physics time of the cached encoder reading
        self._enc = (0.0, 0.0)
        self._slip = [0.0, 0.0]   # encoder degrees counted beyond the rolled ground, per wheel
        self._spin = [0.0, 0.0]   # of a spin under way: the degrees still to come
        self._pwm = (0, 0)
        self._pwm_new = False  # set_pwm was called since the plant last took a command
        self._t_ms = 0
        self._phys_ms = 0
        self._pending = 0
        self.step_sizes: dict[int, int] = {}  # physics steps taken, by length in ms
        self.physics_wall_s = 0.0  # wall time spent in physics, for the benchmark (never traced)
        self.realtime = realtime
        self._wall0 = time.perf_counter()
        self.events: list[Event] = []
        self.contact: str | None = None
        self.left_field = False

    # ---- the robot interface ----------------------------------------------
    def time_ms(self) -> int:
        return self._t_ms

    def encoders(self) -> tuple[float, float]:
        if self._pending:
            self._sync()
        if self._enc_at != self._phys_ms:  # balance and localization read them at one instant
            left, right = self.plant.encoders_deg()
            self._enc = (float(math.floor(left * self._enc_scale[0] + self._slip[0])),
                         float(math.floor(right * self._enc_scale[1] + self._slip[1])))
            self._enc_at = self._phys_ms
        return self._enc

    def gyro_raw(self) -> float:
        if self._pending:
            self._sync()
        if self._ideal:
            return self._gyro(self.plant.pitch_rate_rad_s, self._t_ms / 1000)
        at = self.boot.sample_time_ms(self.real, self._t_ms)
        return self._gyro(self._sampled(at - self.real.gyro_lag_ms)[0], at / 1000)

    def battery_mv(self) -> float:
        """The battery voltage the program reads: ecrobot's value, refreshed every 10 ms, in
        steps of the AVR's 13.848 mV."""
        if self._ideal:
            return self._battery(self._t_ms / 1000)
        real = self.real
        if self._t_ms - self._battery_at >= real.battery_poll_ms:
            if self._pending:
                self._sync()
            poll = real.battery_poll_ms
            self._battery_at = self._t_ms - (self._t_ms % poll if poll else 0.0)
            lsb = real.battery_lsb_mv
            mv = self._loaded_mv()
            self._battery_read = round(mv / lsb) * lsb if lsb else mv
        return self._battery_read

    def _loaded_mv(self) -> float:
        """The battery's voltage at its terminals now: sagging under the motors' current."""
        real = self.real
        drawn = self.plant.current_a + real.brick_current_a
        return self._battery(self._t_ms / 1000) - 1000.0 * real.battery_resistance_ohm * drawn

    def light_raw(self) -> float:
        t_ms, refl, led = self._under_sensor()
        t = t_ms / 1000
        return self._light((self._white - refl) / self._contrast, t, self._battery(t), led)

    def color_rgb(self) -> tuple[float, float, float]:
        """The NXT light sensor has no colour: its grey level in all three, 1024 times the
        floor's reflectance under the spot (the light reading's spot and sampling time, no
        noise and no random draws)."""
        v = 1024.0 * self._under_sensor()[1]
        return v, v, v

    def _under_sensor(self) -> tuple[float, float, float]:
        """(the light sensor's sampling time in ms, the floor's reflectance under its spot, its
        LED's share of the light on the floor) now."""
        if self._pending:
            self._sync()
        t_ms = float(self._t_ms)
        if self._ideal:
            x, y, heading = self._pose()
            pitch = 0.0
        else:
            t_ms = self.boot.sample_time_ms(self.real, t_ms)
            _, x, y, heading, pitch = self._sampled(t_ms)
        h = math.radians(heading)
        led = 1.0
        ahead = self._light_ahead
        if self._light_pitch:
            led, ahead = self.light_model.geometry(pitch, self._axle_mm)
        return t_ms, self._spot(x + ahead * math.cos(h), y + ahead * math.sin(h)), led

    def _sampled(self, t_ms: float) -> tuple[float, float, float, float, float]:
        """(pitch rate, x, y, heading, tilt from the floor's normal) at physics time `t_ms` (now or a
        little before), linear between the physics steps around it."""
        past = self._past
        p = self.plant
        x, y, h = p.pose_mm_deg()
        now = (float(self._phys_ms), p.pitch_rate_rad_s, x, y, h, p.pitch_rad + p.floor_rad)
        newer = now
        for i in range(len(past) - 1, -1, -1):
            older = past[i]
            if older[0] <= t_ms:
                span = newer[0] - older[0]
                k = (t_ms - older[0]) / span if span > 0.0 else 1.0
                return (older[1] + k * (newer[1] - older[1]), older[2] + k * (newer[2] - older[2]),
                        older[3] + k * (newer[3] - older[3]), older[4] + k * (newer[4] - older[4]),
                        older[5] + k * (newer[5] - older[5]))
            newer = older
        return newer[1], newer[2], newer[3], newer[4], newer[5]

    def sonar_mm(self) -> float:
        if self._pending:
            self._sync()
        p = self.plant
        h = math.radians(p.heading_deg)
        start = (p.x_mm + 50 * math.cos(h), p.y_mm + 50 * math.sin(h))  # mounted at the front
        return self.sensors.sonar(self.world.sonar(start, p.heading_deg, self.sensors.sonar_max_mm,
                                                   self.sensors.sonar_beam_deg) + 0.0)

    def set_pwm(self, left: int, right: int) -> None:
        if self._pending:
            self._sync()
        self._pwm = (left, right)
        self._pwm_new = True

    def advance(self, dt_ms: int) -> None:
        """The clock moves now; the physics catches up lazily, in steps of up to 4 ms, when the
        robot is next read or commanded, so a quiet 2 ms tick costs nothing."""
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
        near = self.terrain.near
        pose = self.plant.pose_mm_deg
        sizes = self.step_sizes
        while self._pending > 0:
            # 4 ms steps on the flat floor; 2 ms where a wheel meets terrain, whose edges are sharp
            x, y, h = pose()
            fine = near(x, y)
            dt_ms = min(self._pending, 2 if fine else MAX_STEP_MS)
            sizes[dt_ms] = sizes.get(dt_ms, 0) + 1
            self._step(dt_ms / 1000, x, y, h, fine)
            self._phys_ms += dt_ms
            self._pending -= dt_ms
        self.physics_wall_s += time.perf_counter() - t0

    # ---- physics ------------------------------------------------------------
    def ground(self, x: float, y: float, heading_deg: float) -> tuple[float, float, float, float]:
        """The ground under an axle at (x, y) heading `heading_deg`: (wheel-centre height over its
        flat-floor height mm, inclination of the centre's path rad, its curvature 1/mm,
        inclination of the face under the axle rad). A riser becomes the arc the wheel rolls
        over, of the squashed tyre's radius about the edge (`TerrainIndex.contact`)."""
        h = math.radians(heading_deg)
        height, grade, curve, floor = self.terrain.contact(x, y, math.cos(h), math.sin(h),
                                                           self._rim, self._tilts)
        return height, math.atan(grade), curve, math.atan(floor)

    def _step(self, dt: float, x0: float, y0: float, h0: float, near: bool) -> None:
        """One physics step from the pose (x0, y0, h0); `near`: terrain is within a wheel's reach."""
        p = self.plant
        if p.fallen:
            return
        ground = self.ground(x0, y0, h0) if near else (0.0, 0.0, 0.0, 0.0)
        if ground != self._ground_set:  # the plant checks for a collision, a flight, a landing
            height, slope, curve, floor = ground
            p.set_ground(height, slope, curve * 1000.0, floor)
            self._ground_set = ground
        slope = ground[1]
        if abs(slope) > STEEP_RAD and not self._on_edge:  # a wheel meets a step edge
            self._on_edge = True
            self.events.append(Event(self._phys_ms, "step_up" if slope > 0 else "step_down",
                                     {"x": round(x0, 1), "y": round(y0, 1)}))
            slip = self.faults.slip_on_step_deg
            if slip:  # the wheels spin on the edge: the encoders count turns the robot did not roll
                way = 1.0 if p.speed_mm_s >= 0 else -1.0
                self._spin[0] += way * slip * float(self.rng.uniform(0.5, 1.5))
                self._spin[1] += way * slip * float(self.rng.uniform(0.5, 1.5))
        elif abs(slope) < STEEP_RAD / 2:
            self._on_edge = False
        if self._spin[0] or self._spin[1]:  # a spin runs out with time constant SPIN_S
            k = min(1.0, dt / SPIN_S)
            for i in (0, 1):
                part = self._spin[i] if abs(self._spin[i]) < 1e-6 else self._spin[i] * k
                self._slip[i] += part
                self._spin[i] -= part
        if near or self._board_moving:  # far from every board and none moving: nothing to do
            moving = False
            for name, (_, board, frame) in self.seesaws.items():
                (ox, oy), u0, u1, hw, c, s = frame
                u, v = (x0 - ox) * c + (y0 - oy) * s, (y0 - oy) * c - (x0 - ox) * s
                on = u0 <= u <= u1 and abs(v) <= hw
                if not on and abs(board.body.angular_velocity) < 1e-9:  # at rest: nothing to step
                    continue
                board.step(dt, u if on else None, self._mass)
                moving = moving or abs(board.body.angular_velocity) >= 1e-9
                self._tilts[name] = board.angle_deg
                if board.tipped and not board.reported:
                    board.reported = True
                    self.events.append(Event(self._phys_ms, "seesaw_tipped", {"name": name}))
            self._board_moving = moving
        if self._pwm_new:  # a new command (the battery sags slowly)
            if self._ideal:
                p.set_pwm(self._pwm[0], self._pwm[1], self.battery_mv())
            else:  # on its way to the AVR, which drives the motors from the loaded battery
                p.set_pwm(self._pwm[0], self._pwm[1], self._loaded_mv(), p.time_s + self._apply_delay_s)
            self._pwm_new = False
        if not self._ideal:
            past = self._past
            past.append((float(self._phys_ms), p.pitch_rate_rad_s, x0, y0, h0, p.pitch_rad + p.floor_rad))
            if len(past) > 4:
                del past[0]
        p.step(dt)
        px, py, ph = p.pose_mm_deg()
        if p.airborne != self._air:  # off an edge faster than gravity follows, or down again
            self._air = p.airborne
            self.events.append(Event(self._phys_ms, "airborne" if self._air else "landed",
                                     {"x": round(px, 1), "y": round(py, 1)}))
        blocked = self.world.follow(px, py, ph, dt)
        if blocked and self.contact is None:
            last = self.world.contacts[-1] if self.world.contacts else None
            self.contact = f"{last.kind} {last.name}" if last else "an obstacle"
            self.events.append(Event(self._phys_ms, "contact", {"with": self.contact}))
        if blocked:
            bx, by, _ = self.world.pose()
            p.set_pose(bx, by, p.heading_deg)
        w, h = self._field
        if blocked:
            px, py = p.x_mm, p.y_mm
        if not (0 <= px <= w and 0 <= py <= h):
            self.left_field = True

    # ---- what the run reports -------------------------------------------------
    def truth(self) -> tuple[float, float, float, float, float]:
        if self._pending:
            self._sync()
        return self.plant.truth()

    def monitor(self, state) -> tuple[str, str, dict] | None:
        """The run's verdict when the robot fell, left the field, hit something, or blew up."""
        p = self.plant
        if not (p.diverged or p.fallen or self.left_field or self.contact is not None):
            return None  # the common case, every 10 ms: nothing to build
        t = self._t_ms / 1000
        where = {"x": round(p.x_mm, 1), "y": round(p.y_mm, 1)}
        if p.diverged:
            return "error", f"the simulation diverged at {t:.2f} s", where
        if p.fallen:
            return "fell", f"fell at {t:.2f} s, x {p.x_mm:.0f} mm, y {p.y_mm:.0f} mm", where
        if self.left_field:
            return "fell", f"drove off the field at {t:.2f} s, x {p.x_mm:.0f} mm, y {p.y_mm:.0f} mm", where
        if self.contact is not None:
            return "collided", f"hit {self.contact} at {t:.2f} s", where
        return None

    def in_garage(self) -> bool:
        g = self.map.line_of(self.side).garage
        if g is None:
            return False
        (x0, y0), (x1, y1) = g.min, g.max
        return x0 <= self.plant.x_mm <= x1 and y0 <= self.plant.y_mm <= y1
