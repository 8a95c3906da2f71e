"""The hardware-abstraction protocol: the runtime's only contact with a robot.

Anything that implements `Robot` can stand behind the runtime: the pymunk simulator, the kinematic
fake in `fakes`, a log replay, or a real robot bridge. Keeping the contact this small is what lets
the runtime stay free of any simulator import.

Units: encoder angles in degrees (cumulative, left and right), distances in mm, battery in mV, time
in integer ms. Raw sensor values (light, gyro) are in the sensor's own counts, as read.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable


@runtime_checkable
class Robot(Protocol):
    """A robot as the control program sees it: sensors to read, two motors to command, a clock."""

    def encoders(self) -> tuple[float, float]:
        """Cumulative (left, right) wheel encoder angles in degrees."""
        ...

    def light_raw(self) -> float:
        """Raw light-sensor reading (NXT: rises with darkness, about 400 white .. 800 black)."""
        ...

    def color_rgb(self) -> tuple[float, float, float]:
        """The colour sensor's (red, green, blue) raw counts, 0 .. 1024 each (SPIKE: about 1024 on a
        perfect white). Read only by a strategy that names colours; a sensor without colour
        returns its grey level in all three."""
        ...

    def gyro_raw(self) -> float:
        """Raw gyro reading; the resting value is the gyro offset (NXT: about 600)."""
        ...

    def sonar_mm(self) -> float:
        """Ultrasonic distance in mm; `math.inf` when nothing echoes."""
        ...

    def battery_mv(self) -> float:
        """Battery voltage in mV."""
        ...

    def time_ms(self) -> int:
        """The robot's clock in ms. On a simulated backend this is simulated time."""
        ...

    def set_pwm(self, left: int, right: int) -> None:
        """Command both motors, each -100..100."""
        ...

    def advance(self, dt_ms: int) -> None:
        """Let `dt_ms` of time pass; the scheduler calls this between tick instants."""
        ...
