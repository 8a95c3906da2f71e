"""Text from files, made safe to print on a terminal.

Why: a strategy's names, its comments and any line a diagnostic quotes come from a file that may
come from someone else. An escape sequence in it, printed raw, would recolour, retitle or clear
the user's terminal, or hide a message. Each control character is shown as its visible symbol
instead, one column wide like the character it stands for, so carets still line up.
"""

from __future__ import annotations

import re

_CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f\x80-\x9f]")


def _symbol(match: re.Match[str]) -> str:
    c = ord(match.group())
    if c < 0x20:
        return chr(0x2400 + c)  # the Unicode control pictures: ␛ for ESC, ␇ for BEL, ...
    return "\u2421" if c == 0x7F else "\ufffd"  # ␡ for DEL; a C1 control has no picture


def visible(text: str) -> str:
    """``text`` with every control character but tab and line feed shown as a symbol."""
    return _CONTROL.sub(_symbol, text) if _CONTROL.search(text) else text


def shown(text: str) -> str:
    """A path or message for the terminal: visible, and with any byte that is not UTF-8 (a file
    name from a foreign system arrives as a lone surrogate) as U+FFFD instead of an error."""
    return visible(text.encode("utf-8", "surrogateescape").decode("utf-8", "replace"))


def to_stderr(message: str) -> None:
    """Prints a message for the user on stderr, shown safe: messages quote names, paths and
    option values that come from files and command lines."""
    import sys

    print(shown(message), file=sys.stderr)


def to_stdout(text: str) -> None:
    """Prints a command's output. A reader that has gone (`aek run ... -o DIR | head -3`) stops
    the printing, not the command: what it writes to files is still written, and the rest of its
    output goes nowhere."""
    import os
    import sys

    try:
        print(text)
        sys.stdout.flush()
    except BrokenPipeError:
        nowhere = os.open(os.devnull, os.O_WRONLY)
        os.dup2(nowhere, sys.stdout.fileno())
        os.close(nowhere)
