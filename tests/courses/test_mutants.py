"""The mutation campaign of benchmarks/mutants.py keeps its contract, on a sample of ten mutants.

The full campaign takes minutes; these tests take its first ten mutants (the operators take turns,
so ten already span ten operators) and check what a reader of its report relies on: the list is
the same for a seed, every mutant is a new text, every mutant gets exactly one verdict and the
verdict agrees with its evidence, and the figures add up.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _campaign_module():
    """benchmarks/ is no package: load the script by its path, once."""
    if "mutants" in sys.modules:
        return sys.modules["mutants"]
    spec = importlib.util.spec_from_file_location("mutants", ROOT / "benchmarks" / "mutants.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["mutants"] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def mutants():
    return _campaign_module()


@pytest.fixture(scope="module")
def sample(mutants, tmp_path_factory):
    out = tmp_path_factory.mktemp("mutants") / "sample.json"
    assert mutants.main(["--limit", "10", "--json", str(out)]) == 0
    return json.loads(out.read_text(encoding="utf-8"))


def test_the_full_list_is_deterministic_distinct_and_large_enough(mutants):
    full = mutants.generate(seed=1, limit=0)
    assert len(full) >= 300
    assert [(m.id, m.text) for m in full[:50]] == [(m.id, m.text) for m in mutants.generate(1, 50)]
    originals = {(ROOT / p).read_text(encoding="utf-8") for p in (
        "courses/out_2010.aek", "courses/in_2010.aek", "courses/robot_2010.aek")}
    assert {m.file for m in full} == {"courses/out_2010.aek", "courses/in_2010.aek",
                                      "courses/robot_2010.aek"}
    texts = [m.text for m in full]
    assert len(set(texts)) == len(texts) and not originals & set(texts)
    # every operator has mutants on at least one file, and the first ten span ten operators
    assert {m.operator for m in full} == set(mutants.OPERATORS)
    assert len({m.operator for m in full[:10]}) == 10
    assert [m.text for m in mutants.generate(2, 10)] != texts[:10]  # another seed, another sample


def test_each_mutant_of_the_sample_gets_one_verdict_that_its_evidence_supports(sample):
    rows = sample["mutants"]
    assert len(rows) == 10 and sample["run_seed"] == 1 and sample["disturbance"] == "none"
    for row in rows:
        assert row["verdict"] in ("diagnosed", "harmless", "SILENT FAILURE")
        assert row["description"] and row["line"] >= 1
        if row["verdict"] == "diagnosed":
            assert row["codes"] and row["run"] is None  # no run once check or lint spoke
            continue
        assert not row["codes"]
        run = row["run"]
        finished = run["result"] == "finished" and run["in_garage"] is True
        assert finished == (row["verdict"] == "harmless")
        if not finished:  # what a reader needs to classify it: how and where it ended, the edit
            assert run["reason"] and run["block"] and row["diff"].startswith("---")


def test_the_figures_of_the_sample_add_up(sample):
    f = sample["figures"]
    assert f["total"] == 10 == f["diagnosed"] + f["harmless"] + f["silent"]
    verdicts = [r["verdict"] for r in sample["mutants"]]
    assert f["silent"] == verdicts.count("SILENT FAILURE")
    assert f["diagnosed"] == verdicts.count("diagnosed")


def test_the_printed_report_carries_the_figures_and_a_row_per_silent_failure(mutants, sample):
    outcomes = mutants.campaign(mutants.generate(1, 10))
    assert [o.mutant.id for o in outcomes] == [r["id"] for r in sample["mutants"]]
    text = mutants.render(outcomes, seed=1)
    f = mutants.figures(outcomes)
    assert f == sample["figures"]  # the same verdicts the second time: the runs are deterministic
    head = dict(line.split(":", 1) for line in text.splitlines()[1:5])
    assert {k: int(v) for k, v in head.items()} == {
        "mutants total": f["total"], "diagnosed": f["diagnosed"], "harmless": f["harmless"],
        "silent failures": f["silent"]}
    silent = [r["id"] for r in sample["mutants"] if r["verdict"] == "SILENT FAILURE"]
    assert all(f"| {i} |" in text for i in silent)
