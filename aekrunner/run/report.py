"""What a dry run leaves behind: the summary (printed and summary.json), trace.csv and events.jsonl.

Plots live in ``plots.py`` so that matplotlib is imported only when they are drawn.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from ..fsutil import atomic_write
from ..runtime.interpret import RunResult

TRUTH_FIELDS = ("true_x", "true_y", "true_heading", "pitch_deg", "speed_mm_s")
CSV_FIELDS = ("t_ms", "block", "true_x", "true_y", "true_heading", "x", "y", "heading", "pitch_deg",
              "speed_mm_s", "distance", "forward", "turn", "pwm_offset", "pwm_left", "pwm_right",
              "light_raw", "light_smooth", "color", "gyro", "sonar_mm", "battery_mv",
              "enc_left", "enc_right", "hue", "saturation", "brightness")
"""trace.csv's columns, those the run has: the colour sensor's last three only when the plan
reads it."""


def localisation_errors(result: RunResult) -> list[float]:
    cols = result.trace.columns
    if "true_x" not in cols:
        return []
    return [math.hypot(x - tx, y - ty) for x, y, tx, ty in
            zip(cols["x"], cols["y"], cols["true_x"], cols["true_y"])]


def build_summary(result: RunResult, *, seed: int, strategy: str, map_name: str, side: str,
                  in_garage: bool, disturbances: dict, extra: dict | None = None) -> dict:
    errors = localisation_errors(result)
    finish = next((e for e in result.trace.events if e["type"] == "finished"), None)
    corrections = [{"t_s": e["t_ms"] / 1000, "name": e["name"], "block": e.get("block"),
                    "before": [round(v, 1) for v in e["before"]],
                    "after": [round(v, 1) for v in e["after"]]}
                   for e in result.trace.of_type("correction")]
    summary = {
        "result": result.result,
        "reason": result.reason,
        "in_garage": in_garage,
        "lap_time_s": round(finish["t_ms"] / 1000, 3) if finish else None,
        "sim_time_s": round(result.t_end_ms / 1000, 3),
        "wall_time_s": round(result.wall_time_s, 3),
        "realtime_factor": round(result.t_end_ms / 1000 / result.wall_time_s, 1)
        if result.wall_time_s > 0 else None,
        "seed": seed,
        "strategy": strategy,
        "map": map_name,
        "course": side,
        "profile": result.profile,
        "sections_reached": result.sections_reached,
        "blocks": [{"name": b["name"], "section": b["section"], "start": round(b["start_ms"] / 1000, 3),
                    "end": round(b["end_ms"] / 1000, 3), "fired": b["fired"]} for b in result.blocks],
        "corrections": corrections,
        "max_localisation_error_mm": round(max(errors), 1) if errors else None,
        "final_localisation_error_mm": round(errors[-1], 1) if errors else None,
        "pwm_saturation_pct": round(result.pwm_saturation_pct, 2),
        "task_stats": {name: {k: (round(v, 4) if isinstance(v, float) else v) for k, v in s.items()}
                       for name, s in result.task_stats.items()},
        "disturbances": disturbances,
    }
    summary.update(extra or {})
    return summary


def write_outputs(out: Path, result: RunResult, summary: dict) -> list[Path]:
    """trace.csv, events.jsonl and summary.json in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    cols = result.trace.columns
    fields = [f for f in CSV_FIELDS if f in cols]
    n = len(cols["t_ms"])
    lines = []
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(fields)
    series = [cols[f] for f in fields]
    for i in range(n):
        w.writerow([_cell(s[i]) for s in series])
    atomic_write(out / "trace.csv", buf.getvalue())
    for ev in result.trace.events:
        lines.append(json.dumps(ev, ensure_ascii=False, default=_json_default, allow_nan=False))
    atomic_write(out / "events.jsonl", "\n".join(lines) + "\n")
    atomic_write(out / "summary.json", json.dumps(summary, ensure_ascii=False, indent=2,
                                                  default=_json_default) + "\n")
    return [out / "trace.csv", out / "events.jsonl", out / "summary.json"]


def _cell(v):
    if isinstance(v, float):
        return repr(round(v, 4)) if math.isfinite(v) else ""
    return v


def _json_default(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if hasattr(v, "item"):
        return v.item()
    raise TypeError(f"cannot write {type(v).__name__} to JSON")


def render_summary(s: dict) -> str:
    """The summary for people, as `aek run` prints it."""
    out = []
    verdict = {"finished": "finished", "aborted": "aborted", "timed_out": "timed out", "fell": "fell",
               "collided": "collided", "error": "error"}.get(s["result"], s["result"])
    garage = "in the garage" if s["in_garage"] else "not in the garage"
    lap = f"lap {s['lap_time_s']:.2f} s" if s["lap_time_s"] is not None else "no lap time"
    out.append(f"{s['strategy']} on {s['map']} {s['course'].upper()}, seed {s['seed']}, "
               f"disturbances {s['disturbances'].get('profile', 'none')}, profile {s['profile']}")
    out.append(f"result: {verdict} ({s['reason']}), {garage}, {lap}")
    rtf = f"{s['realtime_factor']:g}x real time" if s.get("realtime_factor") else ""
    out.append(f"simulated {s['sim_time_s']:.2f} s in {s['wall_time_s']:.2f} s wall {rtf}".rstrip())
    out.append("")
    out.append(f"{'section':<14} {'block':<22} {'start':>7} {'time':>6}  ended by")
    for b in s["blocks"]:
        out.append(f"{_cut(b['section'], 14):<14} {_cut(b['name'], 22)}{_pad(b['name'], 22)} "
                   f"{b['start']:7.2f} {b['end'] - b['start']:6.2f}  {b['fired']}")
    out.append("")
    if s["corrections"]:
        out.append("corrections: " + ", ".join(
            f"{c['name']} at {c['t_s']:.2f} s" for c in s["corrections"]))
    else:
        out.append("corrections: none applied")
    if s["max_localisation_error_mm"] is not None:
        out.append(f"localisation error: max {s['max_localisation_error_mm']:.1f} mm, "
                   f"final {s['final_localisation_error_mm']:.1f} mm")
    out.append(f"PWM saturation: {s['pwm_saturation_pct']:.2f} % of balance ticks")
    stats = s["task_stats"]
    out.append("tasks: " + ", ".join(f"{k} {v['calls']}x mean {v['mean_ms'] * 1000:.1f} µs "
                                    f"max {v['max_ms'] * 1000:.0f} µs"
                                    for k, v in stats.items() if k in ("balance", "localization",
                                                                       "partition", "drive")))
    return "\n".join(out)


def _width(text: str) -> int:
    import unicodedata

    return sum(2 if unicodedata.east_asian_width(c) in "WF" else 1 for c in text)


def _cut(text: str, width: int) -> str:
    out = ""
    for c in text:
        if _width(out + c) > width:
            break
        out += c
    return out


def _pad(text: str, width: int) -> str:
    return " " * max(0, width - _width(_cut(text, width)))
