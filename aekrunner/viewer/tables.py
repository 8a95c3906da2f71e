"""The blocks as tables, one per section: what each block does and how it ends, as the seed's
block diagrams list them, with the run's visits when there is a run."""

from __future__ import annotations

from .. import plan as P
from .graph import expr_text, method_text
from .rundata import Run
from .svg import esc, num


def _target(t: P.Branch, plan: P.Plan) -> str:
    if t.label and t.label != "next":
        return t.label
    if t.index == P.FINISH:
        return "finish"
    if t.index == P.ABORT:
        return "abort"
    item = plan.items[t.index]
    return f"{item.section}.{getattr(item, 'name', 'finish')}"


def _cells(item, plan: P.Plan) -> list[str]:
    """method, speed, gains, offset, target, ends, corrections (escaped HTML)."""
    if isinstance(item, P.Decision):
        ends = [f"when {esc(expr_text(c.when))} → {esc(_target(c.branch, plan))}" for c in item.cases]
        ends.append(f"otherwise → {esc(_target(item.otherwise, plan))}")
        return ["decide", "", "", "", "", "<br>".join(ends), ""]
    if isinstance(item, P.Exit):
        return [esc(item.branch.label), "", "", "", "", "", ""]
    m = item.method
    method = esc(method_text(item))
    extra = [f"tolerance {num(m.tolerance_deg)}°"] if isinstance(m, P.Turn) else []
    if isinstance(m, P.Scan):
        extra += [f"range {num(m.range_mm)} mm"]
        extra += [f"detect {esc(w.name)} {num(w.from_deg)}°..{num(w.to_deg)}°" for w in m.detect]
    if extra:
        method += '<div class="extra">' + ", ".join(extra) + "</div>"
    gains = ""
    p, i, d = (getattr(m, k, None) for k in ("p", "i", "d"))
    if p is not None:
        gains = f"P {p:g}, I {i:g}, D {d or 0:g}" if i else f"P {p:g}, D {d or 0:g}"
    ends = []
    for c in item.conditions:
        where = _target(c.branch, plan) if c.branch is not None else f"next: {_target(item.next, plan)}"
        ends.append(f"{esc(c.text)} → {esc(where)}")
    if m.ends_itself:
        ends.append(f"heading reached → next: {esc(_target(item.next, plan))}")
    target = f"{m.target:g}" if isinstance(m, P.Trace) else ""
    speed = getattr(m, "speed", None)
    shown = f"{speed:g}" if speed is not None else ""
    if item.ramp is not None:
        r = item.ramp
        over = f"{num(r.over)} mm" if r.by == "distance" else f"{num(r.over / 1000.0)} s"
        shown += f" → {r.to:g} over {over}"
    return [method, shown, gains,
            f"{item.pwm_offset:g}" if item.pwm_offset else "", target, "<br>".join(ends),
            esc(", ".join(item.corrections))]


def _by_section(plan: P.Plan) -> dict[str, list[P.Item]]:
    """The plan's items of each section, sections in the order they first appear.

    Why: grouped once, so that thousands of sections do not each search all the items."""
    out: dict[str, list[P.Item]] = {}
    for item in plan.items:
        out.setdefault(item.section, []).append(item)
    return out


def tables_html(plan: P.Plan, run: Run | None) -> str:
    visits: dict[int, list[str]] = {}
    if run is not None:
        for v in run.visits:
            visits.setdefault(v.block, []).append(
                f"{v.t0 / 1000:.2f}–{v.t1 / 1000:.2f} s: {esc(v.fired)}")
        decisions = {(i.section, i.name): i.index for i in plan.items if isinstance(i, P.Decision)}
        for ev in run.events:
            if ev.get("type") == "decision" and (ev.get("section"), ev.get("name")) in decisions:
                visits.setdefault(decisions[(ev["section"], ev["name"])], []).append(
                    f"{ev['t_ms'] / 1000:.2f} s: → {esc(ev.get('to', ''))}")
    head = ("<tr><th>#</th><th>block</th><th>method</th><th>speed</th><th>gains</th><th>offset</th>"
            "<th>light target</th><th>ends when → goes to</th><th>corrections</th>"
            + ("<th>in the run</th>" if run is not None else "") + "</tr>")
    out = []
    for section, items in _by_section(plan).items():
        out.append(f'<h3>section {esc(section)}</h3>')
        out.append(f'<table class="blocks" data-section="{esc(section)}"><thead>{head}</thead><tbody>')
        for item in items:
            name = esc(getattr(item, "name", ""))
            kind = type(item).__name__.lower()
            cells = "".join(f"<td>{c}</td>" for c in _cells(item, plan))
            ran = ""
            if run is not None:
                ran = "<td>" + ("<br>".join(visits.get(item.index, [])) or "not run") + "</td>"
            clickable = ' tabindex="0"' if kind == "block" else ""
            out.append(f'<tr class="row-{kind}{" block-row" if kind == "block" else ""}" '
                       f'data-block="{item.index}"{clickable}><td>{item.index}</td><td class="name">{name}'
                       f"</td>{cells}{ran}</tr>")
        out.append("</tbody></table>")
    return "\n".join(out)
