"""A map's problems as diagnostics, for every command that reads a map.

Why: the map format (sim/maps.py) fails with tomllib's TOMLDecodeError or pydantic's
ValidationError, which name a line or a key path but show neither the file's line nor what would
be right. The commands want what a strategy's errors give: file:line:col, the line with a caret,
did you mean, what is expected, and the same JSON. This package turns a map that cannot be loaded
into `dsl.diagnostics.Diagnostic`s:

- a reference that finds no map (a missing file, an unknown built-in name) is one diagnostic at
  the reference: the name on the strategy's `course` line, or no place for a `--map` option;
- a file that cannot be read (a directory, no permission, not UTF-8) likewise, and it makes the
  command exit with 2, as an unreadable strategy does;
- a file whose content is wrong gives one diagnostic per problem, in the map file: TOML syntax
  (source.py), and each validation error at its key (explain.py words it, tomlspans.py finds the
  key in the text).

It joins the language's diagnostics to the simulator's map format, so it is wiring, like
common.py (tests/test_layering.py). Only the standard library is imported at the top: common.py
imports MapLoadError from here, and `aek --help` stays instant; `aek check` lists the built-in
maps without importing the simulator.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

if TYPE_CHECKING:
    from ..dsl.ast import Span
    from ..dsl.diagnostics import Diagnostic
    from ..sim.maps import CourseMap

UNREADABLE = "E602"
"""The code of a map file that cannot be read: the commands exit with 2 for it, with 1 for the
other map errors."""


class MapLoadError(Exception):
    """A map reference that names no built-in map or no readable, valid map file.

    `str()` is one line, `cannot load map `NAME`: why`; `diagnostics` say where, `sources` holds
    the map file's text for their snippets, and `unreadable` is set when the file exists but
    cannot be read (exit 2)."""

    def __init__(self, message: str, diagnostics: list[Diagnostic] | None = None,
                 sources: dict[str, str] | None = None) -> None:
        super().__init__(message)
        self.diagnostics = list(diagnostics or [])
        self.sources = dict(sources or {})

    @property
    def unreadable(self) -> bool:
        return any(d.code == UNREADABLE for d in self.diagnostics)


def _builtin_files() -> dict[str, Path]:
    """The built-in maps' files by name, found in the package's folder without importing the
    simulator (sim.maps.available_maps lists the same folder, once the simulator is loaded)."""
    spec = importlib.util.find_spec("aekrunner.sim")
    folders = list(spec.submodule_search_locations or []) if spec is not None else []
    return {p.stem: p for folder in folders for p in sorted((Path(folder) / "maps").glob("*.toml"))}


def builtin_names() -> list[str]:
    """The names of the built-in maps."""
    return sorted(_builtin_files())


def builtin_file(name: str) -> Path | None:
    """The file of the built-in map ``name``, or None when there is none."""
    return _builtin_files().get(name)


def check_builtin(name: str, *, where: Span | None = None) -> None:
    """MapLoadError when there is no built-in map `name`; the map itself is not loaded."""
    names = builtin_names()
    if name in names and "/" not in name and "\\" not in name:
        return
    from ..dsl.suggest import closest
    from .source import diagnostic

    listed = f"the built-in maps are: {', '.join(names)}"
    hit = closest(name, names)
    if hit:
        help = f"did you mean `{hit}`? ({listed})"
    elif "/" in name or "\\" in name or Path(name).exists():  # a file, by the look of it
        help = f"a map file is a quoted path or a name ending in `.toml`; {listed}"
    else:
        help = f"{listed}; a map file is a quoted path or a name ending in `.toml`"
    diag = diagnostic("E601", where, f"no built-in map `{name}`", help=help, suggestion=hit)
    raise MapLoadError(f"cannot load map `{name}`: no built-in map `{name}`; {listed}", [diag])


def refuse_outside(name: str, *, where: Span | None = None) -> NoReturn:
    """MapLoadError (E609) for a map path that a strategy names outside its own folder."""
    from .source import diagnostic

    diag = diagnostic("E609", where, f"the map `{name}` is outside the strategy's folder",
                      help="put the map beside the strategy or in a folder below it, or name it "
                           "with `--map` on the command line")
    raise MapLoadError(f"cannot load map `{name}`: a strategy names only maps inside its own folder "
                       "(use --map for another)", [diag])


def load_builtin(name: str, *, where: Span | None = None) -> CourseMap:
    """The built-in map `name`, or MapLoadError (E601) when there is none."""
    check_builtin(name, where=where)
    from ..sim import maps

    return maps.builtin_map(name)


def load_file(path: Path, name: str, *, where: Span | None = None, origin: str = "") -> CourseMap:
    """The map in the file `path` (written `name` where it was named), or MapLoadError with a
    diagnostic for each problem. `where` is the reference to the map in a strategy; `origin`
    says who named the map, as a note on the problems in the file."""
    import tomllib

    from pydantic import ValidationError

    from ..sim import maps
    from .source import Text, read, syntax_error

    text, problem = read(path, name, where, origin)
    if problem is not None:
        reason = problem.summary if problem.code == UNREADABLE else f"no such file {path}"
        raise MapLoadError(f"cannot load map `{name}`: {reason}", [problem])
    assert text is not None  # read() gives the text or the reason it cannot
    source = Text(text, str(path))
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        if path.suffix.lower() != ".toml":
            _not_a_map(name, source, "it is not TOML, and a map is a `.toml` file", origin)
        _fail(name, source, [syntax_error(source, str(exc), origin)])
    if not set(data) & MAP_KEYS:
        _not_a_map(name, source, "it has none of a map's keys (`name`, `[field]`, `[courses]`)",
                   origin)
    try:
        return maps.CourseMap.model_validate(data)
    except ValidationError as exc:
        _fail(name, source, _validation(source, data, exc, origin))
    raise AssertionError("unreachable")


def _validation(source, data: dict, exc, origin: str) -> list[Diagnostic]:
    from .explain import explain
    from .source import diagnostic
    from .tomlspans import places

    where = places(source.text)
    out = []
    for err in exc.errors(include_url=False):
        problem = explain(err, data)
        path = problem.path
        while path not in where:  # a key the text does not write (a default): its table
            path = path[:-1]
        place = where[path]
        start, end = place.key if problem.at == "key" and place.key is not None else place.value
        out.append(diagnostic(problem.code, source.span(start, end), problem.summary, detail=origin,
                               help=problem.help, suggestion=problem.suggestion))
    return out


MAP_KEYS = frozenset({"name", "field", "courses", "line", "markers", "obstacles", "partitions",
                      "corrections", "landmarks", "floor", "areas"})
"""Top-level keys of a map: a file with none of them is some other file, never echoed."""


def _not_a_map(name: str, source, why: str, origin: str) -> NoReturn:
    """One diagnostic, at the file's start and without its lines: a file that is not a map may
    hold anything (a credentials file named by mistake, or by a hostile pull request), so none
    of its text is shown."""
    from .source import diagnostic

    problem = diagnostic("E605", source.span(0, 0), f"`{source.file}` is not a course map: {why}",
                         detail=origin, help="name a map file (docs/map.md) or a built-in map")
    raise MapLoadError(f"cannot load map `{name}`: {source.file} is not a course map", [problem])


def _fail(name: str, source, diagnostics: list[Diagnostic]) -> NoReturn:
    count = f"{len(diagnostics)} error{'s' if len(diagnostics) != 1 else ''}"
    raise MapLoadError(f"cannot load map `{name}`: {source.file} has {count}", diagnostics,
                       {source.file: source.text})
