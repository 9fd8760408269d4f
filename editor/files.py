"""Writing files safely: every output of planefx (projects, PNGs, stats, bench tables) goes
through :func:`atomic_write`, so a failure never leaves a half-written file.

The data goes to a temporary file in the target's folder, is flushed and fsync'ed, gets the
mode the target has (a new file: 0o666 minus the umask, as ``open`` would give), and is
renamed over the target; the rename is made durable by an fsync of the folder where the
system allows it. On any failure the target is untouched and the temporary file removed.

:func:`check_outputs` is what a command runs before it renders: an output that exists and
is not a regular file (a directory, a FIFO, a device such as ``/dev/null``, a socket; symlinks
followed), that cannot be created in its folder, that is one of the command's inputs (the
project, a mesh file) or that another output names too is refused with one line, so a long
render never ends in a write error or replaces its own input or a device. It returns the
outputs as absolute paths, fixed when the command starts (code that changes the working
directory later moves nothing). :func:`atomic_write` checks the file type again when it
writes.
"""
from __future__ import annotations

import errno
import json
import os
import tempfile
from pathlib import Path
from typing import Callable, Iterable

from .inputs import kind_of

__all__ = ["atomic_write", "write_text", "write_json", "save_png", "OutputPathError",
           "check_outputs", "not_regular"]


def _new_file_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def not_regular(path) -> str | None:
    """What ``path`` is when it exists and is not a regular file, symlinks followed ("a
    device"); None for a regular file or a path that does not exist yet (a new file)."""
    try:
        return kind_of(os.stat(path).st_mode)
    except (FileNotFoundError, NotADirectoryError):
        return None


def atomic_write(path, write: Callable[[Path], None]) -> None:
    """Call ``write(tmp_path)`` to fill a temporary file beside ``path``, then put it in
    ``path``'s place. OSError (IsADirectoryError for a folder, EINVAL for a FIFO, a device or
    a socket, FileNotFoundError for a missing folder) before anything is written when
    ``path`` cannot be a file; an OSError while writing names ``path``."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    kind = not_regular(path)
    if kind == "a directory":
        raise IsADirectoryError(errno.EISDIR, "is a directory", str(path))
    if kind is not None:
        raise OSError(errno.EINVAL, f"it is {kind}, not a regular file", str(path))
    if not folder.is_dir():
        raise FileNotFoundError(2, "no such directory", str(folder))
    try:
        mode = os.stat(path).st_mode & 0o7777
    except OSError:
        mode = _new_file_mode()
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    os.close(fd)
    try:
        write(Path(tmp))
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException as e:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(e, OSError) and not e.filename:  # (a full disk while PIL writes)
            raise OSError(e.errno, e.strerror or str(e), str(path)) from e
        raise
    try:  # make the rename itself durable (best effort: not possible everywhere)
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:
        pass


def write_text(path, text: str) -> None:
    """``text`` as UTF-8 with ``\\n`` line ends, atomically."""
    data = text.encode("utf-8")
    atomic_write(path, lambda tmp: tmp.write_bytes(data))


def write_json(path, doc) -> None:
    """``doc`` as indented JSON (NaN refused), atomically."""
    write_text(path, json.dumps(doc, indent=2, allow_nan=False) + "\n")


#: zlib level of the PNGs written (Blender's default, "15 %", is about the same): at 4096x2048
#: level 2 writes the bundled projects in 0.38-0.45 s against 0.59-0.97 s at PIL's default 6,
#: for files 1.3-1.6x as large
PNG_COMPRESS_LEVEL = 2


def save_png(image, path) -> None:
    """Write (h, w, 3) uint8 ``image`` (top row first) as an 8-bit RGB PNG, atomically
    (zlib level :data:`PNG_COMPRESS_LEVEL`)."""
    import numpy as np
    from PIL import Image
    a = np.asarray(image)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"expected an (H, W, 3) uint8 image, got {a.dtype} {a.shape}")
    img = Image.fromarray(np.ascontiguousarray(a), "RGB")
    atomic_write(path, lambda tmp: img.save(tmp, format="PNG",
                                            compress_level=PNG_COMPRESS_LEVEL))


class OutputPathError(ValueError):
    """An output path a command must not write; ``str(e)`` is the line to print."""


def check_outputs(outputs: dict[str, object], inputs: Iterable = ()) -> dict[str, Path]:
    """Refuse (:class:`OutputPathError`) outputs that cannot or must not be written, before
    anything is rendered. ``outputs`` maps what names each output (``"-o"``, ``"--stats"``)
    to its path (None: not asked for); ``inputs`` are the files the command reads. Paths are
    compared with every symlink followed. Returns the outputs asked for as absolute paths
    (resolved against the working directory now: write those)."""
    taken = {os.path.realpath(os.fspath(p)): None for p in inputs}
    resolved = {}
    for option, path in outputs.items():
        if path is None:
            continue
        path = Path(path)
        where = f"{option} {path}"
        try:
            kind = not_regular(path)
        except (OSError, ValueError) as e:  # a symlink loop, a name too long, a NUL byte
            raise OutputPathError(f"{where}: cannot write "
                                  f"({getattr(e, 'strerror', None) or e})") from None
        if kind == "a directory":
            raise OutputPathError(f"{where}: is a directory (name the file to write)")
        if kind is not None:
            raise OutputPathError(f"{where}: is {kind}, not a regular file (only regular "
                                  f"files are written)")
        folder = path.parent if str(path.parent) else Path(".")
        if not folder.is_dir():
            raise OutputPathError(f"{where}: cannot write (no such directory {folder})")
        try:  # the surest test, for any user (root ignores permission bits)
            fd, probe = tempfile.mkstemp(prefix=".planefx-probe-", dir=folder)
            os.close(fd)
            os.unlink(probe)
        except OSError as e:
            raise OutputPathError(f"{where}: cannot write in {folder} "
                                  f"({e.strerror or type(e).__name__})") from None
        real = os.path.realpath(path)
        if real in taken:
            other = taken[real]
            raise OutputPathError(f"{where}: " + ("is an input of this command (writing it "
                                                  "would replace it)" if other is None else
                                                  f"is also the file of {other}"))
        taken[real] = option
        resolved[option] = Path(os.path.abspath(path))
    return resolved
