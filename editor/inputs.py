"""Reading input files that may come from someone else (SPEC "Limits and trust").

- :func:`read_bounded` reads a project or mesh file: a path that is not a regular file (a
  FIFO, a device such as ``/dev/zero``, a directory, a socket) is refused before it is opened
  for reading; the file is opened without blocking and checked again once open (the name
  may point elsewhere by then); at most ``max_bytes`` are read, and a larger file is refused
  from its size before reading.
- :func:`read_json_file` reads a JSON file that way (UTF-8, a BOM allowed) and decodes it
  (:func:`passes.validate.read_json`, within the ``json_items`` budget:
  :func:`passes.validate.scan` the result before use).
- :func:`mesh_path` resolves a project's mesh path and keeps it inside the project's folder:
  the path as written and the path with every symlink followed must both lie inside, or it is
  refused (unless allowed), in the same words whether or not the file exists, so an error
  never tells which files exist outside the folder.

Errors are :class:`InputFileError` whose ``reason`` is the words for the user's one line.
"""
from __future__ import annotations

import os
import stat
from pathlib import Path

from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.validate import InputError, read_json

__all__ = ["InputFileError", "kind_of", "read_bounded", "read_json_file", "path_text_problem",
           "mesh_path", "OUTSIDE_HINT"]

#: How a user lets meshes outside the project's folder in (said in the refusal).
OUTSIDE_HINT = "allow it with --allow-outside-meshes or the editor's setting"


class InputFileError(ValueError):
    """An input file that cannot be read safely; ``reason`` says why, in words."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def path_text_problem(text: str) -> str | None:
    """Why ``text`` cannot name a file (a NUL character, text the file system cannot
    encode, such as a lone surrogate), or None."""
    if "\0" in text:
        return "contains a NUL character"
    try:
        os.fsencode(text)
    except UnicodeError:
        return "is not valid text for a file name (a lone surrogate?)"
    return None


_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
          (stat.S_ISCHR, "a device"), (stat.S_ISBLK, "a device"), (stat.S_ISSOCK, "a socket"))


def kind_of(mode: int) -> str | None:
    """None for a regular file's ``st_mode``, else what the file is ("a named pipe (FIFO)")."""
    if stat.S_ISREG(mode):
        return None
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def _not_regular(mode: int) -> str | None:
    what = kind_of(mode)
    return None if what is None else f"cannot read (it is {what}, not a regular file)"


def read_bounded(path, budget: str, limits: Limits = DEFAULT_LIMITS) -> bytes:
    """The bytes of the regular file at ``path``, at most the ``budget`` of ``limits`` of
    them (``"project_bytes"``, ``"mesh_bytes"``). :class:`InputFileError` otherwise."""
    max_bytes = getattr(limits, budget)
    text = os.fspath(path)
    problem = path_text_problem(text)
    if problem:
        raise InputFileError(f"cannot read (the path {problem})")
    try:
        wrong = _not_regular(os.stat(text).st_mode)
        if wrong:
            raise InputFileError(wrong)
        fd = os.open(text, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
        try:
            st = os.fstat(fd)
            wrong = _not_regular(st.st_mode)
            if wrong:
                raise InputFileError(wrong)
            if st.st_size > max_bytes:
                raise InputFileError(limits.over(budget, f"{st.st_size} bytes"))
            chunks, left = [], max_bytes + 1
            while left > 0:
                chunk = os.read(fd, min(left, 1 << 20))
                if not chunk:
                    break
                chunks.append(chunk)
                left -= len(chunk)
        finally:
            os.close(fd)
    except OSError as e:
        raise InputFileError(f"cannot read ({e.strerror or type(e).__name__})") from None
    data = b"".join(chunks)
    if len(data) > max_bytes:  # it grew after the size was checked
        raise InputFileError(limits.over(budget, f"more than {max_bytes} bytes"))
    return data


def read_json_file(path, budget: str, limits: Limits = DEFAULT_LIMITS):
    """The decoded JSON of the file at ``path`` (:func:`read_bounded` within ``budget``);
    an unreadable file, text that is not UTF-8 or invalid JSON is an :class:`InputError` of
    ``str(path)`` with no JSON path."""
    file = str(path)
    try:
        raw = read_bounded(path, budget, limits)
    except InputFileError as e:
        raise InputError(file, None, e.reason) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(file, None, f"cannot read (not UTF-8 text: byte {e.start})") from None
    return read_json(text, file, limits)


def _inside(path: str, folder: str) -> bool:
    return path == folder or path.startswith(folder.rstrip(os.sep) + os.sep)


def mesh_path(file: str, base_dir, *, allow_outside: bool = False) -> Path:
    """Where mesh ``file`` (as a project writes it: relative to ``base_dir``, or absolute) is,
    with symlinks followed. Refused (:class:`InputFileError`) when its text cannot name a file
    or, unless ``allow_outside``, when it lies outside ``base_dir`` as written or once
    resolved. A symlink loop is left to the read to report."""
    problem = path_text_problem(file)
    if problem:
        raise InputFileError(f"the path {problem}")
    base = os.path.abspath(os.fspath(base_dir))
    written = os.path.normpath(os.path.join(base, file))
    real = os.path.realpath(written)
    if not allow_outside and not (_inside(written, base)
                                  and _inside(real, os.path.realpath(base))):
        raise InputFileError(f"is outside the project's folder (symlinks followed); "
                             f"{OUTSIDE_HINT}")
    return Path(real)
