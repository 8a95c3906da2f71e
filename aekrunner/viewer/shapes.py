"""The strategy's own geometry on the map: navigate targets, the areas of `area` end conditions
and the correction points, each drawn with its name. Values come from the compiled plan, so
constants are resolved."""

from __future__ import annotations

from .. import plan as P
from .mapsvg import label
from .svg import Frame, attrs, esc, num


def _area(f: Frame, area: P.Area, cls: str, **kw) -> str:
    if isinstance(area, P.CircleArea):
        u, v = f.xy(area.cx, area.cy)
        return f'<circle class="{cls}"{attrs(cx=u, cy=v, r=num(area.r), **kw)}/>'
    if isinstance(area, P.PolygonArea):
        corners = " ".join(f"{u},{v}" for u, v in (f.xy(x, y) for x, y in area.points))
        return f'<polygon class="{cls}"{attrs(points=corners, **kw)}/>'
    x1, y1, x2, y2 = area.x1, area.y1, area.x2, area.y2
    u, v = f.xy(min(x1, x2), max(y1, y2))
    box = attrs(x=u, y=v, width=num(abs(x2 - x1)), height=num(abs(y2 - y1)), **kw)
    return f'<rect class="{cls}"{box}/>'


def _anchor(area: P.Area) -> tuple[float, float]:
    """Where an area's name goes: just above its top-left corner."""
    if isinstance(area, P.CircleArea):
        return area.cx - area.r, area.cy + area.r + 15
    if isinstance(area, P.PolygonArea):
        xmin, _, _, ymax = area.bounds()
        return xmin, ymax + 15
    return min(area.x1, area.x2), max(area.y1, area.y2) + 15


def shapes_svg(plan: P.Plan, height_mm: float) -> str:
    f = Frame(height_mm)
    out = ['<g id="layer-shapes">']
    for name, c in plan.corrections.items():
        tip = f"correction {name}: " + ", ".join(
            f"{key} {'by ' if adj.relative else ''}{adj.value:g}"
            for key, adj in (("x", c.x), ("y", c.y), ("heading", c.heading)) if adj is not None)
        out.append(f'<g class="shape correction" data-kind="correction" data-name="{esc(name)}">'
                   f'{_area(f, c.area, "area")}<title>{esc(tip)}</title></g>')
        out.append(label(f, *_anchor(c.area), name, "lbl shape-lbl correction-lbl"))
    seen: dict[P.Area, list[str]] = {}
    for item in plan.items:
        if not isinstance(item, P.Block):
            continue
        for cond in item.conditions:
            if isinstance(cond, P.AreaEnd):
                seen.setdefault(cond.area, []).append(item.name)
                out.append(f'<g class="shape until" data-kind="area" data-block="{item.index}" '
                           f'data-name="{esc(item.name)}">'
                           f'{_area(f, cond.area, "area")}'
                           f'<title>{esc(item.name)}: until {esc(cond.text)}</title></g>')
        if isinstance(item.method, P.Navigate):
            x, y = item.method.x, item.method.y
            u, v = f.xy(x, y)
            out.append(f'<g class="shape target" data-kind="target" data-block="{item.index}" '
                       f'data-name="{esc(item.name)}" data-x="{num(x)}" data-y="{num(y)}">'
                       f'<circle{attrs(cx=u, cy=v, r=12)}/>'
                       f'<path d="M{num(x - 30)},{v} h60 M{u},{num(height_mm - y - 30)} v60"/>'
                       f'<title>{esc(item.name)}: navigate to ({num(x)} mm, {num(y)} mm)</title></g>')
            out.append(label(f, x + 30, y + 20, item.name, "lbl shape-lbl target-lbl"))
    targets = {(round(i.method.x), round(i.method.y)) for i in plan.items
               if isinstance(i, P.Block) and isinstance(i.method, P.Navigate)}
    for area, names in seen.items():
        if isinstance(area, P.CircleArea) and (round(area.cx), round(area.cy)) in targets:
            continue  # the circle round a navigate target: the target's label names it
        anchor = _anchor(area)
        out.append(label(f, *anchor, " / ".join(dict.fromkeys(names)), "lbl shape-lbl area-lbl"))
    out.append("</g>")
    return "\n".join(out)
