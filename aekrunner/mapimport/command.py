"""`aek map import DRAWING.svg --out MAP.toml`: the handler behind the thin entry in cli.py.

What it keeps of the drawing: the dark strokes of the line width (the course line, or a mirrored
pair of them), the sheet's size, the mat's colour (the largest filled rectangle, as `floor.mat`),
the wide strokes along a course's line (its band, as a `band` area) and the coloured filled shapes
(as `[[areas]]`: circles as circles, axis-aligned rectangles as rects, other shapes as polygons of
their outline). The map is written only once it loads and passes its checks.
"""

from __future__ import annotations

import argparse
import colorsys
import math
from pathlib import Path

from ..argtypes import number_in
from ..common import EXIT_FINDINGS, EXIT_OK, EXIT_USAGE
from ..fsutil import atomic_write, read_regular
from ..textsafe import shown, to_stderr
from . import fit, paths, svg, writer
from .problems import Problem, render

OK, DRAWING_ERRORS, USAGE = EXIT_OK, EXIT_FINDINGS, EXIT_USAGE
MAX_BYTES = 256 * 1024 * 1024
FLATTEN_MM = 0.02    # chord error of the flattened line, well below the fit's tolerance
FIT_MM = 0.5         # the fitted line stays this close to the drawn one
WIDTH_SLACK = 0.25   # a stroke within 25 % of the line width is the line


def add_arguments(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="map_command", metavar="SUBCOMMAND", required=True)
    imp = sub.add_parser("import", help="read a course drawing (SVG) into a map file",
                         description="Read an SVG drawing of a course (the competition's PDF saved "
                                     "as SVG) and write a map file: the line fitted with lines and "
                                     "arcs, its start, the sheet's size, the mat's colour, the "
                                     "band along the line and the coloured areas (docs/map.md). "
                                     "Exit 0 when written, 1 when the drawing has errors, 2 on a "
                                     "usage error or a file that cannot be read or written.")
    imp.add_argument("drawing", metavar="DRAWING.svg")
    imp.add_argument("-o", "--out", required=True, metavar="MAP.toml", help="the map file to write")
    imp.add_argument("--line-width", type=number_in(0, 500, open_lo=True, unit="mm"), default=20.0,
                     metavar="MM", help="the width of the course line's stroke (default: 20)")
    imp.add_argument("--side", choices=("l", "r"), default="l",
                     help="the course a single line is written as (default: l); a mirrored pair "
                          "is always l (left) and r (right)")
    imp.add_argument("--start", type=_point, metavar="X,Y",
                     help="the start, in mm on the map: the nearest point of the line (default: "
                          "where the line's path starts)")
    imp.add_argument("--name", help="the map's name (default: from the --out file's name)")
    p.set_defaults(map_handler=run)


def _point(text: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"`{text}` is not X,Y: give two numbers in mm, "
                                         "such as 1500,250") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise argparse.ArgumentTypeError(f"`{text}` is not a point on the field")
    return x, y


def run(args: argparse.Namespace) -> int:
    path = Path(args.drawing)
    try:
        data = read_regular(path, MAX_BYTES)
    except OSError as exc:
        to_stderr(f"aek map import: cannot read {path}: {exc.strerror or exc}")
        return USAGE
    if len(data) > MAX_BYTES:
        to_stderr(f"aek map import: {path}: larger than {MAX_BYTES >> 20} MiB; this is no course drawing")
        return USAGE
    try:
        imported = import_drawing(data, args, path.name)
        text = writer.map_text(imported)
        _check(text)
    except Problem as problem:
        lines = data.decode("utf-8", "replace").splitlines() if problem.line else None
        to_stderr(render(problem, str(path), lines))
        to_stderr(f"aek map import: {path}: nothing written")
        return DRAWING_ERRORS
    try:
        atomic_write(args.out, text)
    except OSError as exc:
        to_stderr(f"aek map import: cannot write {args.out}: {exc.strerror or exc}")
        return USAGE
    laps = ", ".join(f"{c.side} ({_lap(c):.1f} mm, {len(c.pieces)} segments)" for c in imported.courses)
    print(f"wrote {shown(str(args.out))}: course {laps}; {len(imported.areas)} coloured areas")
    return OK


def _lap(c: writer.CourseLine) -> float:
    return sum(p.length for p in c.pieces)


def _check(text: str) -> None:
    """Problem I007 when the written text is not a map that loads (sim.maps's own checks)."""
    from pydantic import ValidationError

    from ..sim.maps import MapError, parse_map

    try:
        parse_map(text, "the imported map")
    except MapError as exc:
        raise Problem("I007", f"the imported map cannot be read back: {exc}") from None
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(x) for x in first["loc"])
        raise Problem("I007", f"the imported map fails the map checks: {where}: {first['msg']}",
                      help="move the line or the start inside the sheet, or give --start") from None


