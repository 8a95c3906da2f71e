"""The field as SVG, to scale in millimetres: the mat and the coloured areas in their colours,
both lines (the chosen course in black), the gray markers, obstacles, garages, the partitions of
the run's layout, the gates' posts, start poses and the map's own reference correction points.
The field itself is sim/drawing.map_shapes, drawn here in SVG as run/plots.py draws it with
matplotlib."""

from __future__ import annotations

import math

from ..sim.drawing import map_shapes
from .svg import Frame, attrs, esc, num

OBSTACLE_FILL = {"slope": "#c9e3c0", "seesaw": "#f1c9a5", "stairs": "#d6c7ee"}


def label(f: Frame, x: float, y: float, text: str, cls: str = "lbl", **kw) -> str:
    u, v = f.xy(x, y)
    return f'<text{attrs(class_=cls, x=u, y=v, **kw)}>{esc(text)}</text>'


def arrow(f: Frame, x: float, y: float, heading_deg: float, length: float, **kw) -> str:
    """A heading arrow from (x, y), as a path with a small head."""
    h = math.radians(heading_deg)
    tx, ty = x + length * math.cos(h), y + length * math.sin(h)
    head = []
    for side in (150, -150):
        a = h + math.radians(side)
        head.append((tx + 0.3 * length * math.cos(a), ty + 0.3 * length * math.sin(a)))
    d = (f"M{f.pt(x, y)} L{f.pt(tx, ty)} M{f.pt(*head[0])} L{f.pt(tx, ty)} L{f.pt(*head[1])}")
    return f'<path{attrs(d=d, **kw)}/>'


def segment(f: Frame, a, b) -> str:
    """x1, y1, x2, y2 attributes of a line from map point a to b."""
    (x1, y1), (x2, y2) = f.xy(*a), f.xy(*b)
    return attrs(x1=x1, y1=y1, x2=x2, y2=y2)


def field_svg(cmap, side: str, layout=None) -> str:
    """The map's layers, each a <g> with an id, in drawing order."""
    f = Frame(cmap.field.height_mm)
    w, h = cmap.field.width_mm, cmap.field.height_mm
    shapes = map_shapes(cmap, side, layout)
    mat = f' style="fill:{cmap.floor.mat}"' if cmap.floor.mat else ""
    out = ['<g id="layer-floor">',
           f'<rect id="field"{attrs(x=0, y=0, width=num(w), height=num(h))} data-width="{num(w)}" '
           f'data-height="{num(h)}"{mat}/>']
    lines_seen = False
    for sh in shapes:
        lines_seen = lines_seen or sh.role == "line"
        if sh.role == "area" and not lines_seen:
            out.append(area(f, sh))
    out += ['</g>', '<g id="layer-grid"></g>', '<g id="layer-field">']
    for sh in shapes:
        if sh.role == "garage":
            (x0, y0), _, (x1, y1), _ = sh.points
            assert sh.course is not None  # a garage is a course's
            u, v = f.xy(x0, y1)
            out.append(f'<rect class="garage"{attrs(x=u, y=v, width=num(x1 - x0), height=num(y1 - y0))}/>')
            out.append(label(f, (x0 + x1) / 2, (y0 + y1) / 2, f"{sh.course.upper()} garage",
                             "lbl map-lbl", text_anchor="middle"))
        elif sh.role in ("mystery", "obstacle"):
            if sh.role == "mystery":
                u, v = f.xy(*sh.points[0])
                out.append(f'<circle class="mystery"{attrs(cx=u, cy=v, r=num(sh.radius_mm))} '
                           f'stroke-width="{num(sh.width_mm)}"/>')
                cx, cy = sh.points[0]
            else:
                out.append(f'<polygon class="obstacle {sh.detail}"{attrs(points=f.points(sh.points))} '
                           f'fill="{OBSTACLE_FILL[sh.detail]}"/>')
                cx = sum(p[0] for p in sh.points) / 4
                cy = sum(p[1] for p in sh.points) / 4
            out.append(label(f, cx, cy, sh.name, "lbl map-lbl", text_anchor="middle"))
    out.append("</g>")
    out.append('<g id="layer-lines">')
    lines_seen = False
    for sh in shapes:
        if sh.role == "area" and lines_seen:  # painted over the lines
            out.append(area(f, sh))
        lines_seen = lines_seen or sh.role == "line"
        if sh.role == "line":  # the chosen course last, on top
            tag = "polygon" if sh.closed else "polyline"
            cls = "line chosen" if sh.chosen else "line other"
            out.append(f'<{tag} class="{cls}" data-course="{sh.course}"{attrs(points=f.points(sh.points))} '
                       f'stroke-width="{num(sh.width_mm)}"/>')
        elif sh.role == "marker":
            out.append(f'<polygon class="marker"{attrs(points=f.points(sh.points))}><title>{esc(sh.name)}'
                       f'</title></polygon>')
    out.append("</g>")
    out.append(_partitions(f, [sh for sh in shapes if sh.role == "partition"],
                           [sh for sh in shapes if sh.role == "gate"]))
    out.append('<g id="layer-starts">')
    for s, course in cmap.courses.items():
        st = course.start
        cls = "start chosen" if s == side else "start other"
        out.append(arrow(f, st.x_mm, st.y_mm, st.heading_deg, 120, class_=cls))
        out.append(label(f, st.x_mm, st.y_mm + 40, f"{s.upper()} start", "lbl map-lbl"))
        if course.goal is not None:
            u, v = f.xy(*course.goal)
            out.append(f'<circle class="goal {cls.split()[1]}"{attrs(cx=u, cy=v, r=25)}/>')
    out.append("</g>")
    out.append('<g id="layer-mapcorr">')
    for k in cmap.corrections:
        if k.course != side:
            continue
        u, v = f.xy(*k.at)
        out.append(f'<g class="mapcorr" data-name="{esc(k.name)}"><circle{attrs(cx=u, cy=v, r=18)}/>'
                   f'<title>map correction point {esc(k.name)}: {esc(_values(k))}</title></g>')
        out.append(label(f, k.at[0] + 30, k.at[1] - 60, k.name, "lbl mapcorr-lbl"))
    out.append("</g>")
    return "\n".join(out)


