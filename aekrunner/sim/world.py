"""The planar pymunk world: static obstacles for sonar ray casts, and the robot's footprint for contacts.

Units are millimetres, so pymunk's pixel-scale defaults are set on purpose:
``collision_slop`` 0.5 mm, one thread. The robot is a dynamic body whose
velocity is set *inside* the step (``velocity_func``) to follow the wheel
dynamics; pymunk resolves contacts, and a blocked robot is reported and
moved back onto the plant's pose, so its wheels spin while it stands still,
as a real robot against a partition does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pymunk

ROBOT, PARTITION, WALL, OBSTACLE, GATE = 1, 2, 3, 4, 5
ROBOT_CATEGORY = 0b1
WORLD_CATEGORY = 0b10
SONAR_FILTER = pymunk.ShapeFilter(mask=pymunk.ShapeFilter.ALL_MASKS() ^ ROBOT_CATEGORY)
KIND_NAMES = {PARTITION: "partition", WALL: "wall", OBSTACLE: "obstacle", GATE: "gate"}

Point = tuple[float, float]


@dataclass
class Contact:
    kind: str
    name: str
    point: Point


@dataclass
class World:
    """Static shapes plus the robot body; ``step`` moves the robot to where its wheels took it."""

    footprint: tuple[float, float] = (90.0, 170.0)  # depth (along heading) x width, mm
    space: pymunk.Space = field(init=False)
    contacts: list[Contact] = field(default_factory=list)

    def __post_init__(self) -> None:
        space = pymunk.Space(threaded=False)
        space.collision_slop = 0.5
        space.iterations = 10
        space.gravity = (0.0, 0.0)
        self.space = space
        depth, width = self.footprint
        self.body = pymunk.Body(0.6, pymunk.moment_for_box(0.6, (depth, width)))
        self.shape = pymunk.Poly.create_box(self.body, (depth, width))
        self.shape.collision_type = ROBOT
        self.shape.filter = pymunk.ShapeFilter(categories=ROBOT_CATEGORY)
        self.shape.friction = 0.0
        self._target = (0.0, 0.0, 0.0)  # where the wheels put the robot: x, y, heading rad
        self._previous = self._target
        self.body.velocity_func = self._velocity
        space.add(self.body, self.shape)
        self._names: dict[pymunk.Shape, str] = {}
        self._near: set[tuple[int, int]] | None = None
        self._boxes: list[tuple[float, float, float, float]] | None = None  # static shapes' boxes
        self._last_dt: float | None = None  # length of the previous step, see `step`
        self.awake = True
        for kind in (PARTITION, WALL, OBSTACLE, GATE):
            space.on_collision(ROBOT, kind, begin=self._begin)

    # ---- building -------------------------------------------------------
    def _add(self, shape: pymunk.Shape, kind: int, name: str) -> None:
        shape.collision_type = kind
        shape.filter = pymunk.ShapeFilter(categories=WORLD_CATEGORY)
        shape.friction = 0.0
        self._names[shape] = name
        self.space.add(shape)
        self._near = self._boxes = None

    GRID_MM = 50.0

    def near(self, x: float, y: float) -> bool:
        """Whether the robot at (x, y) could touch a static shape: only then is contact stepped.
        A grid of 50 mm cells marks everything within the footprint's reach of a shape."""
        if self._near is None:
            reach = math.hypot(*self.footprint) / 2 + 2 * self.GRID_MM
            cells: set[tuple[int, int]] = set()
            g = self.GRID_MM
            for shape in self._names:
                bb = shape.cache_bb()
                for i in range(int((bb.left - reach) // g), int((bb.right + reach) // g) + 1):
                    for j in range(int((bb.bottom - reach) // g), int((bb.top + reach) // g) + 1):
                        cells.add((i, j))
            self._near = cells
        return (int(x // self.GRID_MM), int(y // self.GRID_MM)) in self._near

    def add_segment(self, a: Point, b: Point, kind: int = WALL, name: str = "wall",
                    radius: float = 1.0) -> None:
        self._add(pymunk.Segment(self.space.static_body, a, b, radius), kind, name)

    # ---- the robot ----------------------------------------------------------
    def place(self, x: float, y: float, heading_deg: float) -> None:
        self.body.position = (x, y)
        self.body.angle = math.radians(heading_deg)
        self._target = self._previous = (x, y, math.radians(heading_deg))
        self.body.velocity = (0.0, 0.0)
        self.body.angular_velocity = 0.0
        self._last_dt = None
        self.space.reindex_shapes_for_body(self.body)

    def _velocity(self, body: pymunk.Body, gravity, damping: float, dt: float) -> None:
        # chipmunk integrates positions before velocities: this velocity carries the body to the
        # target during the next step, and the contact solver may still cut it short
        x, y, h = self._target
        px, py = body.position
        body.velocity = ((x - px) / dt, (y - py) / dt)
        body.angular_velocity = ((h - body.angle + math.pi) % (2 * math.pi) - math.pi) / dt

    def _begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data) -> None:
        other = arbiter.shapes[1] if arbiter.shapes[0] is self.shape else arbiter.shapes[0]
        pts = arbiter.contact_point_set.points
        p = pts[0].point_a if pts else self.body.position
        self.contacts.append(Contact(KIND_NAMES.get(other.collision_type, "wall"),
                                     self._names.get(other, "?"), (float(p[0]), float(p[1]))))

    def follow(self, x: float, y: float, heading_deg: float, dt_s: float) -> bool:
        """``step`` where a contact is possible; elsewhere the body is only carried along."""
        if self.near(x, y):
            if not self.awake:
                self.place(x, y, heading_deg)
                self.awake = True
            return self.step(x, y, heading_deg, dt_s)
        self.awake = False
        return False

    def step(self, x: float, y: float, heading_deg: float, dt_s: float) -> bool:
        """Follows the plant's pose (one step behind, as chipmunk integrates); True when blocked:
        the body did not reach where the wheels sent it a step ago."""
        self._previous = self._target
        self._target = (x, y, math.radians(heading_deg))
        last = self._last_dt
        if last is not None and last != dt_s:
            # the body's velocity was set to cover its way in a step of `last` seconds; this step
            # is longer or shorter, so scale it to cover the same way (else 4 ms then 2 ms steps
            # look like a wall holding the robot back)
            k = last / dt_s
            vx, vy = self.body.velocity
            self.body.velocity = (vx * k, vy * k)
            self.body.angular_velocity *= k
        self._last_dt = dt_s
        self.space.step(dt_s)
        px, py = self.body.position
        return math.hypot(px - self._previous[0], py - self._previous[1]) > 0.5

    def pose(self) -> tuple[float, float, float]:
        px, py = self.body.position
        return float(px), float(py), math.degrees(self.body.angle)

    # ---- sensors ------------------------------------------------------------
    def ray(self, start: Point, heading_deg: float, max_mm: float) -> float:
        """Distance to the first static shape along a ray, or inf within ``max_mm``."""
        h = math.radians(heading_deg)
        end = (start[0] + max_mm * math.cos(h), start[1] + max_mm * math.sin(h))
        hit = self.space.segment_query_first(start, end, 0.0, SONAR_FILTER)
        return hit.alpha * max_mm if hit is not None else math.inf

    def sonar(self, start: Point, heading_deg: float, max_mm: float, beam_deg: float) -> float:
        """The nearest echo in a beam, sampled by five rays across its width."""
        half = beam_deg / 2
        angles = [heading_deg + k * half / 2 for k in (-2, -1, 0, 1, 2)]
        # the rays lie in the box around their ends: with no shape's box touching it, none can hit
        xs = [start[0]] + [start[0] + max_mm * math.cos(math.radians(a)) for a in angles]
        ys = [start[1]] + [start[1] + max_mm * math.sin(math.radians(a)) for a in angles]
        x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
        if self._boxes is None:
            self._boxes = [(bb.left, bb.right, bb.bottom, bb.top)
                           for bb in (shape.cache_bb() for shape in self._names)]
        if not any(left <= x1 and x0 <= right and bottom <= y1 and y0 <= top
                   for left, right, bottom, top in self._boxes):
            return math.inf
        return min(self.ray(start, a, max_mm) for a in angles)
