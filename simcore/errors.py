"""Errors raised for bad user input.

Every command-line entry point turns an :class:`InputError` into one line on stderr and exit
code 2, so the message must name the offending key or argument and the legal values.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any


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


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1 (argparse names the option in its error message)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1 (got {text!r})") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1 (got {text!r})")
    return value


def type_name(value: Any) -> str:
    """TOML-style type name of a value, for error messages."""
    if isinstance(value, bool):
        return "boolean"
    return {int: "integer", float: "float", str: "string", list: "array",
            dict: "table"}.get(type(value), type(value).__name__)


def short_repr(value: Any) -> str:
    """repr of a value, cut to 60 characters, for error messages."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def check_number(key: str, value: Any, *, integer: bool = False, low: float | None = None,
                 low_open: bool = False, high: float | None = None, high_open: bool = False,
                 unit: str = "") -> Any:
    """Check one number from a config file against its type and bounds.

    Parameters
    ----------
    key : str
        The key, as the error message names it (``geometry.balls``).
    value : Any
        The parsed value; booleans are rejected, integral floats accepted for integers.
    integer : bool
        Require an integer.
    low, high : float, optional
        Bounds; ``low_open``/``high_open`` make them strict.
    unit : str
        Unit shown after a bound in the message.

    Returns
    -------
    int or float

    Raises
    ------
    InputError
        Naming the key and the legal range.
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        kind = "an integer" if integer else "a number"
        raise InputError(f"{key}: must be {kind} (got {type_name(value)} {short_repr(value)})")
    if integer and not isinstance(value, int):
        if not math.isfinite(value) or not float(value).is_integer():
            raise InputError(f"{key}: must be an integer (got {value!r})")
        value = int(value)
    if not integer and not math.isfinite(value):
        raise InputError(f"{key}: must be finite (got {value!r})")
    suffix = f" {unit}" if unit else ""
    if low is not None and (value < low or (low_open and value == low)):
        raise InputError(f"{key}: must be {'>' if low_open else '>='} {low:g}{suffix} "
                         f"(got {value!r})")
    if high is not None and (value > high or (high_open and value == high)):
        raise InputError(f"{key}: must be {'<' if high_open else '<='} {high:g}{suffix} "
                         f"(got {value!r})")
    return int(value) if integer else float(value)