def _values(k) -> str:
    parts = []
    for key, unit in (("x_mm", "mm"), ("y_mm", "mm"), ("heading_deg", "deg"),
                      ("dx_mm", "mm"), ("dy_mm", "mm"), ("dheading_deg", "deg")):
        value = getattr(k, key)
        if value is not None:
            parts.append(f"{key.split('_')[0]} {value:g} {unit}")
    return ", ".join(parts)


def area(f: Frame, sh) -> str:
    """An area of paint in its colour: a circle, a polygon, or a band (a wide stroke)."""
    title = f"<title>{esc(sh.name)}</title>"
    if sh.kind == "circle":
        u, v = f.xy(*sh.points[0])
        return (f'<circle class="area"{attrs(cx=u, cy=v, r=num(sh.radius_mm))} style="fill:{sh.colour}">'
                f'{title}</circle>')
    if sh.kind == "polygon":
        return (f'<polygon class="area"{attrs(points=f.points(sh.points))} style="fill:{sh.colour}">'
                f'{title}</polygon>')
    tag = "polygon" if sh.closed else "polyline"
    return (f'<{tag} class="area band"{attrs(points=f.points(sh.points))} stroke-width="{num(sh.width_mm)}" '
            f'style="fill:none;stroke:{sh.colour}">{title}</{tag}>')


def _partitions(f: Frame, slots: list, posts: list | None = None) -> str:
    """Standing partitions solid, empty slots dashed; the gates' posts."""
    posts = posts or []
    if not slots and not posts:
        return '<g id="layer-partitions"></g>'
    out = ['<g id="layer-partitions">']
    for sh in posts:
        out.append(f'<polygon class="gate"{attrs(points=f.points(sh.points))}><title>{esc(sh.name)}'
                   f'</title></polygon>')
    for sh in slots:
        a, b = sh.points
        cx, cy = (a[0] + b[0]) / 2, (a[1] + b[1]) / 2
        cls = "partition" if sh.detail == "present" else "partition empty"
        out.append(f'<line class="{cls}"{segment(f, a, b)} stroke-width="{num(sh.width_mm)}"/>')
        out.append(label(f, cx + 25, cy + 25, sh.name, "lbl map-lbl"))
    out.append("</g>")
    return "\n".join(out)
