"""The seesaw board in side view, in pymunk: it tips when the robot's weight passes its pivot.

Coordinates are the board's own: u along the map's seesaw heading (mm), z up
(mm). The board is a dynamic body on a pivot joint with a rotary limit of
plus or minus the tip angle. The robot is a downward force at its position
along the board while it is on it; the board's own weight is symmetric.
"""

from __future__ import annotations

import math

import pymunk

G_MM = 9810.0  # mm/s²


class SeesawBoard:
    def __init__(self, length_mm: float, tip_deg: float, pivot_height_mm: float,
                 board_mass_kg: float = 0.5) -> None:
        self.length = length_mm
        self.tip = math.radians(tip_deg)
        space = pymunk.Space(threaded=False)
        space.gravity = (0.0, -G_MM)
        space.collision_slop = 0.5
        self.space = space
        body = pymunk.Body(board_mass_kg, board_mass_kg * length_mm ** 2 / 12.0)
        body.position = (0.0, pivot_height_mm)
        body.angle = self.tip  # at rest the near end lies on the floor
        pivot = pymunk.PivotJoint(space.static_body, body, (0.0, pivot_height_mm))
        limit = pymunk.RotaryLimitJoint(space.static_body, body, -self.tip, self.tip)
        self.damping = pymunk.DampedRotarySpring(space.static_body, body, 0.0, 0.0, 2.0e5)
        space.add(body, pivot, limit, self.damping)
        self.body = body
        self.tipped = False
        self.reported = False  # the run has told of the tip

    @property
    def angle_deg(self) -> float:
        return math.degrees(self.body.angle)

    def step(self, dt_s: float, robot_u_mm: float | None, robot_mass_kg: float) -> None:
        """Advance the board by ``dt_s`` with the robot at ``robot_u_mm`` along it (None: off it)."""
        if robot_u_mm is not None:  # the robot's weight, on the board where it stands
            z = self.body.position.y + robot_u_mm * math.tan(self.body.angle)
            self.body.apply_force_at_world_point((0.0, -robot_mass_kg * G_MM), (robot_u_mm, z))
        self.space.step(dt_s)
        if not self.tipped and self.body.angle < 0.0:
            self.tipped = True
