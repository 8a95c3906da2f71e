"""courses/spike_sample.aek: one file laps both courses of `lr_practice` on the SPIKE robot.

What the SPIKE issue asks of it: it finishes in the goal on L and on R with seed 1, and at least
18 of 20 seeds finish under the `default` disturbances on each course (the seeds `aek sweep
--runs 20` gives, 1..20). Its colour blocks end where the map paints their circles.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from aekrunner.dsl.load import load
from aekrunner.run.dryrun import dry_run
from aekrunner.sim.maps import builtin_map

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = load(str(ROOT / "courses" / "spike_sample.aek"))
LR = builtin_map("lr_practice")


def test_the_sample_is_a_clean_spike_strategy():
    assert SAMPLE.ok, SAMPLE.diagnostics
    assert SAMPLE.strategy.course is not None and SAMPLE.strategy.course.side == "l"


@pytest.mark.parametrize("side", ["l", "r"])
def test_seed_1_finishes_in_the_goal(side):
    run = dry_run(SAMPLE, side=side, seed=1)
    assert run.result.result == "finished", run.result.reason
    assert run.summary["in_garage"] is True
    assert run.summary["robot"] == "spike"
    assert run.result.profile == "robot"


@pytest.mark.parametrize("side", ["l", "r"])
def test_at_least_18_of_20_seeds_finish_under_the_default_disturbances(side):
    finished = [dry_run(SAMPLE, side=side, seed=seed, disturbance="default").summary
                for seed in range(1, 21)]
    good = [s for s in finished if s["result"] == "finished" and s["in_garage"]]
    assert len(good) >= 18, [(s["seed"], s["result"], s["reason"]) for s in finished]


@pytest.mark.parametrize("side", ["l", "r"])
def test_each_colour_block_ends_on_its_circle(side):
    run = dry_run(SAMPLE, side=side, seed=1)
    ended = {b["name"]: b for b in run.result.blocks}
    cols = run.result.trace.columns
    for colour in ("blue", "red", "yellow"):
        block = ended[f"to the {colour} circle"]
        assert block["fired"] == f"color {colour} for 2", block
        circle = next(a for a in LR.areas if a.name == f"{side} {colour}")
        # when the block ended, the true sensor spot (40 mm ahead of the axle, 8 mm across) was
        # on the circle; the trace's last sample before is at most 10 ms (3 mm) earlier
        k = max(i for i, t in enumerate(cols["t_ms"]) if t <= block["end_ms"])
        h = math.radians(cols["true_heading"][k])
        sx = cols["true_x"][k] + 40 * math.cos(h)
        sy = cols["true_y"][k] + 40 * math.sin(h)
        assert math.dist((sx, sy), circle.center) <= circle.radius_mm + 4.0 + 3.0, (colour, sx, sy)


def test_l_and_r_laps_are_mirror_images():
    left, right = (dry_run(SAMPLE, side=side, seed=1) for side in ("l", "r"))
    assert [b["name"] for b in left.result.blocks] == [b["name"] for b in right.result.blocks]
    assert abs(left.result.t_end_ms - right.result.t_end_ms) < 500


def test_the_trace_of_a_colour_run_has_the_colour_sensors_readings(tmp_path):
    from aekrunner.run.dryrun import write_run

    run = dry_run(SAMPLE, seed=1)
    write_run(tmp_path, run, plots=False)
    header, *rows = (tmp_path / "trace.csv").read_text(encoding="utf-8").splitlines()
    fields = header.split(",")
    assert fields[-3:] == ["hue", "saturation", "brightness"]
    cols = run.result.trace.columns
    k = cols["t_ms"].index(run.result.blocks[0]["end_ms"])  # on the blue circle
    assert 180.0 <= cols["hue"][k] <= 260.0 and cols["saturation"][k] >= 35.0
    on_band = cols["t_ms"].index(0)
    assert cols["saturation"][on_band] < 35.0  # the start: on the line's edge, grey
