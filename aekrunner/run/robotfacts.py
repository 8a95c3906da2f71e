"""The balance loop's facts that `aek lint` needs (rule L034), from the runtime's balancer and
its linear model (runtime/lqr.py) on the simulator's plant; cli.py wires them in.

It lives with the run stage because it joins the runtime to the simulator's plant, as a run does;
the language package knows only the RobotFacts it is handed.
"""

from __future__ import annotations

import dataclasses

from .. import plan as P
from ..dsl.rules import RobotFacts

LOOP_DELAY_MS = 3.0
"""The NXT's delay from reading the sensors to driving the motors: nxtOSEK's AVR link gives a
reading 1 or 2 ms old and sends a command 2 or 1 ms later (sim/real.py, `Boot`)."""


def balance_growth(profile: P.Profile) -> float:
    """How much a disturbance of ``profile``'s balance loop grows per period (above 1: it falls)."""
    from ..runtime.interpret import balancer_params
    from ..runtime.lqr import balance_loop_growth
    from ..sim.params import PlantParams

    params = balancer_params(profile)
    plant = dataclasses.replace(PlantParams(), wheel_radius=profile.wheel_radius_mm / 1000.0)
    return balance_loop_growth(plant, params.k_f, params.k_i, params.a_d,
                               period_s=params.exec_period_s, delay_s=LOOP_DELAY_MS / 1000.0)


def robot_facts() -> RobotFacts:
    from ..runtime.balancer import BalancerParams
    from ..sim.params import PlantParams

    plant = PlantParams()  # the robot `aek run` simulates unless told otherwise
    return RobotFacts(balance_growth, LOOP_DELAY_MS, BalancerParams().exec_period_s * 1000.0,
                      wheel_radius_mm=plant.wheel_radius * 1000.0,
                      half_tread_mm=plant.tread * 500.0)
