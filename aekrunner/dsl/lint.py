"""`aek lint`: runs the rule catalogue, honours configuration and inline suppressions.

Configuration comes from the nearest ``aek.toml`` (table ``[lint]``) or
``pyproject.toml`` (table ``[tool.aek.lint]``) above the strategy file:
``select`` and ``ignore`` (lists of codes, or "ALL"), and
``per-file-ignores`` (glob, relative to the config file -> codes). A comment
``# aek: ignore[L012] reason`` on the finding's line, or alone on the line
above it, suppresses those codes there (no codes: every code).
"""

from __future__ import annotations

import fnmatch
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from . import ast as A
from . import idealrules  # noqa: F401 - registers rules L041..L047
from .compile import compile_plan
from .diagnostics import Diagnostic, Reporter, sort_key
from .load import Loaded
from .rules import RULES, LintContext, MapFacts, RobotFacts
from .symbols import Values

SUPPRESS = re.compile(r"#\s*aek:\s*ignore(?:\s*\[([^\]]*)\])?", re.I)


class ConfigError(Exception):
    """A configuration file that cannot be used; the CLI reports it and exits 2."""


@dataclass
class LintConfig:
    select: set[str] = field(default_factory=lambda: set(RULES))
    ignore: set[str] = field(default_factory=set)
    per_file: list[tuple[str, set[str]]] = field(default_factory=list)
    root: Path | None = None
    source: str | None = None  # the file it came from

    def enabled(self, code: str, path: str) -> bool:
        if code not in self.select or code in self.ignore:
            return False
        if self.root is not None and self.per_file:
            try:
                rel = Path(path).resolve().relative_to(self.root).as_posix()
            except ValueError:
                rel = Path(path).as_posix()
            for pattern, codes in self.per_file:
                if fnmatch.fnmatch(rel, pattern) and (code in codes or "ALL" in codes):
                    return False
        return True


def _codes(value, where: str) -> set[str]:
    if isinstance(value, str):
        if value.upper() != "ALL":  # a lone code would read as a list of one; the docs say list
            raise ConfigError(f'{where}: expected a list of rule codes, such as ["{value}"]')
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ConfigError(f"{where}: expected a list of rule codes")
    out = set()
    for v in value:
        if v.upper() == "ALL":
            out |= set(RULES)
        elif v.upper() in RULES:
            out.add(v.upper())
        else:
            raise ConfigError(f"{where}: unknown rule `{v}` (rules are {min(RULES)}..{max(RULES)})")
    return out


def parse_config(table: dict, source: str, root: Path) -> LintConfig:
    known = {"select", "ignore", "per-file-ignores"}
    extra = set(table) - known
    if extra:
        raise ConfigError(f"{source}: unknown lint setting(s) {', '.join(sorted(extra))}; "
                          f"known: {', '.join(sorted(known))}")
    cfg = LintConfig(root=root, source=source)
    if "select" in table:
        cfg.select = _codes(table["select"], f"{source}: select")
    if "ignore" in table:
        cfg.ignore = _codes(table["ignore"], f"{source}: ignore")
    pfi = table.get("per-file-ignores", {})
    if not isinstance(pfi, dict):
        raise ConfigError(f"{source}: per-file-ignores must be a table of glob = [codes]")
    cfg.per_file = [(glob, _codes(codes, f"{source}: per-file-ignores.{glob}"))
                    for glob, codes in pfi.items()]
    return cfg


def find_config(start: Path) -> LintConfig:
    """The configuration nearest above ``start`` (a file or folder), or the defaults."""
    folder = start if start.is_dir() else start.parent
    for d in [folder.resolve(), *folder.resolve().parents]:
        for name in ("aek.toml", "pyproject.toml"):
            f = d / name
            if not f.is_file():
                continue
            try:
                data = tomllib.loads(f.read_text(encoding="utf-8"))
            except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
                raise ConfigError(f"{f}: cannot be read: {exc}") from None
            table = (data.get("lint") if name == "aek.toml"
                     else data.get("tool", {}).get("aek", {}).get("lint"))
            if table is not None:
                if not isinstance(table, dict):
                    raise ConfigError(f"{f}: the lint settings must be a table")
                return parse_config(table, str(f), d)
    return LintConfig()


def suppressions(comments: tuple[A.Comment, ...]) -> dict[tuple[str, int], set[str] | None]:
    """(file, line) -> codes suppressed there (None: all). An own-line comment covers the next
    line too. By file: the comments of imported libraries hold in the libraries' lines."""
    out: dict[tuple[str, int], set[str] | None] = {}
    for c in comments:
        m = SUPPRESS.search(c.text)
        if not m:
            continue
        codes = (None if m.group(1) is None
                 else {x.strip().upper() for x in m.group(1).split(",") if x.strip()})
        lines = [c.span.line, c.span.line + 1] if c.own_line else [c.span.line]
        for ln in ((c.span.file, n) for n in lines):
            prev = out.get(ln, set())
            out[ln] = None if codes is None or prev is None else prev | codes
    return out


def lint_loaded(loaded: Loaded, facts: MapFacts | None = None,
                config: LintConfig | None = None, robot: RobotFacts | None = None) -> list[Diagnostic]:
    """check's diagnostics, then (when the strategy has no errors) the enabled rules' findings;
    the rules that need the map or the robot's model are skipped without them."""
    config = config or LintConfig()
    if loaded.strategy is None or not loaded.ok:
        return list(loaded.diagnostics)
    checked = loaded.checked
    assert checked is not None  # ok: it parsed
    rep = Reporter()
    plan = None if loaded.library else compile_plan(checked)  # a library has no sections to run
    ctx = LintContext(checked=checked, plan=plan, map=facts,
                      values=Values(checked.symbols, Reporter()), robot=robot)
    quiet = suppressions(checked.strategy.comments)
    seen: set[tuple] = set()
    reported: list[tuple[str, int]] = []  # where the rules that judge blocks alone found something
    ideal_at: set[tuple[str, int]] = set()  # where a finding of the ideal run was reported
    for code, rule in sorted(RULES.items()):
        if not config.enabled(code, loaded.path) or (rule.needs_map and facts is None) \
                or (rule.needs_robot and robot is None):
            continue
        for finding in rule.check(ctx):
            span = finding.node if isinstance(finding.node, A.Span) else finding.node.span
            at = (span.file, span.line)
            if at in quiet and ((codes := quiet[at]) is None or code in codes):
                continue
            if finding.upstream is not None and (at in reported or at in ideal_at or any(
                    f == file and first <= line <= last
                    for f, first, last in finding.upstream for file, line in reported)):
                continue  # another rule faults this line, or a block the ideal run went through
            key = (code, span.file, span.line, span.column, finding.message)
            if key in seen:  # a value from `defaults` is one finding, not one per block
                continue
            seen.add(key)
            if finding.upstream is None:
                reported.append(at)
            else:
                ideal_at.add(at)  # one finding of the ideal run per line
            rep.warn(code, finding.node, finding.message, help=finding.help or rule.help,
                     detail=rule.summary)
    return sorted(list(loaded.diagnostics) + rep.diagnostics, key=sort_key)
