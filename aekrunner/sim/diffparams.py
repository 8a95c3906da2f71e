"""Figures of a two-wheeled robot with a rear caster, and the SPIKE Prime "Re-HackS" set.

Kept apart from the robot (`diffdrive`) so that tests and docs can derive the model's time
constants and grip limits without building a simulation. Sources: docs/sim.md §13.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

G = 9.81


@dataclass(frozen=True, slots=True)
class DiffDriveParams:
    """A differential-drive robot: wheels, motors, mass, caster, sensors (SI units unless named)."""

    name: str = "spike"
    wheel_radius: float = 0.0285      # 57 mm measured (56 nominal)
    tread: float = 0.112              # wheel centre to wheel centre
    mass: float = 0.64                # estimate
    length: float = 0.2056            # body, along the heading
    width: float = 0.136
    com_behind_axle: float = 0.025    # estimate: the hub sits between the axle and the caster
    caster_behind_axle: float = 0.0864
    no_load_rpm: float = 175.0        # at the nominal voltage
    stall_torque: float = 0.25        # N*m at the nominal voltage
    nominal_v: float = 7.2
    free_time_constant: float = 0.0507  # the motor alone (Pybricks' observer model), s
    dead_band: float = 0.046          # share of the nominal voltage that static friction eats
    slack_deg: float = 3.0            # gear play each way of centre, between encoder and wheel
    grip: float = 0.9                 # estimate: tyre on the printed mat, along and across
    caster_rolling: float = 0.03      # estimate: rolling resistance of the caster ball
    light_ahead_mm: float = 40.0
    light_height_mm: float = 8.4
    light_spot_mm: float = 8.0        # estimate
    white_reflect: float = 94.0       # the colour sensor's reflection (%) on white
    black_reflect: float = 6.0
    sonar_ahead_mm: float = 60.0      # estimate
    sonar_height_mm: float = 148.0
    sonar_max_mm: float = 2000.0
    sonar_beam_deg: float = 35.0
    gyro_offset: float = 600.0        # gyro_raw at rest: the runtime's default offset
    imu_lsb_dps: float = 0.07         # the hub IMU's (LSM6DS3TR-C) gyro step at +-2000 dps
    imu_noise_dps: float = 0.1        # estimate, rms a sample: a few mdps/sqrt(Hz) over 416 Hz
    imu_residual: float = 0.1         # of the day's gyro offset error and drift, what the start-up
    #                                   calibration leaves (the profiles' figures are the NXT's)

    @classmethod
    def spike(cls) -> DiffDriveParams:
        """The ET Robocon Basic-class "Re-HackS" on LEGO Large Angular motors."""
        return cls()

    # ---- derived ----------------------------------------------------------------------
    @property
    def no_load_rad_s(self) -> float:
        return self.no_load_rpm * 2.0 * math.pi / 60.0

    @property
    def wheel_inertia(self) -> float:
        """What one motor turns, reflected to the wheel (rotor, gears, wheel) [kg m^2]: a DC
        motor's free time constant is J * no-load speed / stall torque."""
        return self.free_time_constant * self.stall_torque / self.no_load_rad_s

    @property
    def yaw_inertia(self) -> float:
        """About the axle's centre: a uniform box, moved to the centre of mass."""
        m = self.mass
        return m * (self.length ** 2 + self.width ** 2) / 12.0 + m * self.com_behind_axle ** 2

    @property
    def caster_share(self) -> float:
        """Of the weight, the share the caster carries."""
        return self.com_behind_axle / self.caster_behind_axle

    @property
    def wheel_load(self) -> float:
        """Normal force on each driven wheel [N]."""
        return self.mass * G * (1.0 - self.caster_share) / 2.0

    @property
    def loaded_time_constant(self) -> float:
        """The speed's time constant driving straight, with grip: the motor also moves half the
        robot's mass, m r^2 / 2 reflected to each wheel."""
        j = self.wheel_inertia + self.mass * self.wheel_radius ** 2 / 2.0
        return j * self.no_load_rad_s / self.stall_torque

    @property
    def contrast(self) -> float:
        return self.white_reflect - self.black_reflect