def _luminance(c: svg.RGB) -> float:
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]


def colour_name(c: svg.RGB) -> str:
    h, s, v = colorsys.rgb_to_hsv(*c)
    if s < 0.25 or v < 0.15:
        return "black" if v < 0.25 else "white" if v > 0.85 else "gray"
    names = ((15, "red"), (45, "orange"), (70, "yellow"), (165, "green"), (200, "cyan"), (260, "blue"),
             (300, "purple"), (345, "magenta"), (360, "red"))
    return next(name for limit, name in names if h * 360 < limit)


def _hex(c: svg.RGB) -> str:
    return "#" + "".join(f"{round(v * 255):02x}" for v in c)


def _place(data: bytes, shape: svg.Shape, attr: str, pos: int) -> tuple[int, int]:
    """The line and column of character `pos` of the attribute `attr` of `shape` (its start
    tag's place when the attribute cannot be found)."""
    import re

    lines = data.split(b"\n")
    offset = sum(len(x) + 1 for x in lines[: shape.line - 1]) + shape.column - 1
    found = re.compile(rb"\s" + re.escape(attr.encode()) + rb"\s*=\s*[\"']").search(data, offset)
    if found is None or pos < 0:
        return (shape.line, shape.column) if found is None else _line_col(data, found.start() + 1)
    return _line_col(data, found.end() + pos)


def _line_col(data: bytes, offset: int) -> tuple[int, int]:
    line = data.count(b"\n", 0, offset) + 1
    return line, offset - (data.rfind(b"\n", 0, offset) + 1) + 1


def _geometry(data: bytes, shape: svg.Shape) -> list[paths.Subpath]:
    try:
        return paths.shape_subpaths(shape.tag, shape.attrs)
    except paths.ShapeError as exc:
        line, col = _place(data, shape, exc.attr, exc.pos)
        raise Problem("I004", f"<{shape.tag} {exc.attr}>: {exc}", line, col,
                      "fix the shape in the drawing, or delete it") from None


Chain = tuple[list[fit.Pt], bool, svg.Shape]


def _chains(pieces: list[Chain], join_mm: float) -> list[Chain]:
    """Open pieces joined end to end (a line drawn in several paths); closed ones as they are."""
    done = [c for c in pieces if c[1]]
    open_ = sorted((c for c in pieces if not c[1]), key=lambda c: -paths.length(c[0]))
    while open_:
        pts, _, shape = open_.pop(0)
        pts = list(pts)
        grew = True
        while grew:
            grew = False
            for k, (other, _, _) in enumerate(open_):
                for flip_self, flip_other in ((False, False), (False, True), (True, False), (True, True)):
                    a = pts[0] if flip_self else pts[-1]
                    b = other[-1] if flip_other else other[0]
                    if math.dist(a, b) <= join_mm:
                        if flip_self:
                            pts.reverse()
                        pts += list(reversed(other) if flip_other else other)
                        del open_[k]
                        grew = True
                        break
                if grew:
                    break
        closed = len(pts) > 2 and math.dist(pts[0], pts[-1]) <= join_mm
        done.append((pts, closed, shape))
    return done


