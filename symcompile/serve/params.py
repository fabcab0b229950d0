"""Untrusted request input → Python values, or a `RequestError` naming the parameter and the rule.

Everything a client can send goes through here before it reaches a `Scene`: the body (UTF-8, JSON
of bounded nesting, one flat object, no repeated key), the query string (no repeated key), and
every number (finite, of bounded length, inside docs/scene.md §2's working range).  JSON numbers are kept as
their text until a rule reads them, so that a 400-digit literal is refused by its length, as the
same text in a query string is, instead of overflowing `float` (or tripping Python's 4300-digit
`int` limit inside `json.loads`).
"""

from __future__ import annotations

import json
import math
import urllib.parse
from collections.abc import Iterable
from typing import Any

NUMBER_CHARS = 40  # a float64 needs at most 24 characters; longer text is not a number a person typed
SHOWN_CHARS = 60  # how much of a bad value an error message repeats


class RequestError(ValueError):
    """A bad request: the message starts with the parameter's name; `status` is the HTTP code."""

    def __init__(self, parameter: str, message: str, status: int = 400):
        super().__init__(f"{parameter}: {message}")
        self.parameter = parameter
        self.status = status


class NumberText(str):
    """A JSON number literal, kept as text until a parameter's rule reads it."""

    def __repr__(self) -> str:
        return str(self)


def shown(value: Any) -> str:
    """`repr(value)`, cut short: an error message never echoes a whole 16 KiB body."""
    text = repr(value)
    return text if len(text) <= SHOWN_CHARS else f"{text[:SHOWN_CHARS]}… ({len(text)} characters in all)"


def _object_without_repeats(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    seen: dict[str, Any] = {}
    for key, value in pairs:
        if key in seen:
            raise RequestError(key, "is given more than once")
        seen[key] = value
    return seen


def json_object(body: bytes) -> dict[str, Any]:
    """The body of a JSON request: strict UTF-8, JSON, one object; an empty body is `{}`."""
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError as err:
        raise RequestError("body", f"is not UTF-8 (byte {err.start}: {body[err.start:err.start + 1]!r})") from None
    if not text.strip():
        return {}
    try:
        value = json.loads(text, parse_int=NumberText, parse_float=NumberText,
                           object_pairs_hook=_object_without_repeats)
    except json.JSONDecodeError as err:
        raise RequestError("body", f"is not JSON: {err}") from None
    except RecursionError:  # json's decoder recurses once per '[' or '{'
        raise RequestError("body", "is nested too deeply to be a request (it must be one flat JSON object)") from None
    if not isinstance(value, dict):
        raise RequestError("body", f"must be a JSON object, got a JSON {type(value).__name__}")
    return value


def query(raw: bytes) -> dict[str, str]:
    """A raw query string as a dict: strict UTF-8 (raw and %-escaped), a key given twice is refused
    (which of the two would count is a guess)."""
    try:
        items = urllib.parse.parse_qsl(raw.decode("utf-8"), keep_blank_values=True, errors="strict")
    except UnicodeDecodeError as err:
        raise RequestError("query", f"is not UTF-8 ({err.reason} at byte {err.start})") from None
    params: dict[str, str] = {}
    for key, value in items:
        if key in params:
            raise RequestError(key, "is given more than once in the query string")
        params[key] = value
    return params


def number(name: str, value: Any, low: float, high: float) -> float:
    """A finite real in [low, high]: a JSON/Python number, or text of at most NUMBER_CHARS characters."""
    if isinstance(value, str):
        if len(value) > NUMBER_CHARS:
            raise RequestError(name, f"must be a number of at most {NUMBER_CHARS} characters, "
                                     f"got {len(value)} characters ({value[:20]}…)")
        try:
            if "_" in value:  # Python's float reads 1_0 as 10: not a number's spelling in JSON or a form
                raise ValueError(value)
            result = float(value)
        except ValueError:
            raise RequestError(name, f"must be a number, got {shown(value)}") from None
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        try:
            result = float(value)
        except OverflowError:
            raise RequestError(name, f"must lie in [{low:g}, {high:g}], got an integer of "
                                     f"{len(str(abs(value)))} digits") from None
    else:
        raise RequestError(name, f"must be a number, got {'null' if value is None else shown(value)}")
    if not math.isfinite(result):
        raise RequestError(name, f"must be a finite number, got {shown(value)}")
    if not low <= result <= high:
        raise RequestError(name, f"must lie in [{low:g}, {high:g}], got {result:g}")
    return result


def integer(name: str, value: Any, low: int, high: int) -> int:
    result = number(name, value, low, high)
    if result != int(result):
        raise RequestError(name, f"must be an integer, got {shown(value)}")
    return int(result)


def choice(name: str, value: Any, allowed: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise RequestError(name, f"must be one of {list(allowed)}, got {shown(value)}")
    return value


def only(params: dict[str, Any], known: Iterable[str]) -> None:
    """Refuse the first unknown parameter (sorted, so the answer does not depend on key order)."""
    known = sorted(known)
    unknown = sorted(set(params) - set(known))
    if unknown:
        raise RequestError(unknown[0], f"is not a parameter (known: {', '.join(known)})")
