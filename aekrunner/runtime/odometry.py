"""Self-localization from the wheel encoders, with exactly the seed's formulas.

Per update, for each wheel: theta = E1 - E0 (degrees since the last update) and
T = 2*pi*(theta/360)*r. Then D = (TL + TR)/2, omega = (TR - TL)/(2d) with d HALF the distance
between the wheels, X1 = X0 + D*cos(W0 + omega/2), Y1 = Y0 + D*sin(W0 + omega/2), W1 = W0 + omega.
It also keeps the running min/max of X and Y and the cumulative signed distance (sum of D).

The heading is held in radians internally (`omega_rad`) so the formulas read as written; the
public `heading_deg` is degrees, counter-clockwise positive, continuous (never wrapped).
"""

from __future__ import annotations

import math

_TWO_PI_OVER_360 = 2.0 * math.pi / 360.0
_RAD_PER_DEG = math.pi / 180.0


class Odometry:
    """Dead reckoning for a differential-drive robot; `tread_mm` is the full wheel distance (2d)."""

    __slots__ = (
        "_e0_left",
        "_e0_right",
        "_k",
        "_yaw0",
        "d_mm",
        "distance",
        "max_x",
        "max_y",
        "min_x",
        "min_y",
        "omega_rad",
        "wheel_radius_mm",
        "x",
        "y",
    )

    def __init__(self, wheel_radius_mm: float, tread_mm: float, *, x: float = 0.0,
                 y: float = 0.0, heading_deg: float = 0.0) -> None:
        if wheel_radius_mm <= 0 or tread_mm <= 0:
            raise ValueError("wheel radius and tread must be positive")
        self.wheel_radius_mm = wheel_radius_mm
        self.d_mm = tread_mm / 2.0
        self._k = _TWO_PI_OVER_360 * wheel_radius_mm  # mm per encoder degree
        self._e0_left = 0.0
        self._e0_right = 0.0
        self._yaw0 = 0.0
        self.distance = 0.0
        self.x = x
        self.y = y
        self.omega_rad = math.radians(heading_deg)
        self.min_x = self.max_x = x
        self.min_y = self.max_y = y

    @property
    def heading_deg(self) -> float:
        return math.degrees(self.omega_rad)

    def reset_encoders(self, enc_left: float, enc_right: float) -> None:
        """Take these encoder readings as E0 (call once before the first update)."""
        self._e0_left = enc_left
        self._e0_right = enc_right

    def reset_yaw(self, yaw_deg: float) -> None:
        """Take this IMU yaw as the one the next `update_yaw` turns from."""
        self._yaw0 = yaw_deg * _RAD_PER_DEG

    def update(self, enc_left: float, enc_right: float) -> None:
        """One localization step from the current cumulative encoder degrees."""
        theta_l = enc_left - self._e0_left
        theta_r = enc_right - self._e0_right
        self._e0_left = enc_left
        self._e0_right = enc_right
        t_l = theta_l * self._k
        t_r = theta_r * self._k
        self._move((t_l + t_r) / 2.0, (t_r - t_l) / (2.0 * self.d_mm))

    def update_yaw(self, enc_left: float, enc_right: float, yaw_deg: float) -> None:
        """One step with the heading's change from the IMU's yaw (degrees, cumulative) and the
        distance from the encoders: a tyre that slips or a tread that is off no longer bends the
        path, but the gyro's drift does."""
        theta_l = enc_left - self._e0_left
        theta_r = enc_right - self._e0_right
        self._e0_left = enc_left
        self._e0_right = enc_right
        yaw = yaw_deg * _RAD_PER_DEG
        omega = yaw - self._yaw0
        self._yaw0 = yaw
        self._move((theta_l * self._k + theta_r * self._k) / 2.0, omega)

    def _move(self, d: float, omega: float) -> None:
        mid = self.omega_rad + omega / 2.0
        x = self.x + d * math.cos(mid)
        y = self.y + d * math.sin(mid)
        self.x = x
        self.y = y
        self.omega_rad += omega
        self.distance += d
        if x < self.min_x:
            self.min_x = x
        elif x > self.max_x:
            self.max_x = x
        if y < self.min_y:
            self.min_y = y
        elif y > self.max_y:
            self.max_y = y

    def set_pose(self, x: float | None = None, y: float | None = None,
                 heading_deg: float | None = None) -> None:
        """Overwrite any of X, Y, heading (coordinate correction); min/max follow the new pose."""
        if x is not None:
            self.x = x
            self.min_x = min(self.min_x, x)
            self.max_x = max(self.max_x, x)
        if y is not None:
            self.y = y
            self.min_y = min(self.min_y, y)
            self.max_y = max(self.max_y, y)
        if heading_deg is not None:
            self.omega_rad = math.radians(heading_deg)
