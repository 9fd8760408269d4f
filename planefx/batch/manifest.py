"""``DIR/manifest.jsonl``: one JSON object per line. The first line describes the latest run
(``{"planefx_batch": {...}}``: the planefx version, the options, the golden folder and the
tolerances); then one line per project of ``DIR`` (keyed by its ``output``, ``NAME.png``
relative to ``DIR``), in the order the projects first finished. A project rendered again
replaces its line. The file is rewritten atomically (:func:`planefx.editor.files.write_text`)
after every project, so a batch stopped at any moment leaves a whole manifest of what was
done. Readers that know only project lines pass over the first (it names no ``output``).

The manifest is input too (it may have been edited, or be something else by now): it must be
a regular file of at most :data:`MAX_MANIFEST_BYTES` (else :class:`BadBatchInput`); a line
that is not a JSON object naming an ``output`` (a file name), holds NaN or infinity, or nests deeper than
:data:`MAX_LINE_DEPTH` is dropped (its project is rendered again), and the run says so once.
"""
from __future__ import annotations

import json
import math
import os
import stat
from dataclasses import replace
from pathlib import Path

from planefx.editor.files import write_text
from planefx.editor.inputs import InputFileError, read_bounded
from planefx.passes.limits import DEFAULT_LIMITS

from .jobs import BadBatchInput
from .worker import file_sha256

__all__ = ["MANIFEST", "Manifest", "MAX_MANIFEST_BYTES", "HEADER_KEY"]

MANIFEST = "manifest.jsonl"
#: the largest manifest read (a project's line is about 1 kB)
MAX_MANIFEST_BYTES = 256 << 20
#: how deep a line may nest (a project's line: 3 levels)
MAX_LINE_DEPTH = 8
#: the key of the run's line
HEADER_KEY = "planefx_batch"

#: the fields a ``--check`` adds to a line
CHECK_FIELDS = ("mismatch_fraction", "compared_pixels", "mean_diff", "ok", "check_error")


def _no_constant(name: str):
    raise ValueError(f"{name} is not a number a manifest holds")


def _sound(value) -> bool:
    """Nested at most MAX_LINE_DEPTH deep, every number finite (``1e999`` decodes to
    infinity; walked without recursion)."""
    stack = [(value, 1)]
    while stack:
        v, depth = stack.pop()
        if isinstance(v, float) and not math.isfinite(v):
            return False
        if isinstance(v, (dict, list)):
            if depth > MAX_LINE_DEPTH:
                return False
            stack.extend((x, depth + 1) for x in (v.values() if isinstance(v, dict) else v))
    return True


def _line(text: str) -> dict | None:
    """The JSON object of ``text``, or None for anything a manifest does not hold."""
    if len(text) > 1 << 20:
        return None
    try:
        v = json.loads(text, parse_constant=_no_constant)
    except (ValueError, RecursionError):
        return None
    return v if isinstance(v, dict) and _sound(v) else None


def _output_name(output) -> bool:
    """Whether ``output`` can be a project's ``NAME.png`` in the folder."""
    if not isinstance(output, str) or not output or "/" in output or "\0" in output:
        return False
    try:
        os.fsencode(output)
    except UnicodeError:
        return False
    return True


class Manifest:
    """The lines of ``folder/manifest.jsonl`` by output name, and this run's first line
    (``header``: None writes none)."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.path = self.folder / MANIFEST
        self.lines: dict[str, dict] = {}
        self.header: dict | None = None
        self.dropped = 0  # lines of the file read that were not kept

    @classmethod
    def load(cls, folder: Path) -> "Manifest":
        """The manifest in ``folder`` (empty when there is none). BadBatchInput when it is
        not a regular file or is larger than MAX_MANIFEST_BYTES; OSError when it cannot be
        read. Lines that are not sound project lines are dropped (counted in ``dropped``)."""
        m = cls(folder)
        try:
            st = os.stat(m.path)
        except FileNotFoundError:
            return m
        if stat.S_ISREG(st.st_mode) and st.st_size > MAX_MANIFEST_BYTES:
            raise BadBatchInput(f"{m.path}: {st.st_size} bytes, more than a manifest holds "
                                f"(at most {MAX_MANIFEST_BYTES}); move it away to start afresh")
        try:
            raw = read_bounded(m.path, "project_bytes",  # (its size is checked above)
                               replace(DEFAULT_LIMITS, project_bytes=MAX_MANIFEST_BYTES))
        except InputFileError as e:
            raise BadBatchInput(f"{m.path}: {e.reason}") from None
        for text in raw.decode("utf-8", errors="replace").splitlines():
            if not text.strip():
                continue
            line = _line(text)
            if line is not None and _output_name(line.get("output")):
                m.lines[line["output"]] = line
            elif line is None or HEADER_KEY not in line:
                m.dropped += 1
        return m

    def get(self, output: str) -> dict | None:
        return self.lines.get(output)

    def record(self, line: dict) -> None:
        """Put ``line`` in (replacing that output's line) and rewrite the file."""
        self.lines[line["output"]] = line
        head = [] if self.header is None else [{HEADER_KEY: self.header}]
        write_text(self.path, "".join(json.dumps(v, allow_nan=False) + "\n"
                                      for v in [*head, *self.lines.values()]))

    def is_current(self, output: str, input_sha256: str | None, options: dict,
                   max_image_bytes: int) -> bool:
        """Whether ``output`` may be skipped: its line rendered without error from the same
        inputs with the same options, and the image in the folder (a regular file of at most
        ``max_image_bytes``) is the one it names."""
        line = self.lines.get(output)
        if (line is None or line.get("error") is not None or input_sha256 is None
                or line.get("input_sha256") != input_sha256 or line.get("options") != options
                or not isinstance(line.get("output_sha256"), str)):
            return False
        image = self.folder / output
        try:
            st = os.stat(image)
            return (stat.S_ISREG(st.st_mode) and st.st_size <= max_image_bytes
                    and file_sha256(image) == line["output_sha256"])
        except OSError:
            return False
