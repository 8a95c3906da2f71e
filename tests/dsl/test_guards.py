"""Shared guards: an `until` in `defaults` ends every block of its scope, after the block's own.

What is checked: the order the plan tests the conditions in (the block's own, the section's
guard, the strategy's), which shared `time` or `distance` a nearer guard replaces, the branches
a top-level guard may take, that lint and fmt see the guards, and a dry run that one ends.
"""

from __future__ import annotations

from dsl_helpers import check_text, codes
from hypothesis import given, settings
from hypothesis import strategies as st

from aekrunner import plan as P
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.fmt import format_strategy
from aekrunner.dsl.lint import lint_loaded

LIGHT = "light {\n  white 420\n  black 780\n}\n"


def ends(body: str) -> dict[str, list[str]]:
    """Block name -> its end conditions as the plan tests them, each as `text -> where`."""
    loaded = check_text(body)
    assert loaded.ok, loaded.diagnostics
    plan = compile_plan(loaded.checked)
    out: dict[str, list[str]] = {}
    for item in plan.items:
        if isinstance(item, P.Block):
            out[item.name] = [c.text + ("" if c.branch is None else f" -> {c.branch.label}")
                              for c in item.conditions]
    return out


GUARDED = LIGHT + '''
defaults {
  pd     0.8 20.0
  target 50 %
  until time 20 s -> abort "lost"
}

section start {
  block "a" trace left {
    speed 50
    until distance 500 mm
  }
  defaults {
    until distance 3 m -> abort "too far"
  }
  block "b" trace left {
    speed 50
    until {
      color black
      time 40 s -> abort "slow"
    }
  }
  block "c" stop {
    until time 1 s -> finish
  }
}
'''


def test_the_blocks_own_come_first_then_the_sections_guard_then_the_strategys():
    got = ends(GUARDED)
    assert got["a"] == ["distance 500 mm", 'time 20 s -> abort "lost"']
    # its own time guard replaces the strategy's; the section's distance is added
    assert got["b"] == ["color black", 'time 40 s -> abort "slow"', 'distance 3 m -> abort "too far"']
    # `time 1 s -> finish` branches too: it replaces the shared time (which could not fire first)
    assert got["c"] == ["time 1 s -> finish", 'distance 3 m -> abort "too far"']


def test_a_goal_of_the_same_kind_does_not_drop_a_shared_guard():
    body = LIGHT + '''
    section start {
      defaults {
        until distance 3 m -> abort "too far"
      }
      block "a" straight {
        speed 30
        until distance 500 mm
      }
    }
    '''
    assert ends(body)["a"] == ["distance 500 mm", 'distance 3 m -> abort "too far"']


def test_a_sections_guard_replaces_the_strategys_of_the_same_kind():
    body = LIGHT + '''
    defaults {
      until {
        time 20 s -> abort "lost"
        distance 9 m -> abort "far"
      }
    }
    section slow {
      defaults {
        until time 60 s -> abort "slow section"
      }
      block "a" straight {
        speed 10
        until distance 500 mm
      }
    }
    '''
    assert ends(body)["a"] == ["distance 500 mm", 'time 60 s -> abort "slow section"',
                               'distance 9 m -> abort "far"']


def test_a_top_level_guard_branches_to_a_place_that_is_the_same_from_every_section():
    body = '''
    defaults {
      until time 20 s -> %s
    }
    section start {
      block "a" straight {
        speed 30
        until distance 500 mm -> recover
      }
    }
    section recover {
      block "r" stop {
        until time 1 s -> finish
      }
    }
    '''
    for fine in ("abort", "finish", "recover", 'recover."r"'):
        assert check_text(body % fine).ok, fine
    for wrong, at in (('"r"', "block `r`"), ("next", "`-> next`")):
        loaded = check_text(body % wrong)
        assert codes(loaded) == ["E503"]
        (d,) = loaded.diagnostics
        assert d.span.line == 4 and at in d.summary and "a top-level `defaults`" in d.summary
    # in a section's `defaults`, a block of that section is meant
    inside = body.replace("defaults {\n      until time 20 s -> %s\n    }\n", "")
    inside = inside.replace('section start {\n', 'section start {\n  defaults {\n'
                            '    until time 20 s -> "a"\n  }\n')
    assert check_text(inside).ok


def test_lint_counts_the_guard_among_the_ends_and_fmt_keeps_it():
    loaded = check_text(GUARDED)
    findings = [d.code for d in lint_loaded(loaded)]
    assert "L001" not in findings and "L024" not in findings
    assert loaded.strategy is not None
    again = format_strategy(loaded.strategy)
    assert "until distance 3 m -> abort \"too far\"" in again
    assert format_strategy(check_text(again, header=False).strategy) == again


def test_a_block_that_only_waits_is_ended_by_the_shared_guard():
    """L001 knows a block that may wait for ever; with the guard in force it cannot."""
    body = LIGHT + '''
    section start {
      block "待つ" stop {
        until color gray
      }
    }
    '''
    assert "L001" in [d.code for d in lint_loaded(check_text(body))]
    guarded = body.replace("section start {\n", "section start {\n  defaults {\n"
                                                 '    until time 2 s -> abort "waited"\n  }\n')
    assert "L001" not in [d.code for d in lint_loaded(check_text(guarded))]


def test_the_guard_ends_a_dry_run():
    from aekrunner.run.dryrun import dry_run

    body = LIGHT + '''
    defaults {
      until time 2 s -> abort "the shared guard"
    }
    section start {
      block "待つ" stop {
        until color gray
      }
    }
    '''
    summary = dry_run(check_text(body), seed=1, disturbance="none").summary
    assert summary["result"] == "aborted" and summary["reason"] == "the shared guard"
    assert 1.9 <= summary["sim_time_s"] <= 2.1


OWN = ["distance 500 mm", "time 5 s", "time 9 s -> abort \"o\"", "distance 2 m -> abort \"o\"",
       "color black", "time 3 s -> finish"]
SHARED = ["time 20 s -> abort \"s\"", "distance 3 m -> abort \"s\"", "color gray for 2"]


def _model(own: list[str], shared: list[list[str]]) -> list[str]:
    """The rule of docs/language.md §4.7, written out again: own first, then each shared guard,
    nearest first, less a `time` or `distance` guard of a kind a nearer guard has."""
    def guard(c: str) -> str | None:
        kind = c.split()[0]
        return kind if kind in ("time", "distance") and "->" in c else None

    out = list(own)
    for level in shared:
        kinds = {guard(c) for c in out} - {None}
        out += [c for c in level if guard(c) is None or guard(c) not in kinds]
    return out


@given(own=st.lists(st.sampled_from(OWN), min_size=1, max_size=3, unique=True),
       section=st.lists(st.sampled_from(SHARED), max_size=2, unique=True),
       top=st.lists(st.sampled_from(SHARED), max_size=2, unique=True))
@settings(max_examples=60, deadline=None)
def test_the_plan_follows_the_rule_for_any_mix(own, section, top):
    def until(cs: list[str]) -> str:
        return "until {\n" + "".join(f"  {c}\n" for c in cs) + "}\n"

    body = LIGHT + (f"defaults {{\n{until(top)}}}\n" if top else "") + "section start {\n" \
        + (f"defaults {{\n{until(section)}}}\n" if section else "") \
        + f'block "b" straight {{\nspeed 30\n{until(own)}}}\nblock "c" stop {{ until time 1 s }}\n}}\n'
    got = ends(body)["b"]
    want = _model(own, [lv for lv in (section, top) if lv])
    assert [g.split(" -> ")[0] for g in got] == [w.split(" -> ")[0] for w in want]
