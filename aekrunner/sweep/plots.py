"""The sweep's plots: success against the varied constant, lap-time histogram, failure map."""

from __future__ import annotations

from pathlib import Path

from ..run.plots import _pyplot

KIND_COLORS = {"fell": "#d62728", "collided": "#ff7f0e", "aborted": "#9467bd",
               "timed_out": "#8c564b", "not_in_garage": "#e377c2", "error": "#000000"}


def success_png(path: Path, summary: dict) -> Path:
    """Success rate with its 95 % interval at each grid point: against the first varied constant,
    one line per combination of the others."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 5), dpi=110)
    vary = summary["vary"]
    points = summary["by_point"]
    if vary:
        first, rest = vary[0]["name"], [v["name"] for v in vary[1:]]
        groups: dict[tuple, list] = {}
        for p in points:
            groups.setdefault(tuple(p["constants"][n] for n in rest), []).append(p)
        for key, pts in groups.items():
            xs = [_number(p["constants"][first]) for p in pts]
            ys = [p["success_rate"] for p in pts]
            err = [[y - p["ci95"][0] for y, p in zip(ys, pts)], [p["ci95"][1] - y for y, p in zip(ys, pts)]]
            label = ", ".join(f"{n}={v}" for n, v in zip(rest, key)) or None
            ax.errorbar(xs, ys, yerr=err, marker="o", capsize=3, label=label)
        ax.set_xlabel(first)
        if rest:
            ax.legend(fontsize=8)
    else:
        p = points[0]
        ax.errorbar([0], [p["success_rate"]], yerr=[[p["success_rate"] - p["ci95"][0]],
                                                    [p["ci95"][1] - p["success_rate"]]],
                    marker="o", capsize=4)
        ax.set_xticks([0], ["as written"])
    ax.set_ylim(-0.03, 1.03)
    ax.set_ylabel("success rate (95 % Wilson interval)")
    ax.grid(alpha=0.3)
    ax.set_title(f"{summary['strategy']}: {summary['runs_per_point']} runs per point, "
                 f"disturbances {summary['disturbances']}", fontsize=10)
    return _save(fig, plt, path)


def laps_png(path: Path, rows: list[dict], summary: dict) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 5), dpi=110)
    laps = [r["lap_time_s"] for r in rows if r["success"]]
    if laps:
        ax.hist(laps, bins=min(30, max(5, len(laps) // 3)), color="#1f77b4", edgecolor="white")
    else:
        ax.text(0.5, 0.5, "no run finished in the garage", ha="center", va="center",
                transform=ax.transAxes)
    ax.set_xlabel("lap time [s]")
    ax.set_ylabel("runs")
    ax.set_title(f"{summary['strategy']}: lap times of {len(laps)} successful runs", fontsize=10)
    return _save(fig, plt, path)


def failures_png(path: Path, rows: list[dict], summary: dict, draw_map) -> Path:
    """Where each failed run ended, on the map, coloured by the kind of failure."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(11, 7.8), dpi=110)
    if draw_map is not None:
        draw_map(ax)
    failed = [r for r in rows if not r["success"] and r["end_x"] is not None]
    for kind in sorted({r["fail_kind"] for r in failed}):
        mine = [r for r in failed if r["fail_kind"] == kind]
        ax.scatter([r["end_x"] for r in mine], [r["end_y"] for r in mine], s=22, alpha=0.75,
                   color=KIND_COLORS.get(kind, "#7f7f7f"), label=f"{kind} ({len(mine)})", zorder=8)
    for f in summary["failures"][:5]:  # label the commonest places by their block
        mine = [r for r in failed if (r["fail_block"], r["fail_condition"], r["fail_kind"]) ==
                (f["block"], f["condition"], f["kind"])]
        if mine:
            x = sum(r["end_x"] for r in mine) / len(mine)
            y = sum(r["end_y"] for r in mine) / len(mine)
            ax.annotate(f"{f['block']} ({f['count']})", (x, y), xytext=(6, 6),
                        textcoords="offset points", fontsize=7, zorder=9,
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    if failed:
        ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{summary['strategy']}: where {len(failed)} failed runs ended", fontsize=10)
    return _save(fig, plt, path)


def _number(text: str) -> float:
    return float(text.split()[0])


def _save(fig, plt, path: Path) -> Path:
    import warnings

    with warnings.catch_warnings():  # without a CJK font, Japanese names draw as boxes: say it once
        warnings.filterwarnings("ignore", message="Glyph .* missing from font")
        fig.tight_layout()
        fig.savefig(path)
    plt.close(fig)
    return path


PLOTS = ("success.png", "lap_times.png", "failures.png")


def write_plots(out: Path, rows: list[dict], summary: dict, cmap, side: str) -> list[Path]:
    from ..run.plots import draw_map

    success, laps, failures = (out / name for name in PLOTS)
    return [success_png(success, summary), laps_png(laps, rows, summary),
            failures_png(failures, rows, summary,
                         lambda ax: draw_map(ax, cmap, side) if cmap is not None else None)]

