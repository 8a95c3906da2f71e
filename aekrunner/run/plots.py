"""The pictures, with matplotlib (headless): trajectory.png and signals.png of a dry run, and the
map picture of docs/img (`map_png`). The field in them is sim/drawing.map_shapes, the same shapes
the viewer draws in SVG; this module only styles them.

matplotlib is imported only when a picture is drawn (`aek run --no-plots` never loads it).
"""

from __future__ import annotations

import math
import sys
import warnings
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..runtime.interpret import RunResult

if TYPE_CHECKING:
    from matplotlib.artist import Artist


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import font_manager

    name = _cjk_font(font_manager)
    if name is not None:  # Japanese block names need a font with CJK glyphs
        plt.rcParams["font.family"] = [name, "DejaVu Sans"]
    else:  # one note instead of a warning per missing glyph
        warnings.filterwarnings("ignore", message=r"Glyph \d+ .* missing from font", category=UserWarning)
    return plt


NO_CJK_NOTE = ("note: no CJK font is installed (Debian: fonts-ipafont-gothic), so the plots draw "
               "Japanese names as boxes")


@lru_cache(maxsize=1)
def _note_missing_font() -> None:
    print(NO_CJK_NOTE, file=sys.stderr)  # once per process


def _check_glyphs(plt, texts) -> None:
    """Japanese names with no CJK font to draw them: say so once, rather than a warning per glyph."""
    if plt.rcParams["font.family"][0] not in CJK_FONTS and any(
            ord(ch) > 0x2E7F for text in texts for ch in str(text)):
        _note_missing_font()


CJK_FONTS = ("Noto Sans CJK JP", "IPAexGothic", "IPAGothic", "IPAPGothic", "TakaoGothic",
             "Droid Sans Fallback")


@lru_cache(maxsize=1)
def _cjk_font(font_manager) -> str | None:
    """The first installed CJK font, looked for once per process. matplotlib's font cache may be
    older than the font, so the system's fonts are scanned when the cache knows none."""
    known = {f.name for f in font_manager.fontManager.ttflist}
    if not known.intersection(CJK_FONTS):
        for path in font_manager.findSystemFonts():
            if any(key in path.lower() for key in ("ipa", "notosanscjk", "takao", "droidsansfallback")):
                try:
                    font_manager.fontManager.addfont(path)
                except (OSError, RuntimeError, ValueError):
                    continue
        known = {f.name for f in font_manager.fontManager.ttflist}
    return next((name for name in CJK_FONTS if name in known), None)