def _distance_to(points: list[fit.Pt], q: fit.Pt) -> float:
    best = math.inf
    for a, b in zip(points, points[1:]):
        dx, dy = b[0] - a[0], b[1] - a[1]
        L2 = dx * dx + dy * dy
        t = 0.0 if L2 == 0 else min(max(((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / L2, 0.0), 1.0)
        best = min(best, math.hypot(q[0] - a[0] - t * dx, q[1] - a[1] - t * dy))
    return best


def _nearest_index(points: list[fit.Pt], q: fit.Pt) -> tuple[int, fit.Pt]:
    """The segment (its first point's index) of `points` nearest to `q`, and the point on it."""
    best = (math.inf, 0, points[0])
    for k, (a, b) in enumerate(zip(points, points[1:])):
        dx, dy = b[0] - a[0], b[1] - a[1]
        L2 = dx * dx + dy * dy
        t = 0.0 if L2 == 0 else min(max(((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / L2, 0.0), 1.0)
        p = (a[0] + t * dx, a[1] + t * dy)
        if (d := math.dist(p, q)) < best[0]:
            best = (d, k, p)
    return best[1], best[2]


def _start_at(points: list[fit.Pt], closed: bool, q: fit.Pt) -> list[fit.Pt]:
    """A closed line's points from its point nearest `q` round (an open line stays as it is)."""
    pts = fit.clean(points, closed)
    if not closed:
        return pts
    k, p = _nearest_index(pts, q)
    ring = pts[:-1]
    return [p, *ring[k + 1:], *ring[: k + 1], p]


def _heading(piece: fit.Piece) -> float:
    return math.degrees(math.atan2(piece.direction[1], piece.direction[0])) % 360.0


def import_drawing(data: bytes, args: argparse.Namespace, source: str) -> writer.Imported:
    """The map of the drawing in `data`; Problem for anything that keeps it from being one."""
    d = svg.drawing(data)
    W, H, lw = d.width_mm, d.height_mm, args.line_width
    dark = [s for s in d.shapes if s.stroke is not None and _luminance(s.stroke) < 0.3]
    lines = [s for s in dark if abs(s.stroke_width_mm - lw) <= WIDTH_SLACK * lw]
    if not lines:
        widths = sorted({round(s.stroke_width_mm, 1) for s in dark if s.stroke_width_mm > 1})
        seen = f"; the dark strokes are {', '.join(f'{w:g}' for w in widths[-5:])} mm wide" if widths else ""
        raise Problem("I005", f"no dark stroke of about {lw:g} mm width: the course line was not found",
                      help=f"give --line-width with the line's width in mm{seen}")
    pieces: list[Chain] = []
    for s in lines:
        for pts, closed in paths.flatten(_geometry(data, s), s.matrix, FLATTEN_MM):
            if len(pts) > 1:
                pieces.append((pts, closed, s))
    chains = [c for c in _chains(pieces, lw / 2) if paths.length(c[0]) >= 5 * lw]
    if not chains:
        raise Problem("I005", f"the dark strokes of about {lw:g} mm width are all shorter than "
                      f"{5 * lw:g} mm: no course line", help="give --line-width with the line's width in mm")
    for pts, _, s in chains:
        for x, y in pts:
            if not (-0.5 <= x <= W + 0.5 and -0.5 <= y <= H + 0.5):
                raise Problem("I006", f"the course line leaves the {W:g} x {H:g} mm sheet at "
                              f"({x:.0f}, {y:.0f}) mm", s.line, s.column,
                              "enlarge the page to the drawing (Inkscape: Document Properties, "
                              "Resize to content)")
    chains.sort(key=lambda c: -paths.length(c[0]))
    main = chains[0]
    pair = _mirror(main, chains[1:], W, lw)
    courses = []
    if pair is None:
        start = args.start or main[0][0]
        courses.append(_course(args.side, main, start))
    else:
        left, right = sorted((main, pair), key=lambda c: sum(x for x, _ in c[0]) / len(c[0]))
        first = _course("l", left, args.start or left[0][0])
        x, y, h = first.start
        mirrored = (180.0 - h) % 360.0
        rpts = right[0]
        k, _ = _nearest_index(rpts, (W - x, y))
        a, b = rpts[k], rpts[min(k + 1, len(rpts) - 1)]
        if math.cos(math.radians(math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) - mirrored)) < 0:
            rpts = rpts[::-1]
        courses += [first, _course("r", (rpts, right[1], right[2]), (W - x, y))]
    mat, mat_hex, areas = _areas(data, d)
    lines_by_side = [(courses[0].side, (left if pair is not None else main)[0])]
    if pair is not None:
        lines_by_side.append(("r", right[0]))
    bands = _bands(data, d, lines_by_side, lw)
    name = args.name or _name(Path(args.out).stem)
    return writer.Imported(name, source, W, H, lw, courses, mat, bands + areas, mat_hex)


def _course(side: str, chain: Chain, start: fit.Pt) -> writer.CourseLine:
    pts, closed, shape = chain
    pts = _start_at(pts, closed, start)
    if not closed:
        k, p = _nearest_index(pts, start)
        pts = [p, *pts[k + 1:]] if k or p != pts[0] else pts
    pieces = fit.fit(pts, closed, FIT_MM)
    kink = fit.max_kink(pieces, closed)
    p0 = pieces[0]
    return writer.CourseLine(side, pieces, closed, (p0.start[0], p0.start[1], _heading(p0)),
                             max(1.0, math.ceil(kink + 0.5)))


def _mirror(main: Chain, others: list[Chain], W: float, lw: float) -> Chain | None:
    """The line among `others` that is `main` mirrored across the sheet's vertical centre line."""
    L = paths.length(main[0])
    for other in others:
        if abs(paths.length(other[0]) - L) > 0.02 * L:
            continue
        step = max(1, len(other[0]) // 40)
        if all(_distance_to(main[0], (W - x, y)) <= lw / 2 for x, y in other[0][::step]):
            return other
    return None


def _areas(data: bytes, d: svg.Drawing) -> tuple[str, str | None, list[writer.Area]]:
    """The mat's colour (in words, and as hex) and the coloured filled shapes (the mat left out)
    that lie wholly on the sheet."""
    filled = [s for s in d.shapes if s.fill is not None]
    rects = [(s, abs(float(_num(s, "width")) * float(_num(s, "height"))) * svg.scale_of(s.matrix) ** 2)
             for s in filled if s.tag == "rect"]
    mat_shape = max(rects, key=lambda r: r[1])[0] if rects else None
    mat, mat_hex = "", None
    if mat_shape is not None and mat_shape.fill is not None:
        mat_hex = _hex(mat_shape.fill)
        mat = f"{colour_name(mat_shape.fill)} ({mat_hex})"
    areas = []
    W, H = d.width_mm, d.height_mm

    def on_sheet(pts) -> bool:
        return all(0 <= x <= W and 0 <= y <= H for x, y in pts)

    for s in filled:
        assert s.fill is not None
        h, sat, v = colorsys.rgb_to_hsv(*s.fill)
        if s is mat_shape or sat < 0.25 or v < 0.15:
            continue
        name, hexed = colour_name(s.fill), _hex(s.fill)
        if s.tag in ("circle", "ellipse"):
            c = svg.apply(s.matrix, (_num(s, "cx"), _num(s, "cy")))
            r = (_num(s, "r") if s.tag == "circle" else math.sqrt(_num(s, "rx") * _num(s, "ry")))
            r *= svg.scale_of(s.matrix)
            if r > 0 and on_sheet([(c[0] - r, c[1] - r), (c[0] + r, c[1] + r)]):
                areas.append(writer.Area(name, hexed, "circle", center=c, radius=r, line=s.line))
            continue
        outlines = [sp for sp, _ in paths.flatten(_geometry(data, s), s.matrix, 0.5) if len(sp) >= 3]
        if not outlines:
            continue
        outline = max(outlines, key=lambda sp: abs(_shoelace(sp)))   # the outer one: holes are not kept
        if math.dist(outline[0], outline[-1]) < 1e-6:
            outline = outline[:-1]
        if len(outline) < 3 or abs(_shoelace(outline)) < 1.0 or not on_sheet(outline):
            continue
        m = s.matrix
        if s.tag == "rect" and m[1] == 0 and m[2] == 0 and not (s.attrs.get("rx") or s.attrs.get("ry")):
            xs, ys = [p[0] for p in outline], [p[1] for p in outline]
            areas.append(writer.Area(name, hexed, "rect", lo=(min(xs), min(ys)), hi=(max(xs), max(ys)),
                                     line=s.line))
        else:
            areas.append(writer.Area(name, hexed, "polygon", points=outline, line=s.line))
    return mat, mat_hex, areas


def _shoelace(pts: list[fit.Pt]) -> float:
    return 0.5 * sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(pts, pts[1:] + pts[:1]))


def _bands(data: bytes, d: svg.Drawing, lines: list[tuple[str, list[fit.Pt]]],
           lw: float) -> list[writer.Area]:
    """The wide strokes (at least three line widths) that run along a course's line, all of
    their points within half a line width of it: that course's band, in the stroke's colour.
    A band that would leave the sheet is left out."""
    out: list[writer.Area] = []
    W, H = d.width_mm, d.height_mm
    for s in d.shapes:
        if s.stroke is None or s.stroke_width_mm < 3 * lw:
            continue
        width = s.stroke_width_mm
        pts = [p for sp, _ in paths.flatten(_geometry(data, s), s.matrix, 0.5) for p in sp]
        if len(pts) < 2:
            continue
        probe = pts[:: max(1, len(pts) // 60)]
        for side, line in lines:
            if any(a.course == side for a in out):
                continue
            if not all(_distance_to(line, q) <= lw / 2 for q in probe):
                continue
            half = width / 2
            if all(half <= x <= W - half and half <= y <= H - half for x, y in line):
                out.append(writer.Area(colour_name(s.stroke), _hex(s.stroke), "band", course=side,
                                       width=width, line=s.line))
            break
    return out


def _num(s: svg.Shape, key: str) -> float:
    try:
        return paths.attr_length(s.attrs, key)
    except paths.ShapeError as exc:
        raise Problem("I004", f"<{s.tag} {key}>: {exc}", s.line, s.column) from None


def _name(stem: str) -> str:
    import re

    name = re.sub(r"[^A-Za-z0-9_.-]+", "-", stem).strip("-._")
    return name if name else "imported"
