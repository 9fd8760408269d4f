"""What was typed into a number field, key by key, so a refusal can say it.

Dear PyGui's number fields drop what is not part of a number as it is typed (``abc`` never
reaches the field) and clamp a typed value to their bounds, so the widget's value alone
cannot tell the user what went wrong. The key handler (:mod:`.events`) hands every key typed
into a field to :func:`key`; :mod:`.fields` then asks :func:`problem` (``'abc' is not a
number``), :func:`value` (the number as typed, for a one-number field: ``-1`` where the widget
holds its lower bound) and :func:`explain` (a refusal reading ``..., got -1`` with the text as
typed). A key that edits in place (backspace, arrows) makes the record unusable: then the
widget's value is used as it is.
"""
from __future__ import annotations

import re

__all__ = ["start", "key", "cancel", "forget", "text", "problem", "value", "explain",
           "NUMBER_CHARS"]

#: what a number can be typed with
NUMBER_CHARS = frozenset("0123456789.+-eE")
_buffers: dict[str, str | None] = {}
_cancelled: set[str] = set()


def start(tag: str) -> None:
    """The field ``tag`` was activated (typing starts from its selected text)."""
    _buffers[tag] = ""
    _cancelled.discard(tag)


def key(tag: str, ch: str | None) -> None:
    """A key typed into ``tag``: a character, or None for a key that edits in place."""
    buf = _buffers.get(tag, "")
    _buffers[tag] = None if ch is None or buf is None else buf + ch


def cancel(tag: str) -> None:
    """Escape in ``tag``: the field goes back to its value; nothing typed applies."""
    _buffers[tag] = None
    _cancelled.add(tag)


def forget(tag: str) -> None:
    """What was typed into ``tag`` has been applied (or refused): a later commit of the
    field (a click, a drag, a value set by code) uses the widget's value, not these keys."""
    _buffers.pop(tag, None)


def cancelled(tag: str) -> bool:
    return tag in _cancelled


def text(tag: str) -> str | None:
    """What was typed into ``tag`` since it was activated (None: unknown or nothing)."""
    return _buffers.get(tag) or None


def problem(tag: str) -> str | None:
    """``'abc' is not a number`` when what was typed into a number field is not one."""
    typed = text(tag)
    if typed is None:
        return None
    try:
        float(typed)
    except ValueError:
        return f"{typed!r} is not a number"
    return None


def value(tag: str, kind: str, widget_value):
    """The value to apply: for a one-number field (``float``, ``int``) the number as typed
    when it is one (the widget may hold it clamped), else the widget's value."""
    typed = text(tag)
    if typed is None or kind not in ("float", "int"):
        return widget_value
    try:
        number = float(typed)
    except ValueError:
        return widget_value
    if kind == "int":
        return int(number) if number.is_integer() else number
    return number


def explain(tag: str, message: str) -> str:
    """``message`` with the value as typed in place of the value read back."""
    typed = text(tag)
    if typed is None or problem(tag) is not None:
        return message
    if re.search(r", got [^,]*$", message):
        return re.sub(r", got [^,]*$", f", got {typed}", message)
    return f"{message} (typed {typed})"
