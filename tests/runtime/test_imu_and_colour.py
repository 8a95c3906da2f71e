"""The heading from the IMU's yaw, and colours told by hue in the light task."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from aekrunner.runtime.balancer import DirectDrive
from aekrunner.runtime.fakes import KinematicRobot
from aekrunner.runtime.light import COLOR_CODES, HueClasses, LightCalibration
from aekrunner.runtime.odometry import Odometry
from aekrunner.runtime.scheduler import Scheduler
from aekrunner.runtime.state import SharedState
from aekrunner.runtime.tasks import BalanceTask, LightTask, LocalizationTask


def test_update_yaw_turns_by_the_yaw_and_moves_by_the_wheels():
    odo = Odometry(28.5, 112.0, heading_deg=90.0)
    odo.reset_encoders(0.0, 0.0)
    odo.reset_yaw(10.0)
    odo.update_yaw(100.0, 100.0, 40.0)  # the wheels say straight, the IMU 30 degrees left
    assert odo.heading_deg == pytest.approx(120.0)
    d = 100.0 * 2 * math.pi / 360 * 28.5
    assert odo.distance == pytest.approx(d)
    assert (odo.x, odo.y) == pytest.approx((d * math.cos(math.radians(105.0)),
                                            d * math.sin(math.radians(105.0))))


@given(yaws=st.lists(st.floats(-720, 720), min_size=1, max_size=20))
def test_the_imu_heading_is_the_correction_plus_the_yaw_since(yaws):
    odo = Odometry(28.5, 112.0)
    odo.reset_yaw(0.0)
    odo.set_pose(heading_deg=45.0)
    for yaw in yaws:
        odo.update_yaw(0.0, 0.0, yaw)
    assert odo.heading_deg == pytest.approx(45.0 + yaws[-1], abs=1e-9)


def _run(robot, tasks, ms, state=None):
    state = state or SharedState()
    sched = Scheduler(robot, state, tasks)
    sched.run(ms)
    return state


def test_a_gyro_sensing_yaw_turns_the_imu_heading_and_not_the_wheel_heading():
    # standing still, the gyro reads 15 deg/s more than its offset: the hub says it turns
    robot = KinematicRobot(gyro_script=lambda t: 15.0)
    imu = LocalizationTask(Odometry(40.0, 140.0), imu=True)
    s = _run(robot, [BalanceTask(DirectDrive()), imu], 2000)
    assert s.yaw == pytest.approx(30.0, abs=0.1)
    assert s.heading == pytest.approx(30.0, abs=0.2)
    wheels = LocalizationTask(Odometry(40.0, 140.0))
    s = _run(KinematicRobot(gyro_script=lambda t: 15.0), [BalanceTask(DirectDrive()), wheels], 2000)
    assert s.yaw == pytest.approx(30.0, abs=0.1) and s.heading == 0.0


class ColourRobot(KinematicRobot):
    def __init__(self, rgb):
        super().__init__()
        self.rgb = rgb

    def color_rgb(self):
        return self.rgb


HUES = HueClasses([("red", 330.0, 20.0), ("yellow", 35.0, 75.0), ("green", 80.0, 170.0),
                   ("blue", 180.0, 260.0)], 35.0, 10.0)


@pytest.mark.parametrize(("rgb", "colour"), [
    ((900.0, 120.0, 100.0), "red"), ((850.0, 800.0, 150.0), "yellow"),
    ((200.0, 700.0, 250.0), "green"), ((120.0, 300.0, 800.0), "blue"),
    ((900.0, 900.0, 900.0), "white"),  # too grey: the reflection's class stands
    ((40.0, 10.0, 10.0), "white"),     # too dark for a hue
])
def test_the_light_task_tells_a_colour_by_its_hue_or_falls_back(rgb, colour):
    task = LightTask(LightCalibration(400.0, 800.0), 1, hues=HUES)
    s = _run(ColourRobot(rgb), [task], 8)  # a white floor's reflection under the fake
    assert s.color == COLOR_CODES[colour]
    assert s.brightness > 0 and (s.saturation > 0) == (len(set(rgb)) > 1)


def test_without_hue_classes_the_colour_sensor_is_never_read():
    class Refusing(KinematicRobot):
        def color_rgb(self):
            raise AssertionError("read the colour sensor")

    s = _run(Refusing(), [LightTask(LightCalibration(400.0, 800.0), 1)], 40)
    assert s.color == COLOR_CODES["white"] and (s.hue, s.saturation, s.brightness) == (0, 0, 0)
