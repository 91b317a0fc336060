"""Checks of options and query arguments, with one wording for every message.

Options configure a planner, a builder or a conversion (``reduced=``, ``kind=``,
``resolution=``): a bad one raises :class:`~polyplan.InvalidOptionError`. Query arguments are
the points and the budget of one query: a bad one raises :class:`~polyplan.InvalidQueryError`.
Every message names the argument, says what it must be, shows the value given and, where it
helps, how to fix it::

    reduced must be True or False, got 'yes'
    kind must be one of ('trapezoidal', 'triangulated'), got 'trapezoids'
    clearance must be a finite number >= 0 or None, got -1.0; give the distance to keep ...

Examples
--------
>>> check_choice("kind", "triangulated", ("trapezoidal", "triangulated"))
'triangulated'
>>> check_number("radius", -1, minimum=0)
Traceback (most recent call last):
...
polyplan.errors.InvalidOptionError: radius must be a finite number >= 0, got -1
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from polyplan.errors import InvalidOptionError, InvalidQueryError

__all__ = ["check_flag", "check_choice", "check_int", "check_number", "check_pair",
           "check_points", "check_type", "check_budget", "check_xy", "as_xy", "option_error"]


def option_error(name: str, requirement: str, value: Any, fix: str = "") -> InvalidOptionError:
    """The error for option ``name``: ``"<name> must be <requirement>, got <value>[; fix]"``."""
    return InvalidOptionError(f"{name} must be {requirement}, got {value!r:.120}"
                              + (f"; {fix}" if fix else ""))


def check_type(name: str, value: Any, cls: type | tuple[type, ...], what: str,
               fix: str = "") -> Any:
    """``value`` itself; it must be an instance of ``cls`` (described as ``what``, e.g.
    ``"a polyplan.PolygonMap"``). The message names the type given, not its value."""
    if not isinstance(value, cls):
        raise InvalidOptionError(f"{name} must be {what}, got {type(value).__name__}"
                                 + (f"; {fix}" if fix else ""))
    return value


def check_flag(name: str, value: Any) -> bool:
    """``value`` as a bool; it must be ``True`` or ``False`` (numpy bools too)."""
    if not isinstance(value, bool | np.bool_):
        raise option_error(name, "True or False", value)
    return bool(value)


def check_choice(name: str, value: Any, choices: Sequence[Any], fix: str = "") -> Any:
    """``value`` itself; it must be one of ``choices``."""
    try:
        ok = value in choices
    except TypeError:  # an unhashable value against a set or a dict of choices
        ok = False
    if not ok:
        raise option_error(name, f"one of {tuple(choices)!r}", value, fix)
    return value


def check_int(name: str, value: Any, *, minimum: int | None = None, fix: str = "") -> int:
    """``value`` as an int; it must be an integer (not a bool) >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) \
            or (minimum is not None and value < minimum):
        what = "an integer" if minimum is None else f"an integer >= {minimum}"
        raise option_error(name, what, value, fix)
    return int(value)


def check_number(name: str, value: Any, *, minimum: float | None = None,
                 above: float | None = None, maximum: float | None = None,
                 allow_none: bool = False, fix: str = "") -> float | None:
    """``value`` as a float; it must be a finite real number, ``>= minimum``, ``> above`` and
    ``<= maximum`` when those are given (``None`` passes through when ``allow_none``)."""
    if value is None and allow_none:
        return None
    ok = not isinstance(value, bool | np.bool_) and isinstance(value, int | float | np.number) \
        and not isinstance(value, complex | np.complexfloating) and math.isfinite(value) \
        and (minimum is None or value >= minimum) and (above is None or value > above) \
        and (maximum is None or value <= maximum)
    if not ok:
        what = "a finite number"
        if minimum is not None:
            what += f" >= {minimum:g}"
        if above is not None:
            what += f" > {above:g}"
        if maximum is not None:
            what += f" <= {maximum:g}"
        if allow_none:
            what += " or None"
        raise option_error(name, what, value, fix)
    return float(value)


def check_budget(max_expansions: Any) -> int:
    """A query's ``max_expansions`` as an int, -1 for no budget.

    Raises
    ------
    InvalidQueryError
        Unless it is None or a positive integer (a bool is not).
    """
    if max_expansions is None:
        return -1
    if isinstance(max_expansions, bool) or not isinstance(max_expansions, int | np.integer) \
            or max_expansions < 1:
        raise InvalidQueryError(
            f"max_expansions must be a positive integer or None, got {max_expansions!r}"
        )
    # A budget beyond what a compiled counter holds is no budget.
    return min(int(max_expansions), 2**62)


#: Number types whose values a query point's pair holds as they are (bool, a subclass of int,
#: goes the general way, which takes it too).
_PLAIN_NUMBERS = frozenset((float, int, np.float64))


def as_xy(point: Any) -> np.ndarray | None:
    """A query point as a float array of shape (2,), or None unless it is a pair of finite
    numbers (:func:`check_xy` without the error).

    Examples
    --------
    >>> as_xy((1, 2.5)).tolist(), as_xy((1, float("nan")))
    ([1.0, 2.5], None)
    """
    tp = type(point)
    if tp is tuple or tp is list:
        # A plain pair of numbers, the usual query point: a tenth of the array route.
        if len(point) == 2:
            x, y = point
            if type(x) in _PLAIN_NUMBERS and type(y) in _PLAIN_NUMBERS:
                x, y = float(x), float(y)
                if math.isfinite(x) and math.isfinite(y):
                    return np.array((x, y))
                return None
    elif tp is np.ndarray and point.shape == (2,) and point.dtype == np.float64:
        x, y = point.tolist()
        return point.reshape(-1) if math.isfinite(x) and math.isfinite(y) else None
    try:
        p = np.asarray(point, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if p.shape != (2,) or not np.isfinite(p).all():
        return None
    return p


def check_xy(point: Any, role: str = "point") -> np.ndarray:
    """A query point as a float array of shape (2,).

    Raises
    ------
    InvalidQueryError
        Unless ``point`` is a pair of finite numbers; the message names the ``role``
        (``"start"``, ``"goal"``).
    """
    p = as_xy(point)
    if p is None:
        raise InvalidQueryError(f"{role} must be a pair of finite numbers (x, y), got "
                                f"{point!r:.120}")
    return p


def check_points(points: Any, what: str = "points") -> np.ndarray:
    """World points as a float array of shape (N, 2); one point ``(x, y)`` gives (1, 2).

    Raises
    ------
    InvalidQueryError
        Unless they are (x, y) pairs of finite numbers; the message names ``what``.

    Examples
    --------
    >>> check_points((1, 2)).tolist(), check_points([(0, 0), (3, 4)]).shape
    ([[1.0, 2.0]], (2, 2))
    """
    try:
        pts = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidQueryError(f"{what} must be (x, y) pairs, got {points!r:.80}") from exc
    if pts.ndim == 1 and pts.shape == (2,):
        pts = pts[None, :]
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InvalidQueryError(f"{what} must have shape (N, 2) or (2,), got {pts.shape}")
    if not np.isfinite(pts).all():
        raise InvalidQueryError(f"{what} holds a non-finite coordinate; all must be finite")
    return pts


def check_pair(name: str, value: Any) -> tuple[float, float]:
    """Two finite numbers > 0 (a figure size, say) as floats.

    Examples
    --------
    >>> check_pair("figsize", [6, 4])
    (6.0, 4.0)
    """
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise option_error(name, "two numbers > 0 such as (6, 4)", value) from None
    return (check_number(name, a, above=0), check_number(name, b, above=0))
