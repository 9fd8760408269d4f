"""What a batch renders: the projects named on the command line (a folder: every ``*.json``
directly in it, in name order), each with its output ``DIR/NAME.png``, and the SHA-256 of its
inputs (the project file and every mesh file it names), which decides whether a later run
may skip it.
"""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

__all__ = ["BadBatchInput", "Job", "collect", "input_sha256"]


class BadBatchInput(ValueError):
    """Bad command-line input for ``planefx batch``; the message is the one line to print."""


@dataclass(frozen=True)
class Job:
    """One project of a batch: ``name`` (the file's stem, the output's name), ``project`` (the
    path as named on the command line)."""

    name: str
    project: Path

    @property
    def output_name(self) -> str:
        return f"{self.name}.png"


def collect(paths) -> list[Job]:
    """The jobs for ``paths`` (project files and folders), in command-line order, each project
    once. BadBatchInput for a path that does not exist, a folder without ``*.json`` files,
    or two projects that would write the same ``NAME.png``."""
    jobs: list[Job] = []
    seen: dict[Path, Job] = {}
    by_name: dict[str, Job] = {}
    for arg in paths:
        p = Path(arg)
        if p.is_dir():
            found = sorted(q for q in p.glob("*.json") if q.is_file())
            if not found:
                raise BadBatchInput(f"{arg}: no *.json project files in this folder")
        elif p.is_file():
            found = [p]
        elif p.exists():
            raise BadBatchInput(f"{arg}: not a regular file or a folder")
        else:
            raise BadBatchInput(f"{arg}: no such file or folder")
        for q in found:
            key = q.resolve()
            if key in seen:
                continue
            job = Job(q.stem, q)
            other = by_name.get(job.name)
            if other is not None:
                raise BadBatchInput(f"{other.project} and {q} would both write "
                                    f"{job.output_name} (rename one)")
            seen[key] = by_name[job.name] = job
            jobs.append(job)
    if not jobs:
        raise BadBatchInput("no projects to render")
    return jobs


def mesh_files(doc) -> list[str]:
    """The ``objects[*].mesh.file`` strings of a decoded project document, in file order;
    anything malformed is passed over (the loader reports it when the project renders)."""
    objects = doc.get("objects") if isinstance(doc, dict) else None
    out = []
    for obj in objects if isinstance(objects, list) else []:
        mesh = obj.get("mesh") if isinstance(obj, dict) else None
        f = mesh.get("file") if isinstance(mesh, dict) else None
        if isinstance(f, str):
            out.append(f)
    return out


#: a project file larger than this is hashed but not parsed for mesh names: its
#: ``input_sha256`` is None, so it is never skipped (always rendered again)
MAX_PARSED_BYTES = 64 << 20


def _hash_file(h, tag: bytes, path: Path) -> bool:
    """Feed ``tag``, the size and the bytes of regular file ``path`` to ``h``; False (and
    nothing fed but ``tag``) when it is not a readable regular file."""
    h.update(tag + b"\0")
    try:
        if not path.is_file():
            return False
        with open(path, "rb") as fh:
            h.update(b"%d\0" % os.fstat(fh.fileno()).st_size)
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return False
    return True


def input_sha256(project: Path) -> str | None:
    """SHA-256 over the bytes of ``project`` and of every mesh file it names (each preceded by
    its name and size); a missing mesh file counts as its name alone. None when the project
    cannot be read or is too large to look for mesh names in (then it is always rendered)."""
    h = hashlib.sha256()
    if not _hash_file(h, b"project", project):
        return None
    try:
        if project.stat().st_size > MAX_PARSED_BYTES:
            return None
        doc = json.loads(project.read_bytes().decode("utf-8-sig"))
    except (OSError, ValueError):
        doc = None
    for name in mesh_files(doc):
        path = Path(name) if Path(name).is_absolute() else project.parent / name
        _hash_file(h, b"mesh\0" + name.encode("utf-8", "replace"), path)
    return h.hexdigest()
