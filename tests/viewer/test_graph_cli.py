"""`aek graph` outputs and the errors of `aek view` and `aek graph`, without a browser."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from viewer_helpers import IN_STRATEGY, ROOT

from aekrunner import plan as P
from aekrunner.cli import main
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.load import load
from aekrunner.dsl.text import quote
from aekrunner.viewer.graph import build_graph, to_dot, to_mermaid
from aekrunner.viewer.graphsvg import to_svg

SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def in_plan() -> P.Plan:
    return compile_plan(load(str(IN_STRATEGY)).checked)


def decision_and_back(plan: P.Plan) -> tuple[int, int]:
    """Node numbers of the enigma decision and of the first block of the route it takes when it
    sees both partitions."""
    dec = next(k for k, i in enumerate(plan.items) if isinstance(i, P.Decision))
    back = next(k for k, i in enumerate(plan.items) if i.section == "route_back")
    return dec, back


def branch_labels(plan: P.Plan) -> list[str]:
    return [c.text for i in plan.items if isinstance(i, P.Block) for c in i.conditions if c.branch]


def test_every_format_has_every_section_block_and_branch(in_plan, capsys):
    names = [i.name for i in in_plan.items if isinstance(i, (P.Block, P.Decision))]
    for fmt in ("mermaid", "dot", "svg"):
        assert main(["graph", str(IN_STRATEGY), "--format", fmt]) == 0
        out = capsys.readouterr().out
        text = "".join(ET.fromstring(out).itertext()) if fmt == "svg" else out
        for name in names + list(dict.fromkeys(i.section for i in in_plan.items)) + branch_labels(in_plan):
            assert name in text, (fmt, name)
        assert "p2 and p3" in text and "otherwise" in text and "finish" in text


def test_mermaid_edges_carry_their_conditions(in_plan):
    out = to_mermaid(build_graph(in_plan))
    assert out.splitlines()[1] == "flowchart LR"
    assert re.search(r'^  n0 -->\|"time 20 s"\| a\d+$', out, re.M)
    dec, back = decision_and_back(in_plan)
    assert re.search(rf'^  n{dec} -->\|"p2 and p3"\| n{back}$', out, re.M)
    assert out.count("subgraph ") == len(set(i.section for i in in_plan.items))


def test_dot_is_one_digraph_with_a_cluster_per_section(in_plan):
    out = to_dot(build_graph(in_plan))
    assert out.startswith('digraph "AEK Runner IN 2010" {') and out.rstrip().endswith("}")
    assert out.count("subgraph \"cluster_") == len(set(i.section for i in in_plan.items))
    dec, back = decision_and_back(in_plan)
    assert f'"n{dec}" -> "n{back}" [label="p2 and p3"];' in out


def test_svg_nodes_for_blocks_and_edges_for_branches(in_plan):
    root = ET.fromstring(to_svg(build_graph(in_plan)))
    blocks = [g for g in root.iter(f"{SVG}g") if "block" in g.get("class", "").split()]
    assert sorted(int(g.get("data-block")) for g in blocks) == \
        [i.index for i in in_plan.items if isinstance(i, P.Block)]
    edges = [g for g in root.iter(f"{SVG}g") if g.get("class", "").startswith("edge") and g.get("data-src")]
    labels = {g.get("data-label") for g in edges}
    for text in branch_labels(in_plan):
        assert any(text in label for label in labels), text


def test_graph_writes_a_file(tmp_path):
    out = tmp_path / "g.dot"
    assert main(["graph", str(IN_STRATEGY), "--format", "dot", "--out", str(out)]) == 0
    assert out.read_text(encoding="utf-8").startswith("digraph")


NAMES = st.text(st.sampled_from(list('ab<>&"\'#|;\\ 衝立確認ガレージ{}[]()%')), min_size=1, max_size=12)


@settings(max_examples=40, deadline=None)
@given(block=NAMES, strategy=NAMES)
def test_names_are_escaped_in_every_output(block, strategy):
    source = (f"strategy {quote(strategy)}\ncourse etrobo2010 in\nsection a {{\n"
              f"  block {quote(block)} straight {{\n    speed 30\n"
              f"    until time 1 s -> abort {quote(block)}\n"
              "  }\n}\n")
    loaded = load("<prop>", source)
    assert loaded.ok, loaded.diagnostics
    plan = compile_plan(loaded.checked)
    name = plan.items[0].name
    g = build_graph(plan)
    svg = ET.fromstring(to_svg(g))
    node = next(e for e in svg.iter(f"{SVG}g") if e.get("data-block") == "0")
    assert name in "".join(node.itertext())
    assert svg.get("aria-label") == f"state machine of {plan.name}"
    mermaid = to_mermaid(g)
    caption = re.search(r'^    n0\["(.*)"\]$', mermaid, re.M).group(1)
    assert '"' not in caption and "<" not in caption.replace("<br>", "")
    decoded = caption.split("<br>")[0]
    for code, ch in (("#lt;", "<"), ("#gt;", ">"), ("#124;", "|"), ("#quot;", '"'), ("#amp;", "&"),
                     ("#35;", "#")):
        decoded = decoded.replace(code, ch)
    assert decoded == name
    dot = to_dot(g)
    label = re.search(r'^    "n0" \[label="((?:[^"\\]|\\.)*)"', dot, re.M).group(1)
    assert re.sub(r"\\(.)", r"\1", label.split("\\n")[0]) == name


@settings(max_examples=15, deadline=None)
@given(block=NAMES)
def test_names_are_escaped_in_the_page(block):
    from html.parser import HTMLParser

    from aekrunner.sim.maps import builtin_map
    from aekrunner.viewer.page import build_page

    source = (f'strategy "s"\ncourse etrobo2010 in\nsection a {{\n  block {quote(block)} straight {{\n'
              "    speed 30\n    until time 1 s\n  }\n}\n")
    loaded = load("<prop>", source)
    plan = compile_plan(loaded.checked)
    html = build_page(builtin_map("etrobo2010"), "in", plan=plan)

    class Cells(HTMLParser):
        def __init__(self):
            super().__init__()
            self.names, self.inside, self.script = [], False, ""

        def handle_starttag(self, tag, attrs):
            self.inside = tag == "td" and ("class", "name") in attrs
            self.in_data = tag == "script" and ("id", "aek-data") in attrs

        def handle_data(self, data):
            if self.inside:
                self.names.append(data)
            if getattr(self, "in_data", False):
                self.script += data

        def handle_endtag(self, tag):
            self.inside = self.in_data = False

    cells = Cells()
    cells.feed(html)
    assert "".join(cells.names) == plan.items[0].name
    assert json.loads(cells.script)["blocks"]["0"]["name"] == plan.items[0].name


# ---- the CLI ----------------------------------------------------------------------------------

BAD = 'strategy "bad"\ncourse etrobo2010 in\nsection a {\n  block "x" straight {\n    speed 30\n  }\n}\n'


def aek(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    env_path = str(ROOT)
    return subprocess.run([sys.executable, "-m", "aekrunner.cli", *args], capture_output=True, text=True,
                          cwd=cwd, env={"PYTHONPATH": env_path, "PATH": "/usr/bin:/bin"})


@pytest.mark.parametrize("command", ["view", "graph"])
def test_a_missing_file_is_exit_2_without_a_traceback(command, tmp_path):
    r = aek(command, str(tmp_path / "nosuch.aek"))
    assert r.returncode == 2
    assert "no such file" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("command", ["view", "graph"])
def test_a_strategy_with_errors_is_exit_1_with_its_diagnostics(command, tmp_path):
    bad = tmp_path / "bad.aek"
    bad.write_text(BAD, encoding="utf-8")
    r = aek(command, str(bad), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert r.returncode == 1
    assert "E502" in r.stderr and f"aek {command}: {bad} has errors" in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "out").exists()


def test_view_usage_errors_are_exit_2(tmp_path):
    r = aek("view", str(tmp_path))
    assert r.returncode == 2 and "not a run directory: summary.json is missing" in r.stderr
    r = aek("view", str(IN_STRATEGY), "--map", "nosuch")  # a missing map is an error, not usage
    assert r.returncode == 1 and "error[E601]: no built-in map `nosuch`" in r.stderr
    r = aek("graph", str(IN_STRATEGY), "--format", "png")
    assert r.returncode == 2 and "invalid choice" in r.stderr
    r = aek("view", str(IN_STRATEGY), "--out", str(tmp_path / "no" / "dir" / "v.html"))
    assert r.returncode == 2 and "cannot write" in r.stderr and "Traceback" not in r.stderr


def test_view_of_a_strategy_and_of_the_map_alone(tmp_path, capsys):
    assert main(["view", str(IN_STRATEGY), "--out", str(tmp_path / "s.html")]) == 0
    page = (tmp_path / "s.html").read_text(encoding="utf-8")
    assert 'id="layer-shapes"' in page and 'id="graph-svg"' in page and 'id="slider"' not in page
    assert capsys.readouterr().out == f"wrote {tmp_path / 's.html'}\n"
    assert main(["view", "--course", "out", "--out", "-"]) == 0
    alone = capsys.readouterr().out
    assert alone.startswith("<!DOCTYPE html>") and 'id="layer-shapes"' not in alone
    assert 'class="line chosen" data-course="out"' in alone


def test_the_page_is_self_contained(page_file):
    html = page_file.read_text(encoding="utf-8")
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", html)
    assert "<link" not in html and "<script src" not in html
    assert html.count("<svg") >= 2


def _hostile_copy(run_dir: Path, tmp_path: Path, **summary_changes) -> Path:
    """A run directory as someone else could send it: its summary.json naming any file."""
    summary = json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
    summary.update(summary_changes)
    copy = tmp_path / "sent"
    copy.mkdir()
    for name in ("trace.csv", "events.jsonl"):
        (copy / name).write_bytes((run_dir / name).read_bytes())
    (copy / "summary.json").write_text(json.dumps(summary, ensure_ascii=False), encoding="utf-8")
    return copy


def test_view_prints_nothing_of_a_file_that_a_sent_summary_names(run_dir, tmp_path):
    secret = tmp_path / "passwd"
    secret.write_text("root:x:0:0:root:/root:/bin/bash\n", encoding="utf-8")
    r = aek("view", str(_hostile_copy(run_dir, tmp_path, strategy_file=str(secret))))
    assert r.returncode == 2 and "not the run's strategy" in r.stderr, r.stderr
    assert "root:x" not in r.stderr + r.stdout and "Traceback" not in r.stderr


def test_view_reads_no_map_that_is_not_the_run_s_own(run_dir, tmp_path):
    secret = tmp_path / "credentials.toml"
    secret.write_text('token = "hunter2"\n', encoding="utf-8")
    sent = _hostile_copy(run_dir, tmp_path, map_file=str(secret), map_sha256="0" * 64)
    r = aek("view", str(sent))
    assert r.returncode == 2 and "pass the map with --map" in r.stderr, r.stderr
    assert "hunter2" not in r.stderr + r.stdout and "token" not in r.stderr
    summary = json.loads((sent / "summary.json").read_text(encoding="utf-8"))
    del summary["map_sha256"]  # a summary without the digest: not trusted either
    (sent / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
    r = aek("view", str(sent))
    assert r.returncode == 2 and "hunter2" not in r.stderr + r.stdout


def test_view_of_a_run_finds_its_strategy_and_warns_when_it_changed(run_dir, tmp_path):
    summary = json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
    assert summary["strategy_file"] == str(IN_STRATEGY)
    assert summary["map_file"] is None and summary["map_sha256"] is None
    assert len(summary["strategy_sha256"]) == 64
    copy = tmp_path / "run"
    copy.mkdir()
    for name in ("trace.csv", "events.jsonl"):
        (copy / name).write_bytes((run_dir / name).read_bytes())
    changed = tmp_path / "in.aek"
    (tmp_path / "robot_2010.aek").write_bytes((IN_STRATEGY.parent / "robot_2010.aek").read_bytes())
    changed.write_text(IN_STRATEGY.read_text(encoding="utf-8").replace("左直線", "左の直線"),
                       encoding="utf-8")
    summary["strategy_file"] = str(changed)
    (copy / "summary.json").write_text(json.dumps(summary, ensure_ascii=False), encoding="utf-8")
    r = aek("view", str(copy))
    assert r.returncode == 0, r.stderr
    assert "has changed since the run" in r.stderr and "start.左直線" in r.stderr
    assert (copy / "view.html").is_file()
    del summary["strategy_file"]
    (copy / "summary.json").write_text(json.dumps(summary, ensure_ascii=False), encoding="utf-8")
    r = aek("view", str(copy))
    assert r.returncode == 2 and "--strategy FILE" in r.stderr
    assert aek("view", str(copy), "--strategy", str(IN_STRATEGY)).returncode == 0
    r = aek("view", str(copy), "--strategy", str(IN_STRATEGY), "--course", "out")
    assert r.returncode == 2 and "on the IN course" in r.stderr


@pytest.mark.parametrize(("summary", "message"), [
    ("[]", "summary.json: not a JSON object (found an array)"),
    ("null", "summary.json: not a JSON object (found null)"),
    ('{"strategy_file": 5}', "summary.json: `strategy_file` has the wrong type (a number)"),
    ('{"course": [], "corrections": []}', "summary.json: `course` has the wrong type (an array)"),
    ('{"corrections": [1]}', "summary.json: `corrections` holds a malformed entry"),
    ("[" * 100_000 + "]" * 100_000, "its JSON is nested too deeply"),
])
def test_a_malformed_summary_is_a_clear_error(run_dir, tmp_path, summary, message):
    sent = _hostile_copy(run_dir, tmp_path)
    (sent / "summary.json").write_text(summary, encoding="utf-8")
    r = aek("view", str(sent), "--strategy", str(IN_STRATEGY))
    assert r.returncode == 2 and message in r.stderr and "internal error" not in r.stderr, r.stderr


def test_a_header_only_trace_or_a_bad_event_is_a_clear_error(run_dir, tmp_path):
    sent = _hostile_copy(run_dir, tmp_path)
    trace = (sent / "trace.csv").read_text(encoding="utf-8")
    (sent / "trace.csv").write_text(trace.splitlines()[0] + "\n", encoding="utf-8")
    r = aek("view", str(sent))
    assert r.returncode == 2 and "trace.csv: a header but no rows" in r.stderr, r.stderr
    (sent / "trace.csv").write_text(trace, encoding="utf-8")
    (sent / "events.jsonl").write_text("[1, 2]\n", encoding="utf-8")
    r = aek("view", str(sent))
    assert r.returncode == 2 and "events.jsonl:1: not a JSON object" in r.stderr, r.stderr


def test_view_of_a_run_folder_whose_name_is_not_utf8(run_dir, tmp_path):
    import os
    import shutil

    odd = Path(os.fsdecode(bytes(tmp_path) + b"/run-\xff"))
    shutil.copytree(run_dir, odd)
    r = subprocess.run([sys.executable, "-m", "aekrunner.cli", "view", os.fsencode(odd)],
                       capture_output=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert (odd / "view.html").is_file()