def trajectory_png(path: Path, result: RunResult, draw_map: Callable | None, title: str) -> Path:
    """The map with the true and estimated paths, block boundaries marked and labelled."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(11, 7.8), dpi=110)
    if draw_map is not None:
        draw_map(ax)
    cols = result.trace.columns
    if "true_x" in cols:
        ax.plot(cols["true_x"], cols["true_y"], color="#1f77b4", lw=1.6, label="true path")
    ax.plot(cols["x"], cols["y"], color="#d62728", lw=1.0, ls="--", label="estimated path")
    _check_glyphs(plt, [title] + [ev["block"] for ev in result.trace.of_type("block_start")])
    for k, ev in enumerate(result.trace.of_type("block_start")):
        x, y = ev["x"], ev["y"]
        ax.plot([x], [y], marker="o", ms=4, color="black", zorder=5)
        ax.annotate(f"{k + 1}. {ev['block']}", (x, y), xytext=(4, 4), textcoords="offset points",
                    fontsize=6.5, zorder=6,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.7})
    end = result.trace.events[-1]
    if cols.get("true_x"):
        ax.plot([cols["true_x"][-1]], [cols["true_y"][-1]], marker="X", ms=9, color="#2ca02c", zorder=7,
                label=f"end: {end['type']}")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def signals_png(path: Path, result: RunResult, title: str) -> Path:
    """Speed, pitch, light and PWM against time, with block boundaries."""
    plt = _pyplot()
    cols = result.trace.columns
    t = [v / 1000 for v in cols["t_ms"]]
    fig, axes = plt.subplots(4, 1, figsize=(11, 8), dpi=110, sharex=True)
    if "speed_mm_s" in cols:
        axes[0].plot(t, cols["speed_mm_s"], lw=0.8, label="true speed")
    axes[0].plot(t, [f * 3 for f in cols["forward"]], lw=0.8, alpha=0.6, label="forward cmd x3")
    axes[0].set_ylabel("mm/s")
    if "pitch_deg" in cols:
        axes[1].plot(t, cols["pitch_deg"], lw=0.8, color="#9467bd", label="pitch")
    axes[1].set_ylabel("deg")
    axes[2].plot(t, cols["light_raw"], lw=0.5, color="#7f7f7f", alpha=0.6, label="raw")
    axes[2].plot(t, cols["light_smooth"], lw=0.9, color="black", label="smoothed")
    axes[2].set_ylabel("light")
    axes[3].plot(t, cols["pwm_left"], lw=0.6, label="left")
    axes[3].plot(t, cols["pwm_right"], lw=0.6, label="right")
    axes[3].set_ylabel("PWM")
    axes[3].set_ylim(-105, 105)
    axes[3].set_xlabel("time [s]")
    for ev in result.trace.of_type("block_start"):
        for ax in axes:
            ax.axvline(ev["t_ms"] / 1000, color="#cccccc", lw=0.5, zorder=0)
    for ax in axes:
        ax.legend(loc="upper right", fontsize=7)
        ax.grid(alpha=0.2)
    axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _draw_shapes(ax, shapes, style: dict) -> None:
    """The map's shapes (sim/drawing.py) as matplotlib patches and lines, in `style`: per role,
    the keyword arguments of the patch or line (a callable of the shape gives them per shape;
    None leaves the role out)."""
    from matplotlib.patches import Circle, Polygon

    for sh in shapes:
        kw = style.get(sh.role)
        kw = kw(sh) if callable(kw) else kw
        if kw is None:
            continue
        if "lw_mm" in kw:  # a stroke as wide as the paint (a band), at the axes' present scale
            kw = dict(kw)
            (x0, _), (x1, _) = ax.transData.transform([(0.0, 0.0), (1.0, 0.0)])
            kw["lw"] = kw.pop("lw_mm") * abs(x1 - x0) * 72.0 / ax.figure.dpi
        if sh.kind == "polygon":
            ax.add_patch(Polygon(sh.points, closed=True, **kw))
        elif sh.kind == "circle":
            ax.add_patch(Circle(sh.points[0], sh.radius_mm, **kw))
        else:  # polyline, segment
            ax.plot([p[0] for p in sh.points], [p[1] for p in sh.points], **kw)


OBSTACLE_FACE = {"slope": "#c9e3c0", "seesaw": "#f1c9a5", "stairs": "#d6c7ee"}


def _area_style(under: float, over: float):
    """Coloured paint in its colour, at zorder `under` the lines or `over` them: filled, or a
    band as a stroke of its width."""
    def style(sh) -> dict:
        z = over if sh.over_line else under
        if sh.kind == "polyline":
            return {"color": sh.colour, "lw_mm": sh.width_mm, "solid_joinstyle": "round",
                    "solid_capstyle": "butt", "zorder": z}
        return {"facecolor": sh.colour, "edgecolor": "none", "zorder": z}
    return style


RUN_STYLE = {
    "field": lambda sh: {"facecolor": sh.colour or "white", "edgecolor": "black", "lw": 1.0, "zorder": 0},
    "area": _area_style(0.2, 1.2),
    "gate": {"facecolor": "#555555", "edgecolor": "#222222", "lw": 0.6, "zorder": 2},
    "garage": {"facecolor": "#fff3c4", "edgecolor": "#7a5c00", "lw": 1.2, "zorder": 0.5},
    "obstacle": lambda sh: {"facecolor": OBSTACLE_FACE[sh.detail], "alpha": 0.7, "edgecolor": "#555555",
                            "lw": 0.6, "zorder": 0.8},
    "mystery": {"fill": False, "edgecolor": "black", "lw": 1.2, "zorder": 1},
    "line": lambda sh: {"color": "black" if sh.chosen else "#9a9a9a", "lw": 2.4 if sh.chosen else 1.4,
                        "zorder": 1},
    "marker": {"facecolor": "#b0b0b0", "edgecolor": "none", "zorder": 1.5},
    "partition": lambda sh: {"color": "#333333", "lw": 3, "zorder": 2} if sh.detail == "present" else None,
}


def draw_map(ax, cmap, side: str, layout=None) -> None:
    """A plain drawing of the field under a run: both lines (the run's in bold), markers,
    obstacles, garages and the standing partitions."""
    from ..sim.drawing import map_shapes

    w, h = cmap.field.width_mm, cmap.field.height_mm
    ax.set_xlim(-100, w + 100)
    ax.set_ylim(-100, h + 100)
    _draw_shapes(ax, map_shapes(cmap, side, layout), RUN_STYLE)


# ---- the map picture (docs/img) -----------------------------------------------------------------

COLORS = {"out": "#1f4e9c", "in": "#b8322a", "l": "#1f4e9c", "r": "#b8322a"}
PICTURE_STYLE = {
    "field": lambda sh: {"facecolor": sh.colour or "white", "edgecolor": "black", "lw": 1.2, "zorder": 0},
    "area": _area_style(0.6, 4.0),
    "gate": {"facecolor": "#555555", "edgecolor": "#222222", "lw": 0.6, "zorder": 5},
    "garage": {"facecolor": "#fff3c4", "edgecolor": "none", "zorder": 1},
    "obstacle": lambda sh: {"facecolor": OBSTACLE_FACE[sh.detail], "edgecolor": "#555555", "lw": 0.8,
                            "alpha": 0.85, "zorder": 2,
                            "hatch": {"slope": "//", "seesaw": "xx", "stairs": ".."}[sh.detail]},
    "mystery": lambda sh: {"fill": False, "edgecolor": "black", "lw": 1.6 if sh.detail else 0.8,
                           "ls": "-" if sh.detail else "--", "zorder": 3},
    "line": lambda sh: {"color": COLORS[sh.course], "lw": 2.2, "zorder": 3,
                        "label": f"{sh.course.upper()} line, {_length(sh.points) / 1000:.2f} m"},
    "marker": {"facecolor": "#9a9a9a", "edgecolor": "#555555", "lw": 0.6, "zorder": 4.5},
    "partition": lambda sh: {"color": "#333333", "solid_capstyle": "butt", "zorder": 5,
                             **({"lw": 4, "ls": "-"} if sh.detail == "present" else {"lw": 1.5, "ls": "--"})},
}


def _length(points) -> float:
    return sum(math.dist(a, b) for a, b in zip(points, points[1:]))


def _obstacle_label(ob) -> str:
    if ob.kind == "slope":
        return f"{ob.name}\nrise {ob.rise_mm:g}, {ob.angle_deg:.1f}°"
    if ob.kind == "seesaw":
        return f"{ob.name}\n{ob.length_mm:g} mm, tips {ob.tip_deg:g}°"
    return f"{ob.name}\n" + " / ".join(f"{s.height_mm:g}" for s in ob.steps) + " mm"


def map_png(cmap, path: str | Path, *, layout: int | str | None = None, dpi: int = 110) -> Path:
    """Draw the map to a PNG: both lines with their direction, markers, obstacles, partitions
    (those of `layout` solid, the other candidates dashed), garages, starts and goals, correction
    points with their values, landmarks, and a 100 mm grid. docs/img/etrobo2010.png comes from here."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Patch, Rectangle

    from ..sim.drawing import map_shapes
    from ..sim.walls import walls

    W, H = cmap.field.width_mm, cmap.field.height_mm
    fig = Figure(figsize=(17, 11.4))
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.04, 0.05, 0.77, 0.9))
    ax.set_xlim(-260, W + 260)
    ax.set_ylim(-260, H + 260)
    ax.set_aspect("equal")
    ax.set_facecolor("#e9e9e9")
    ax.set_xticks(np.arange(0, W + 1, 500))
    ax.set_yticks(np.arange(0, H + 1, 500))
    ax.set_xticks(np.arange(0, W + 1, 100), minor=True)
    ax.set_yticks(np.arange(0, H + 1, 100), minor=True)
    ax.grid(which="major", color="#b0b0b0", lw=0.6, zorder=0.5)
    ax.grid(which="minor", color="#e4e4e4", lw=0.4, zorder=0.4)
    ax.tick_params(labelsize=8)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"{cmap.title or cmap.name}: field {W:g} x {H:g} mm, line {cmap.line.width_mm:g} mm wide",
                 fontsize=12)
    text: dict[str, Any] = {"fontsize": 7.5, "zorder": 8}
    shapes = map_shapes(cmap, None, layout, step_mm=5.0)
    _draw_shapes(ax, shapes, PICTURE_STYLE)
    for side, c in cmap.courses.items():
        for s in np.arange(600.0, c.length_mm, 1500.0):
            x0, y0, h = c.at(s)
            ax.annotate("", xy=(x0 + 60 * math.cos(math.radians(h)), y0 + 60 * math.sin(math.radians(h))),
                        xytext=(x0, y0), zorder=4,
                        arrowprops={"arrowstyle": "-|>", "color": COLORS[side], "lw": 1.2,
                                    "mutation_scale": 14})
        st = c.start
        hx, hy = math.cos(math.radians(st.heading_deg)), math.sin(math.radians(st.heading_deg))
        ax.annotate(f"{side.upper()} start", xy=(st.x_mm, st.y_mm),
                    xytext=(st.x_mm - 160 * hy, st.y_mm + 160 * hx),
                    ha="center", va="center", color=COLORS[side], fontweight="bold", fontsize=8, zorder=8,
                    arrowprops={"arrowstyle": "-", "color": COLORS[side], "lw": 0.8})
        ax.plot([st.x_mm], [st.y_mm], marker=(3, 0, st.heading_deg - 90), ms=13, color=COLORS[side], zorder=6)
        if c.goal is not None:
            ax.plot(*c.goal, marker="s", ms=7, mfc="white", mec=COLORS[side], mew=2, zorder=6)
            ax.text(c.goal[0], c.goal[1] - 55, f"{side.upper()} goal", ha="center", va="top",
                    color=COLORS[side], **text)
    for w in walls(cmap, layout):
        if w.kind == "garage":
            ax.plot(*zip(w.a, w.b), color="#7a5c00", lw=2.5, solid_capstyle="butt", zorder=5)
    obstacles = {ob.name: ob for ob in cmap.obstacles}
    for sh in shapes:
        cx, cy = np.mean(sh.points, axis=0)
        if sh.role == "garage":
            assert sh.course is not None  # a garage is a course's
            ax.text(cx, cy, f"{sh.course.upper()}\ngarage", ha="center", va="center", **text)
        elif sh.role == "mystery":
            ax.text(cx, cy, f"{sh.name}\nr {sh.radius_mm:g}", ha="center", va="center", **text)
        elif sh.role == "obstacle":
            ax.text(cx, cy, _obstacle_label(obstacles[sh.name]), ha="center", va="center", **text,
                    bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.75})
        elif sh.role == "partition":
            (ax_, ay), (bx, by) = sh.points
            h = math.atan2(by - ay, bx - ax_)
            ax.text(cx + 40 * math.sin(h) + 25, cy + 40, sh.name, **text)
    for k in cmap.corrections:
        c = cmap.line_of(k.course)
        s, _ = c.nearest(*k.at)
        h = math.radians(c.at(s)[2])
        side = -1 if k.course == "out" else 1            # OUT labels outside the loop, IN labels inside
        nx, ny = -math.sin(h) * side, math.cos(h) * side
        values = [f"{k.heading_deg:g}°"] if k.heading_deg is not None else []
        values += [f"{a} {v:g}" for a, v in (("x", k.x_mm), ("y", k.y_mm)) if v is not None]
        values += [f"{a} {v:+g}" for a, v in (("x", k.dx_mm), ("y", k.dy_mm), ("heading", k.dheading_deg))
                   if v is not None]
        if k.within.kind == "rect":
            (x0, y0), (x1, y1) = k.within.min, k.within.max
            area: Patch = Rectangle((x0, y0), x1 - x0, y1 - y0)
        else:
            area = Circle(k.within.center, k.within.radius_mm)
        area.set(fill=False, ec="#2e8b57", ls=":", lw=1, zorder=6)
        ax.add_patch(area)
        ax.plot(*k.at, "o", ms=5, color="#2e8b57", zorder=7)
        ax.text(k.at[0] + 85 * nx, k.at[1] + 85 * ny, f"{k.name}: " + ", ".join(values),
                ha="left" if nx > 0.3 else "right" if nx < -0.3 else "center",
                va="bottom" if ny > 0.3 else "top" if ny < -0.3 else "center",
                color="#1d6b3f", fontweight="bold", fontsize=8, zorder=8,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
    avoid = np.vstack([np.array(sh.points[::4]) for sh in shapes if sh.role == "line"]
                      + [np.array(ob.footprint()) for ob in cmap.obstacles]
                      + [np.array(w.a) + f * (np.array(w.b) - np.array(w.a)) for w in walls(cmap, layout)
                         if w.kind != "edge" for f in np.linspace(0, 1, 9)[:, None]])
    for lm in cmap.landmarks:
        ax.plot(*lm.at, "x", ms=7, mew=2, color="#8b008b", zorder=7)
        _free_text(ax, lm.at, f"{lm.name}\n({lm.at[0]:g}, {lm.at[1]:g})", avoid, color="#8b008b", **text)
    handles: list[Artist] = [Rectangle((0, 0), 1, 1, fc="#9a9a9a", ec="#555555"),
                             Rectangle((0, 0), 1, 1, fc="#fff3c4"),
                             Rectangle((0, 0), 1, 1, fill=False, ec="#2e8b57", ls=":")]
    labels = ["gray marker", "garage (walls in brown)", "correction point: where its values hold"]
    h0, l0 = ax.get_legend_handles_labels()
    ax.legend(h0 + handles, l0 + labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9,
              frameon=False)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight", pad_inches=0.15)
    return path


def _free_text(ax, xy, s: str, avoid: np.ndarray, **kw) -> None:
    """Put a label next to `xy` on the first side where it covers none of the `avoid` points."""
    renderer = ax.figure.canvas.get_renderer()
    first = None
    for dx, dy, ha, va in ((45, -40, "left", "top"), (45, 40, "left", "bottom"),
                           (-45, -40, "right", "top"), (-45, 40, "right", "bottom"),
                           (0, -60, "center", "top"), (0, 60, "center", "bottom")):
        label = ax.text(xy[0] + dx, xy[1] + dy, s, ha=ha, va=va, **kw)
        box = label.get_window_extent(renderer).transformed(ax.transData.inverted())
        x, y = avoid[:, 0], avoid[:, 1]
        if not np.any((x >= box.x0) & (x <= box.x1) & (y >= box.y0) & (y <= box.y1)):
            if first is not None:
                first.remove()
            return
        if first is None:
            first = label
        else:
            label.remove()
