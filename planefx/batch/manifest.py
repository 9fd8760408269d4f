"""``DIR/manifest.jsonl``: one JSON object per line, one line per project of ``DIR`` (keyed
by its ``output``, ``NAME.png`` relative to ``DIR``), in the order the projects first
finished. A project rendered again replaces its line. The file is rewritten atomically
(:func:`planefx.editor.files.write_text`) after every project, so a batch stopped at any
moment leaves a whole manifest of what was done.
"""
from __future__ import annotations

import json
from pathlib import Path

from planefx.editor.files import write_text

from .worker import file_sha256

__all__ = ["MANIFEST", "Manifest"]

MANIFEST = "manifest.jsonl"

#: the fields a ``--check`` adds to a line
CHECK_FIELDS = ("mismatch_fraction", "compared_pixels", "ok", "check_error")


class Manifest:
    """The lines of ``folder/manifest.jsonl`` by output name."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.path = self.folder / MANIFEST
        self.lines: dict[str, dict] = {}

    @classmethod
    def load(cls, folder: Path) -> "Manifest":
        """The manifest in ``folder`` (empty when there is none). Lines that are not JSON
        objects naming an ``output`` are dropped (their projects are rendered again).
        OSError when the file exists but cannot be read."""
        m = cls(folder)
        if not m.path.exists():
            return m
        for text in m.path.read_text(encoding="utf-8", errors="replace").splitlines():
            try:
                line = json.loads(text)
            except ValueError:
                continue
            if isinstance(line, dict) and isinstance(line.get("output"), str):
                m.lines[line["output"]] = line
        return m

    def get(self, output: str) -> dict | None:
        return self.lines.get(output)

    def record(self, line: dict) -> None:
        """Put ``line`` in (replacing that output's line) and rewrite the file."""
        self.lines[line["output"]] = line
        write_text(self.path, "".join(json.dumps(v, allow_nan=False) + "\n"
                                      for v in self.lines.values()))

    def is_current(self, output: str, input_sha256: str | None, options: dict) -> bool:
        """Whether ``output`` may be skipped: its line rendered without error from the same
        inputs with the same options, and the image in the folder is the one it names."""
        line = self.lines.get(output)
        if (line is None or line.get("error") is not None or input_sha256 is None
                or line.get("input_sha256") != input_sha256 or line.get("options") != options
                or not isinstance(line.get("output_sha256"), str)):
            return False
        image = self.folder / output
        try:
            return image.is_file() and file_sha256(image) == line["output_sha256"]
        except OSError:
            return False
