"""The strategy's state machine: sections as clusters, blocks and decisions as nodes, each way
out of a block as an edge labelled with the end condition (or decision case) that takes it.

`build_graph` makes the model from the compiled plan; `to_mermaid`, `to_dot` and `to_svg` print
it. The SVG uses a simple layered layout computed here (sections in columns by their longest path
from the start, blocks stacked in order), so nothing needs graphviz.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .. import plan as P


@dataclass
class Node:
    id: str
    kind: str                 # start, block, decision, finish, abort
    label: str
    sub: str = ""             # second line: the method, for a block
    section: str | None = None
    block: int | None = None  # plan item index


@dataclass
class Edge:
    src: str
    dst: str
    labels: list[str] = field(default_factory=list)

    @property
    def label(self) -> str:
        return " / ".join(self.labels)


@dataclass
class Graph:
    name: str
    sections: list[str]
    nodes: dict[str, Node]
    edges: list[Edge]


def method_text(b: P.Block) -> str:
    """`trace left`, `navigate to (1050, 2250)`, `turn to 10°`, `scan right`, ..."""
    return b.method.label


def node_text(b: P.Block) -> str:
    """The method, and a speed ramp when the block has one (the graph shows no other speed: a
    ramp shapes what the block does, as its method does)."""
    if b.ramp is None:
        return method_text(b)
    r = b.ramp
    over = f"{r.over:g} mm" if r.by == "distance" else f"{r.over / 1000.0:g} s"
    return f"{method_text(b)}, speed {getattr(b.method, 'speed', 0.0):g} → {r.to:g} over {over}"


def expr_text(e: P.Expr, parent: int = 0) -> str:
    """A plan expression, as the language writes it, with the parentheses its meaning needs."""
    if isinstance(e, P.Obs):
        return e.name
    if isinstance(e, P.Not):
        rank, body = 3, f"not {expr_text(e.operand, 3)}"
    else:
        rank, word = (1, "or") if isinstance(e, P.Or) else (2, "and")
        body = f"{expr_text(e.left, rank)} {word} {expr_text(e.right, rank + 1)}"
    return f"({body})" if rank < parent else body


def _past_exits(plan: P.Plan, t: P.Branch, memo: dict[int, P.Branch]) -> P.Branch:
    """Where a branch really goes: past the `finish`, `abort` and `next` statements it lands on.

    Why: ``memo`` keeps the answer for every statement passed, so that many branches into a long
    run of statements (sections that only say `next`) walk it once, not once per branch."""
    passed: list[int] = []
    seen = 0
    while t.index >= 0 and seen < len(plan.items):
        if t.index in memo:
            t = memo[t.index]
            break
        item = plan.items[t.index]
        if not isinstance(item, P.Exit):
            break
        passed.append(t.index)
        t, seen = item.branch, seen + 1
    else:
        if t.index >= 0:
            return t  # the walk gave up (statements that lead round): remember nothing
    memo.update((i, t) for i in passed)
    return t


def nodes_by_section(g: Graph) -> dict[str | None, list[Node]]:
    """The nodes of each section (None: of none), in the graph's order.

    Why: grouped once, so that printing or laying out thousands of sections does not search
    all the nodes for each section."""
    out: dict[str | None, list[Node]] = {}
    for n in g.nodes.values():
        out.setdefault(n.section, []).append(n)
    return out


def build_graph(plan: P.Plan) -> Graph:
    nodes: dict[str, Node] = {"start": Node("start", "start", "start")}
    edges: dict[tuple[str, str], Edge] = {}
    aborts: dict[str | None, str] = {}
    sections = list(dict.fromkeys(i.section for i in plan.items)) or list(plan.sections)
    for item in plan.items:
        if isinstance(item, P.Block):
            nodes[f"n{item.index}"] = Node(f"n{item.index}", "block", item.name, node_text(item),
                                           item.section, item.index)
        elif isinstance(item, P.Decision):
            nodes[f"n{item.index}"] = Node(f"n{item.index}", "decision", item.name, "decide",
                                           item.section, item.index)

    through: dict[int, P.Branch] = {}

    def resolve(t: P.Branch, section: str | None) -> str:
        t = _past_exits(plan, t, through)
        if t.index == P.FINISH:
            nodes.setdefault("finish", Node("finish", "finish", "finish"))
            return "finish"
        if t.index == P.ABORT:
            if t.reason not in aborts:
                aborts[t.reason] = f"a{len(aborts)}"
                nodes[aborts[t.reason]] = Node(aborts[t.reason], "abort", "abort", t.reason or "",
                                               section)
            return aborts[t.reason]
        return f"n{t.index}"

    def add(src: str, t: P.Branch, label: str, section: str | None) -> None:
        dst = resolve(t, section)
        edges.setdefault((src, dst), Edge(src, dst)).labels.append(label)

    add("start", plan.start, "", None)
    for item in plan.items:
        src = f"n{item.index}"
        if isinstance(item, P.Block):
            plain = [c.text for c in item.conditions if c.branch is None]
            if item.method.ends_itself:
                plain.append("heading reached")
            for c in item.conditions:
                if c.branch is not None:
                    add(src, c.branch, c.text, item.section)
            if plain or not item.conditions:
                add(src, item.next, " or ".join(plain), item.section)
        elif isinstance(item, P.Decision):
            for case in item.cases:
                add(src, case.branch, expr_text(case.when), item.section)
            add(src, item.otherwise, "otherwise", item.section)
    for e in edges.values():
        e.labels = [lab for lab in e.labels if lab] or []
    return Graph(plan.name, sections, nodes, list(edges.values()))


# ---- mermaid and dot ---------------------------------------------------------------------------

def _mermaid_text(text: str) -> str:
    """Text inside a quoted mermaid label: entity codes for the characters mermaid reads."""
    out = text.replace("#", "#35;").replace("&", "#amp;").replace('"', "#quot;")
    return out.replace("<", "#lt;").replace(">", "#gt;").replace("|", "#124;")


def _node_caption(n: Node) -> list[str]:
    if n.kind == "abort":
        return ["abort", n.sub] if n.sub else ["abort"]
    return [n.label, n.sub] if n.sub and n.kind == "block" else [n.label]


def to_mermaid(g: Graph) -> str:
    shape = {"start": ('(("', '"))'), "finish": ('(("', '"))'), "abort": ('(["', '"])'),
             "decision": ('{{"', '"}}'), "block": ('["', '"]')}

    def node(n: Node) -> str:
        a, b = shape[n.kind]
        return f"{n.id}{a}{'<br>'.join(_mermaid_text(t) for t in _node_caption(n))}{b}"

    out = [f"%% state machine of {_mermaid_text(g.name)}", "flowchart LR"]
    members = nodes_by_section(g)
    for k, sec in enumerate(g.sections):
        out.append(f'  subgraph s{k}["{_mermaid_text(sec)}"]')
        out += [f"    {node(n)}" for n in members.get(sec, []) if n.kind != "abort"]
        out.append("  end")
    out += [f"  {node(n)}" for n in g.nodes.values() if n.section is None or n.kind == "abort"]
    for e in g.edges:
        label = "<br>".join(_mermaid_text(t) for t in e.labels)
        out.append(f'  {e.src} -->|"{label}"| {e.dst}' if label else f"  {e.src} --> {e.dst}")
    out += ["  classDef abort fill:#fde2e1,stroke:#c0392b",
            "  classDef finish fill:#e3f4e1,stroke:#2e7d32"]
    if ids := [n.id for n in g.nodes.values() if n.kind == "abort"]:
        out.append(f"  class {','.join(ids)} abort")
    if "finish" in g.nodes:
        out.append("  class finish finish")
    return "\n".join(out) + "\n"


def _dot_text(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(g: Graph) -> str:
    shape = {"start": "circle", "finish": "doublecircle", "abort": "box", "decision": "hexagon",
             "block": "box"}

    def node(n: Node) -> str:
        style = ', style="rounded,filled", fillcolor="#fde2e1"' if n.kind == "abort" else (
            ', style=rounded' if n.kind == "block" else "")
        return (f"{_dot_text(n.id)} [label={_dot_text(chr(10).join(_node_caption(n)))}, "
                f"shape={shape[n.kind]}{style}];")

    out = [f"digraph {_dot_text(g.name)} {{", "  rankdir=LR;",
           '  graph [fontname="sans-serif"]; node [fontname="sans-serif", fontsize=11];',
           '  edge [fontname="sans-serif", fontsize=9];']
    members = nodes_by_section(g)
    for k, sec in enumerate(g.sections):
        out.append(f"  subgraph {_dot_text(f'cluster_{k}')} {{")
        out.append(f"    label={_dot_text(sec)};")
        out += [f"    {node(n)}" for n in members.get(sec, []) if n.kind != "abort"]
        out.append("  }")
    out += [f"  {node(n)}" for n in g.nodes.values() if n.section is None or n.kind == "abort"]
    for e in g.edges:
        label = f" [label={_dot_text(chr(10).join(e.labels))}]" if e.labels else ""
        out.append(f"  {_dot_text(e.src)} -> {_dot_text(e.dst)}{label};")
    out.append("}")
    return "\n".join(out) + "\n"
