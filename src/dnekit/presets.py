"""The checks every option goes through: a choice among fixed values, a number."""

from __future__ import annotations

import argparse
from collections.abc import Iterable

from .errors import ParameterError


def check_choice(name: str, value: str, valid: Iterable[str]) -> None:
    """Raise a ParameterError naming the option and its valid values when `value` is not
    one of them.

    Examples
    --------
    >>> check_choice("preset", "molar", ("molar", "doolkit"))
    >>> check_choice("preset", "R", ("molar", "doolkit"))
    Traceback (most recent call last):
    ...
    dnekit.errors.ParameterError: unknown preset 'R'; choose one of molar, doolkit
    """
    valid = tuple(valid)
    if value not in valid:
        raise ParameterError(f"unknown {name} {value!r}; choose one of {', '.join(valid)}")


def real(text: str) -> float:
    """A number given on the command line: what float() reads, but without the digit
    separators Python allows ("1_0" is not 10).

    Examples
    --------
    >>> real("0.08"), real("1e-3")
    (0.08, 0.001)
    >>> real("1_0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: not a number: '1_0'
    """
    if "_" in text:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}")
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
