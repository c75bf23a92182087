"""Errors raised for bad user input.

Every command-line entry point turns an :class:`InputError` into one line on stderr and exit
code 2, so the message must name the offending key or argument and the legal values.
"""

from __future__ import annotations


class InputError(ValueError):
    """Invalid user input (a config file, a command-line value, an argument).

    Parameters
    ----------
    message : str
        What is wrong, naming the key and what would be legal, e.g.
        ``"geometry.balls: must be an integer >= 3 (got 0)"``.
    """
