"""The `aek` command: the one place that wires the commands to their arguments.

Each command's handler is small here, or lives in its own package (run/, sweep/, viewer/,
calibrate/); what they share (exit codes, loading a strategy that is to run, map references) is
in common.py, so no command imports this module. The exit codes are documented there and in
docs/cli.md.

Heavy modules (pydantic, lark) are imported inside the handlers, and only the
command being run gets its options built, so that `aek --help` is instant and
`check` loads only what it needs (tests/dsl/test_startup.py; the time:
benchmarks/bench_startup.py).
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
from contextlib import contextmanager

from . import __version__
from .argtypes import REALTIME, SEED, TIME_LIMIT_S, output_path
from .common import (
    COURSES,
    DEFAULT_PLANT,
    EXIT_FINDINGS,
    EXIT_FMT_CHANGED,
    EXIT_INTERNAL,
    EXIT_OK,
    EXIT_USAGE,
    RUNTIMES,
    Terminated,
)
from .common import color as _color
from .textsafe import shown, to_stderr


@contextmanager
def _first_imports():
    """Runs the first import of the DSL stack without the cyclic garbage collector, and then
    freezes what it made.

    Importing pydantic, Lark, the AST models and the grammar tables makes tens of thousands of
    objects that live as long as the process; the collector would walk them again and again for
    no garbage (a tenth of `aek check`). `gc.freeze()` moves them out of its sight. Only once per
    process: one that runs `main` many times (the tests) does not freeze its garbage each time.
    """
    if not gc.isenabled() or "aekrunner.dsl.load" in sys.modules:
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()
        gc.enable()


def _report(args: argparse.Namespace, diags: list, sources: dict, files: int) -> None:
    """Diagnostics in the chosen format: text on stderr, json or github annotations on stdout."""
    from .dsl.diagnostics import distinct
    from .dsl.render import render_github, render_json, render_text, summary_line

    diags = distinct(diags)

    if args.format == "json":
        print(render_json(diags, sources))
    elif args.format == "github":
        if diags:
            print(render_github(diags))
    else:
        text = render_text(diags, sources, color=_color(sys.stderr, args.color))
        if text:
            sys.stderr.write(text + "\n")
        if not getattr(args, "quiet", False):
            to_stderr(summary_line(diags, files))


def cmd_check(args: argparse.Namespace) -> int:
    with _first_imports():
        from .common import map_places
        from .dsl.grammar import fast_parser
        from .dsl.load import load

        # the grammar tables, from the cache: long-lived too. Only the fast path's: the
        # contextual parser is loaded when a text needs it (a keyword as a name, an error)
        fast_parser()

    loaded = [load(p, places=map_places) for p in args.files]
    sources = {path: text for item in loaded for path, text in item.sources.items()}
    unreadable = any(item.unreadable for item in loaded)
    for item in loaded:
        unreadable |= _add_map_errors(item, sources, light=True)[1]
    diags = [d for item in loaded for d in item.diagnostics]
    _report(args, diags, sources, len(loaded))
    if unreadable:
        return EXIT_USAGE
    return EXIT_FINDINGS if any(d.is_error for d in diags) else EXIT_OK


def _add_map_errors(item, sources: dict, light: bool = False):
    """Checks the map that a loaded strategy names and adds its problems to the strategy's
    diagnostics (and the map file's text to `sources`, for their snippets). (The map or None,
    whether the map file cannot be read.) With `light`, a built-in map is only looked up."""
    from .common import strategy_map

    cmap, problem = strategy_map(item, light=light)
    if problem is None:
        return cmap, False
    item.diagnostics.extend(problem.diagnostics)
    sources.update(problem.sources)
    return None, problem.unreadable


def cmd_lint(args: argparse.Namespace) -> int:
    from pathlib import Path

    with _first_imports():
        from .common import map_places
        from .dsl.lint import ConfigError, LintConfig, find_config, lint_loaded, parse_config
        from .dsl.load import load
        from .run.mapfacts import facts_of
        from .run.robotfacts import robot_facts

    diags, sources, unreadable = [], {}, False
    robot = robot_facts()
    for path in args.files:
        item = load(path, places=map_places)
        unreadable |= item.unreadable
        sources.update(item.sources)
        try:
            config = find_config(Path(path)) if path != "-" else LintConfig()
            if args.select or args.ignore:
                table = {}
                if args.select:
                    table["select"] = args.select.split(",")
                if args.ignore:
                    table["ignore"] = sorted(config.ignore | set(args.ignore.split(",")))
                extra = parse_config(table, "the command line", config.root or Path.cwd())
                config.select = extra.select if args.select else config.select
                config.ignore = extra.ignore
        except ConfigError as exc:
            to_stderr(f"aek lint: {exc}")
            return EXIT_USAGE
        facts = None
        if item.strategy is not None and not args.no_map:
            cmap, map_unreadable = _add_map_errors(item, sources)
            unreadable |= map_unreadable
            if cmap is not None:
                facts = facts_of(cmap)
            elif item.strategy.course is None and not item.library:
                to_stderr(f"aek lint: {item.path}: no `course` line names a map; map rules skipped")
        diags += lint_loaded(item, facts, config, robot)
    _report(args, diags, sources, len(args.files))
    if unreadable:
        return EXIT_USAGE
    return EXIT_FINDINGS if diags else EXIT_OK


def _worst(a: int, b: int) -> int:
    """Combines exit codes: a read error beats a syntax error beats 'would reformat'."""
    rank = {EXIT_OK: 0, EXIT_FMT_CHANGED: 1, EXIT_FINDINGS: 2, EXIT_USAGE: 3}
    return a if rank[a] >= rank[b] else b


def cmd_fmt(args: argparse.Namespace) -> int:
    import difflib

    with _first_imports():
        from .dsl.fmt import format_strategy
        from .dsl.load import load
        from .dsl.render import render_text
        from .fsutil import ChangedMeanwhile, rewrite

    status = EXIT_OK
    for path in args.files:
        item = load(path)
        if item.unreadable:
            sys.stderr.write(render_text(item.diagnostics, {}) + "\n")
            status = _worst(status, EXIT_USAGE)
            continue
        if item.strategy is None:  # does not parse: show why and leave the file alone
            sys.stderr.write(render_text(item.diagnostics, item.sources,
                                         color=_color(sys.stderr, args.color)) + "\n")
            to_stderr(f"aek fmt: {item.path} not formatted: it does not parse")
            status = _worst(status, EXIT_FINDINGS)
            continue
        new = format_strategy(item.strategy)
        old = item.text
        assert old is not None  # the file was read: it parsed
        if path == "-" and not (args.check or args.diff):
            sys.stdout.write(new)
            continue
        if new == old:
            continue
        if args.diff:
            sys.stdout.writelines(difflib.unified_diff(
                old.splitlines(keepends=True), new.splitlines(keepends=True),
                fromfile=f"{item.path} (original)", tofile=f"{item.path} (formatted)"))
        if args.check or args.diff:
            if args.check:
                to_stderr(f"would reformat {item.path}")
            _say_encoding_changes(item.path, old, new)
            status = _worst(status, EXIT_FMT_CHANGED)
            continue
        try:
            rewrite(path, old, new)
        except ChangedMeanwhile:
            to_stderr(f"aek fmt: {path} changed while it was being formatted; not written (run aek fmt "
                      "again)")
            status = _worst(status, EXIT_USAGE)
            continue
        except OSError as exc:
            to_stderr(f"aek fmt: cannot write {path}: {exc.strerror or exc}")
            status = _worst(status, EXIT_USAGE)
            continue
        to_stderr(f"formatted {path}")
        _say_encoding_changes(path, old, new)
    return status


def _say_encoding_changes(path: str, old: str, new: str) -> None:
    """A note on stderr when `fmt` drops a byte-order mark or turns `\\r\\n` or `\\r` into `\\n`: the
    output is always UTF-8 without a BOM and with `\\n` line ends, and a diff barely shows it."""
    changes = []
    if old.startswith("\ufeff"):
        changes.append("drops the byte-order mark")
    if "\r\n" in old:
        changes.append("turns the \\r\\n line endings into \\n")
    if "\r" in old.replace("\r\n", ""):
        changes.append("turns the lone \\r line endings into \\n")
    if changes:
        only = old.removeprefix("\ufeff").replace("\r\n", "\n").replace("\r", "\n") == new
        to_stderr(f"aek fmt: {path}: {' and '.join(changes)}"
                  f"{' (the text is otherwise already formatted)' if only else ''}")


def cmd_run(args: argparse.Namespace) -> int:
    from .run.command import run

    return run(args)


def cmd_sweep(args: argparse.Namespace) -> int:
    from .sweep.command import run

    return run(args)


def cmd_export(args: argparse.Namespace) -> int:
    from .export.command import run

    return run(args)


def cmd_map(args: argparse.Namespace) -> int:
    return args.map_handler(args)


def cmd_lsp(args: argparse.Namespace) -> int:
    from .lsp.server import main

    return main()


def cmd_calibrate(args: argparse.Namespace) -> int:
    from .calibrate.command import run

    return run(args)


def cmd_view(args: argparse.Namespace) -> int:
    from .viewer.commands import view

    return view(args)


def cmd_graph(args: argparse.Namespace) -> int:
    from .viewer.commands import graph

    return graph(args)


def cmd_ast(args: argparse.Namespace) -> int:
    with _first_imports():
        from .dsl.load import load
        from .dsl.render import render_text

    item = load(args.file)
    if item.strategy is None or any(d.is_error for d in item.diagnostics if d.code.startswith("E1")):
        sys.stderr.write(render_text(item.diagnostics, item.sources) + "\n")
        return EXIT_USAGE if item.unreadable else EXIT_FINDINGS
    # model_validate builds the schemas once; round-trip through them so the output is canonical.
    print(item.strategy.model_dump_json(indent=None if args.compact else 2))
    return EXIT_OK


def cmd_schema(args: argparse.Namespace) -> int:
    import json

    from .dsl.ast import Strategy

    print(json.dumps(Strategy.model_json_schema(), indent=2, ensure_ascii=False))
    return EXIT_OK


def _check_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help="strategy files (.aek), or - for stdin")
    p.add_argument("--format", choices=("text", "json", "github"), default="text",
                   help="text for people (default), json like `terraform validate -json`, "
                        "github for CI annotations")
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto")
    p.add_argument("-q", "--quiet", action="store_true", help="no summary line")


def _lint_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--format", choices=("text", "json", "github"), default="text")
    p.add_argument("--select", metavar="CODES", help="only these rules, e.g. L001,L005")
    p.add_argument("--ignore", metavar="CODES", help="skip these rules")
    p.add_argument("--no-map", action="store_true", help="skip the rules that need the course map")
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto")


def _fmt_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help="strategy files, or - to format stdin "
                                                           "to stdout")
    p.add_argument("--check", action="store_true",
                   help="change nothing; exit 3 if a file would be reformatted")
    p.add_argument("--diff", action="store_true", help="change nothing; print a unified diff")
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto")


def _run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("strategy", metavar="STRATEGY")
    p.add_argument("--course", type=str.lower, choices=COURSES,
                   help="which course of the map (default: the strategy's `course` line); a "
                        "strategy written for `l` runs mirrored on `r`, and one for `r` on `l`")
    p.add_argument("--map", help="a built-in map name or a map file, instead of the strategy's")
    p.add_argument("--seed", type=SEED, default=1,
                   help="seed of the run's one random generator (0 to 4294967295)")
    p.add_argument("--disturb", default="none", choices=("none", "default", "harsh"),
                   help="disturbance profile (default: none)")
    p.add_argument("--plant", default=DEFAULT_PLANT, choices=("real", "ideal"),
                   help="the simulated robot: `real` with the real NXTway-GS's delays, friction, "
                        "gear play and sensor limits, or `ideal`, Yamamoto's model as published "
                        f"(default: {DEFAULT_PLANT})")
    p.add_argument("--profile", help="robot profile of the strategy (default: its first)")
    p.add_argument("--runtime", default="python", choices=RUNTIMES,
                   help="which runtime runs the plan: the Python one, or the C runtime that "
                        "`aek export` writes, built with this machine's C compiler "
                        "(default: python)")
    p.add_argument("--layout", help="enigma partition layout, by index or name (default: drawn)")
    p.add_argument("--time-limit", type=TIME_LIMIT_S, default=150.0, metavar="S",
                   help="hard limit on simulated time, seconds (up to 3600)")
    p.add_argument("--realtime", type=REALTIME, metavar="FACTOR",
                   help="slow down to FACTOR x real time, for watching (0.01 to 100)")
    p.add_argument("-o", "--out", type=output_path, metavar="DIR",
                   help="write trace.csv, events.jsonl, summary.json and plots here")
    p.add_argument("--no-plots", action="store_true", help="with --out: skip the PNG plots")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="give a number constant of the strategy another value (repeatable)")
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto")


def _sweep_options(p: argparse.ArgumentParser) -> None:
    from .sweep.command import add_arguments

    add_arguments(p)


def _export_options(p: argparse.ArgumentParser) -> None:
    from .export.command import add_arguments

    add_arguments(p)


def _map_options(p: argparse.ArgumentParser) -> None:
    from .mapimport.command import add_arguments

    add_arguments(p)


def _calibrate_options(p: argparse.ArgumentParser) -> None:
    from .calibrate.command import add_arguments

    add_arguments(p)


def _view_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("target", nargs="?", metavar="STRATEGY|RUN_DIR",
                   help="a strategy file, or a directory written by `aek run --out`; none: the map alone")
    p.add_argument("--course", type=str.lower, choices=COURSES,
                   help="which course to draw in bold (default: the run's, or the strategy's)")
    p.add_argument("--map", help="a built-in map name or a map file (default: the strategy's, "
                                 "or etrobo2010)")
    p.add_argument("--strategy", metavar="FILE", help="with RUN_DIR: the strategy of the run, when "
                                                      "summary.json does not name it")
    p.add_argument("-o", "--out", metavar="FILE.html", help="where to write the page, - for stdout "
                   "(default: RUN_DIR/view.html, or NAME.html in the current folder)")
    p.add_argument("--open", action="store_true", help="open the page in the web browser")
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto")


def _graph_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("strategy", metavar="STRATEGY")
    p.add_argument("--course", type=str.lower, choices=COURSES,
                   help="the course it runs on: the mirror image of the strategy's own L or R "
                        "course shows the mirrored plan (default: the strategy's `course` line)")
    p.add_argument("--format", choices=("mermaid", "dot", "svg"), default="mermaid")
    p.add_argument("-o", "--out", metavar="FILE", help="write to FILE instead of stdout")
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto")


def _ast_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE")
    p.add_argument("--compact", action="store_true", help="one line, no indentation")


def _no_options(p: argparse.ArgumentParser) -> None:
    pass


# name, handler, its options, help, description; in the order `aek --help` lists them
COMMANDS = (
    ("check", cmd_check, _check_options, "parse and validate strategy files",
     ("Parse and validate strategy files and the maps they name; report every error with its "
      "file, line and column. Exit 0 when clean, 1 on errors, 2 when a file cannot be read.")),
    ("lint", cmd_lint, _lint_options, "warn about mistakes that check allows",
     ("Run the lint rules (docs/rules/) on strategy files. Exit 0 when clean, 1 on findings (or "
      "errors), 2 on a usage or read error.")),
    ("fmt", cmd_fmt, _fmt_options, "rewrite strategy files in the canonical layout",
     ("Rewrite strategy files in the canonical layout, keeping every comment. A file that does "
      "not parse is left untouched (exit 1). Files are replaced atomically and keep their "
      "permissions.")),
    ("run", cmd_run, _run_options, "dry-run a strategy on the simulated course",
     ("Dry-run a strategy on the simulated robot and course, as fast as the machine allows, and "
      "print the summary. Exit 0 when the run took place (its result, finished or not, is in the "
      "summary), 1 when the strategy or its map has errors, 2 on a usage error (or when "
      "--runtime c finds no C compiler).")),
    ("sweep", cmd_sweep, _sweep_options, "many seeded dry runs, over a grid of constants",
     ("Dry-run a strategy N times per grid point with derived seeds, in parallel, and report "
      "success rates, lap times and where runs fail (docs/sweep.md). Exit 0 when the sweep ran, 1 "
      "on strategy or map errors or a rate below --fail-under, 2 on a usage error, 130 or 143 "
      "when Ctrl-C or SIGTERM stopped it (the runs done are written).")),
    ("export", cmd_export, _export_options, "write the strategy as a C program for the robot",
     ("Write the strategy's plan as constant C tables, with a copy of the portable C runtime, "
      "a Makefile and the nxtOSEK application, into one folder that builds on its own "
      "(docs/export.md). Exit 0 when written, 1 when the strategy has errors (nothing is "
      "written), 2 on a usage error or a folder that cannot be written.")),
    ("map", cmd_map, _map_options, "make a map file: `aek map import DRAWING.svg --out MAP.toml`",
     ("Make map files. `aek map import` reads a course drawing (SVG) and writes the map: the "
      "line fitted with lines and arcs, its start, the sheet's size and the coloured areas "
      "(docs/map.md). Exit 0 when written, 1 when the drawing has errors, 2 on a usage error or "
      "a file that cannot be read or written.")),
    ("calibrate", cmd_calibrate, _calibrate_options,
     "light thresholds, colour hue ranges or odometry parameters from logs",
     ("Compute the light calibration or the colour sensor's hue ranges, or fit the wheel radius "
      "and half tread, from logs, and print the snippet for the strategy (docs/calibrate.md).")),
    ("view", cmd_view, _view_options,
     "write the course viewer: map, strategy and run as one HTML page",
     ("Write one self-contained HTML page (no server, no network): the map to scale with a "
      "coordinate picker, the strategy's shapes, state machine and blocks, and with a run "
      "directory the paths and a replay. Exit 0 when written, 1 when the strategy or the map has "
      "errors, 2 on a usage error or an unreadable file.")),
    ("graph", cmd_graph, _graph_options,
     "print the strategy's state machine (mermaid, dot or svg)",
     ("Print the state machine of a strategy: sections and blocks as nodes, each way out of a "
      "block as an edge labelled with its end condition. Exit 0, 1 when the strategy has errors, "
      "2 on a usage error or an unreadable file.")),
    ("lsp", cmd_lsp, _no_options, "the language server, for editors (over stdin and stdout)",
     ("Serve the Language Server Protocol over stdin and stdout: diagnostics from check and lint "
      "as you type, hover, completion, go to definition, references, rename, the outline, "
      "formatting and quick fixes (docs/editor.md). Started by the editor, not by hand.")),
    ("ast", cmd_ast, _ast_options, "print the AST of a strategy as JSON",
     "Print the AST of a strategy as JSON (see `aek schema`)."),
    ("schema", cmd_schema, _no_options, "print the JSON Schema of the AST",
     "Print the JSON Schema of the AST, for editors and tools."),
)


def _command_word(argv: list[str]) -> str | None:
    """The subcommand named in ``argv`` (the first word that is not an option), if any."""
    return next((a for a in argv if not a.startswith("-")), None)


def _columns() -> int:
    """The terminal's width as `shutil.get_terminal_size` gives it ($COLUMNS, else the terminal,
    else 80), without importing shutil (with bz2 and lzma, 4 ms of `aek check`)."""
    try:
        columns = int(os.environ.get("COLUMNS", "0"))
    except ValueError:
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns  # type: ignore[union-attr]
        except (AttributeError, ValueError, OSError):
            columns = 0
    return columns or 80


class _Formatter(argparse.HelpFormatter):
    """argparse's help layout. argparse makes a formatter for every option it is given, to check
    it, and the default one asks shutil for the width."""

    def __init__(self, prog: str, **kwargs) -> None:
        kwargs.setdefault("width", _columns() - 2)  # what argparse takes off shutil's width
        super().__init__(prog, **kwargs)


class _Parser(argparse.ArgumentParser):
    """argparse's parser, with the offending value in its errors shown safe (an option value may
    hold an escape sequence that would otherwise reach the terminal raw)."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {shown(message)}\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser. With ``command``, only that subcommand gets its options (the others
    are still listed, by name and help): parsing one command line needs no more, and the options
    of `sweep` and `calibrate` live in modules that `aek check` has no need to import."""
    top = _Parser(
        prog="aek",
        description="Write, check and dry-run ET Robocon course strategies.",
        epilog="exit codes: 0 clean, 1 errors or findings, 2 usage or unreadable file, "
               "3 fmt --check would change a file",
    )
    top.add_argument("--version", action="version", version=f"aek {__version__}")
    sub = top.add_subparsers(dest="command", metavar="COMMAND")
    for name, handler, options, help_text, description in COMMANDS:
        p = sub.add_parser(name, help=help_text, description=description)
        if command is None or command == name:
            options(p)
        p.set_defaults(handler=handler)
    return top


def _terminate(signum, frame) -> None:
    raise Terminated


def main(argv: list[str] | None = None) -> int:
    import signal

    argv = sys.argv[1:] if argv is None else argv
    command = _command_word(argv)
    parser = build_parser(command if command in {c[0] for c in COMMANDS} else None)
    args = parser.parse_args(argv)
    if not getattr(args, "handler", None):
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        previous = signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread (a test may call main() elsewhere): not ours to set
        previous = None
    try:
        return args.handler(args)
    except KeyboardInterrupt:
        to_stderr(f"aek {args.command}: interrupted by Ctrl-C")
        return 130
    except Terminated:
        to_stderr(f"aek {args.command}: stopped by SIGTERM")
        return 143
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # a bug: say so plainly, without a traceback
        if os.environ.get("AEK_DEBUG"):
            raise
        to_stderr(f"aek: internal error: {type(exc).__name__}: {exc}\n"
                  "aek: this is a bug in aek; run with AEK_DEBUG=1 for details")
        return EXIT_INTERNAL
    finally:
        if previous is not None:  # main() called from a program (or a test) gives it back
            signal.signal(signal.SIGTERM, previous)


QUICK_EXIT = frozenset({"check", "lint", "fmt"})
"""Commands that read files and write text and whole files, and leave nothing to clean up."""


def program() -> int:
    """The `aek` program (its console script): `main`, then, after a command of QUICK_EXIT, an
    exit that skips the interpreter's teardown.

    Why: freeing the modules and objects of pydantic, the AST and the parser one by one at exit
    is some 4 ms of a 150 ms `aek check`, spent on memory the system takes back whole. The
    output is flushed first; a process that still has something to clean up (a temporary cache
    folder) exits the usual way.
    """
    from .fsutil import FRESH_DIRS

    code = main()
    if _command_word(sys.argv[1:]) not in QUICK_EXIT or FRESH_DIRS:
        return code
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except OSError:  # a closed pipe (`aek check | head`): the output went as far as it could
        pass
    os._exit(code)


if __name__ == "__main__":
    sys.exit(program())
