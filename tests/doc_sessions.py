"""A docs page's console sessions: each ```console block as `$ ` commands with the lines they
print, for the tests that run a page as written (docs/export.md, docs/tutorial-spike.md)."""

from __future__ import annotations

import re

SESSION = re.compile(r"^```console\n(.*?)^```", re.M | re.S)


def sessions(page: str) -> list[list[tuple[str, list[str]]]]:
    """Each console block as (command, expected output lines) pairs; a here-document's lines
    belong to its command."""
    out = []
    for m in SESSION.finditer(page):
        steps: list[tuple[str, list[str]]] = []
        lines = m.group(1).splitlines()
        k = 0
        while k < len(lines):
            line = lines[k]
            assert line.startswith("$ "), f"output before a command: {line!r}"
            command = line[2:]
            k += 1
            if (heredoc := re.search(r"<<'(\w+)'", command)) is not None:
                while lines[k] != heredoc.group(1):
                    command += "\n" + lines[k]
                    k += 1
                command += "\n" + lines[k]
                k += 1
            expected = []
            while k < len(lines) and not lines[k].startswith("$ "):
                expected.append(lines[k])
                k += 1
            steps.append((command, expected))
        out.append(steps)
    return out


def shown(printed: list[str], expected: list[str]) -> list[str]:
    """What of `printed` a page shows: its first lines only when the page ends them with `...`."""
    if expected[-1:] == ["..."]:
        return printed[:len(expected) - 1] + ["..."]
    return printed
