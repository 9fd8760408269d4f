"""A private X server for GUI tests and benchmarks: Xvfb on a free display, and screenshots.

:func:`usable_display` says whether ``$DISPLAY`` already answers; :class:`Xvfb` starts one
with ``-displayfd`` (the server picks a free display number and writes it back) and kills it
on :meth:`stop`. :func:`screenshot` grabs the root window with ``xwd`` and parses the XWD
file itself (no ImageMagick needed), returning (H, W, 3) uint8, top row first.
"""
from __future__ import annotations

import os
import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np

SCREEN = "1280x800x24"


def usable_display(display: str | None) -> bool:
    """True when an X server answers on ``display`` (checked with ``xwd -root``, which the
    screenshots need anyway)."""
    if not display or shutil.which("xwd") is None:
        return False
    r = subprocess.run(["xwd", "-root", "-silent", "-display", display], stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, timeout=20)
    return r.returncode == 0


class Xvfb:
    """``Xvfb -displayfd`` on a free display with GLX; ``display`` is ``":N"``."""

    def __init__(self, screen: str = SCREEN):
        if shutil.which("Xvfb") is None:
            raise RuntimeError("Xvfb is not installed (Debian package xvfb; scripts/setup.sh "
                               "installs it)")
        read_fd, write_fd = os.pipe()
        self.proc = subprocess.Popen(
            ["Xvfb", "-displayfd", str(write_fd), "-screen", "0", screen, "+extension", "GLX",
             "-nolisten", "tcp", "-noreset"],
            pass_fds=(write_fd,), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        os.close(write_fd)
        with os.fdopen(read_fd) as fh:
            number = fh.readline().strip()
        if not number:
            err = self.proc.stderr.read().decode(errors="replace")[-500:] if self.proc.stderr else ""
            self.proc.kill()
            raise RuntimeError(f"Xvfb did not start: {err}")
        self.display = f":{number}"

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def read_xwd(data: bytes) -> np.ndarray:
    """Decode an XWD (X Window Dump, version 7, ZPixmap, 24/32 bits per pixel) to (H, W, 3)."""
    header = struct.unpack(">25I", data[:100])
    header_size, version, pixmap_format, depth, width, height = header[:6]
    byte_order, bits_per_pixel, bytes_per_line = header[7], header[11], header[12]
    red_mask, green_mask, blue_mask = header[14:17]
    ncolors = header[19]
    if version != 7 or pixmap_format != 2 or bits_per_pixel not in (24, 32):
        raise ValueError(f"unsupported XWD: version {version}, format {pixmap_format}, "
                         f"{bits_per_pixel} bits per pixel")
    offset = header_size + 12 * ncolors
    bpp = bits_per_pixel // 8
    rows = np.frombuffer(data, dtype=np.uint8, count=bytes_per_line * height, offset=offset)
    rows = rows.reshape(height, bytes_per_line)[:, :width * bpp].reshape(height, width, bpp)
    if bpp == 4:
        px = rows.view(">u4" if byte_order else "<u4")[..., 0].astype(np.uint32)
    else:
        b = rows.astype(np.uint32)
        px = (b[..., 0] << 16 | b[..., 1] << 8 | b[..., 2]) if byte_order else \
             (b[..., 2] << 16 | b[..., 1] << 8 | b[..., 0])
    out = np.empty((height, width, 3), dtype=np.uint8)
    for i, mask in enumerate((red_mask, green_mask, blue_mask)):
        shift = (mask & -mask).bit_length() - 1
        out[..., i] = (px & mask) >> shift
    return out


def screenshot(display: str, path: Path | None = None) -> np.ndarray:
    """The whole screen of ``display`` as (H, W, 3) uint8; the raw ``.xwd`` is kept at
    ``path`` when given (a test artefact)."""
    data = subprocess.run(["xwd", "-root", "-silent", "-display", display], check=True,
                          stdout=subprocess.PIPE, timeout=30).stdout
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_bytes(data)
    return read_xwd(data)
