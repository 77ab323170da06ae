"""The one check every option with a fixed set of values goes through."""

from __future__ import annotations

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
