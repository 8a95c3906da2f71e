"""`aek run`: the handler behind the thin entry in cli.py (options, errors, printing)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..common import EXIT_OK, EXIT_USAGE, MapLoadError, load_runnable, refuse, refuse_map
from ..textsafe import shown, to_stderr, to_stdout, visible


def run(args: argparse.Namespace) -> int:
    item, status = load_runnable(args.strategy, args, "run")
    if item is None:
        return status
    if args.set:
        from ..dsl.override import OverrideError, parse_assignment, with_constants

        try:
            item = with_constants(item, dict(parse_assignment(a) for a in args.set))
        except OverrideError as exc:
            to_stderr(f"aek run: --set {exc}")
            return EXIT_USAGE
        if not item.ok:  # a value of the wrong unit, say
            refuse(item, args, f"aek run: {item.path} has errors with the --set values")
            return EXIT_USAGE
    from .dryrun import RunError, dry_run, write_run
    from .outdir import OutputError, RunOutput
    from .report import render_summary

    layout = int(args.layout) if args.layout is not None and args.layout.isdigit() else args.layout
    output = RunOutput(Path(args.out)) if args.out is not None else None
    try:
        if output is not None:
            output.open()  # before the run: a bad --out is found now, not after it
        try:
            run = dry_run(item, side=args.course, seed=args.seed, disturbance=args.disturb,
                          profile=args.profile, time_limit_s=args.time_limit, realtime=args.realtime,
                          layout=layout, map_override=args.map, plant=args.plant,
                          runtime=args.runtime)
        except RunError as exc:
            to_stderr(f"aek run: {exc}")
            return EXIT_USAGE
        except MapLoadError as exc:
            return refuse_map(exc, args, "run")
        to_stdout(visible(render_summary(run.summary)))  # names and reasons come from the file
        if output is not None:
            assert output.staging is not None  # open() made it
            try:
                staged = write_run(output.staging, run, plots=not args.no_plots)
            except OSError as exc:
                raise output.write_failed(exc) from None
            files = output.commit(staged)
            to_stdout("wrote " + ", ".join(shown(str(f)) for f in files))
    except OutputError as exc:
        to_stderr(f"aek run: {shown(str(exc))}")
        return EXIT_USAGE
    finally:
        if output is not None:
            output.close()
    return EXIT_OK
