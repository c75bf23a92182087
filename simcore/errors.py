"""Errors raised for bad user input.

Every command-line entry point turns an :class:`InputError` into one line on stderr and exit
code 2, so the message must name the offending key or argument and the legal values.
"""

from __future__ import annotations

import sys


class InputError(ValueError):
    """Invalid user input (a config file, a command-line value, an argument).

    Parameters
    ----------
    message : str
        What is wrong, naming the key and what would be legal, e.g.
        ``"geometry.balls: must be an integer >= 3 (got 0)"``.
    """


def print_error(exc: BaseException) -> None:
    """Report an error as the one line every command-line tool prints: ``error: ...`` on stderr.

    Whitespace runs, newlines included, collapse to single spaces, so that a message built from
    several parts (or an OSError's) still takes one line.
    """
    print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)
