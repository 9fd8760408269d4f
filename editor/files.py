"""Writing files safely: every output of planefx (projects, PNGs, stats, bench tables) goes
through :func:`atomic_write`, so a failure never leaves a half-written file.

The data goes to a temporary file in the target's folder, is flushed and fsync'ed, gets the
mode the target has (a new file: 0o666 minus the umask, as ``open`` would give), and is
renamed over the target; the rename is made durable by an fsync of the folder where the
system allows it. On any failure the target is untouched and the temporary file removed.

:func:`check_outputs` is what a command runs before it renders: an output that is a
directory, that cannot be created in its folder, that is one of the command's inputs (the
project, a mesh file) or that another output names too is refused with one line, so a long
render never ends in a write error or replaces its own input.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Callable, Iterable

__all__ = ["atomic_write", "write_text", "write_json", "save_png", "OutputPathError",
           "check_outputs"]


def _new_file_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def atomic_write(path, write: Callable[[Path], None]) -> None:
    """Call ``write(tmp_path)`` to fill a temporary file beside ``path``, then put it in
    ``path``'s place. OSError (e.g. IsADirectoryError for a folder, FileNotFoundError for a
    missing folder) before anything is written when ``path`` cannot be a file."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise IsADirectoryError(21, "is a directory", str(path))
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
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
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


def save_png(image, path) -> None:
    """Write (h, w, 3) uint8 ``image`` (top row first) as an 8-bit RGB PNG, atomically."""
    import numpy as np
    from PIL import Image
    a = np.asarray(image)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"expected an (H, W, 3) uint8 image, got {a.dtype} {a.shape}")
    img = Image.fromarray(np.ascontiguousarray(a), "RGB")
    atomic_write(path, lambda tmp: img.save(tmp, format="PNG"))


class OutputPathError(ValueError):
    """An output path a command must not write; ``str(e)`` is the line to print."""


def check_outputs(outputs: dict[str, object], inputs: Iterable = ()) -> None:
    """Refuse (:class:`OutputPathError`) outputs that cannot or must not be written, before
    anything is rendered. ``outputs`` maps what names each output (``"-o"``, ``"--stats"``)
    to its path (None: not asked for); ``inputs`` are the files the command reads. Paths are
    compared with every symlink followed."""
    taken = {os.path.realpath(os.fspath(p)): None for p in inputs}
    for option, path in outputs.items():
        if path is None:
            continue
        path = Path(path)
        where = f"{option} {path}"
        if path.is_dir():
            raise OutputPathError(f"{where}: is a directory (name the file to write)")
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
