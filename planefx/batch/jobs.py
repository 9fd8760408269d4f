"""What a batch renders: the projects named on the command line (a folder: every ``*.json``
directly in it, in name order), each with its output ``DIR/NAME.png``, and the SHA-256 of its
inputs (the project file and every mesh file it names), which decides whether a later run
may skip it: read only after the checks a render makes (regular files, the budgets, mesh
paths inside the project's folder), so hashing reads nothing a render would not.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from planefx.editor.inputs import InputFileError, mesh_path, read_bounded
from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.validate import InputError, read_json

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


def _feed(h, data: bytes) -> None:
    h.update(b"%d\0" % len(data))
    h.update(data)


def input_sha256(project: Path, limits: Limits = DEFAULT_LIMITS,
                 allow_outside: bool = False) -> str | None:
    """SHA-256 over the bytes of ``project`` and of every mesh file it names (each preceded by
    its name and size; a name given twice is hashed once). Only what a render would read is read, within the same budgets: the
    project a regular file within ``project_bytes`` (its JSON within ``json_items``), each
    mesh a regular file within ``mesh_bytes`` inside the project's folder (unless
    ``allow_outside``); a mesh that is not counts as its name alone (its project fails
    anyway). None when the project cannot be read (then it is always rendered)."""
    try:
        data = read_bounded(project, "project_bytes", limits)
    except InputFileError:
        return None
    h = hashlib.sha256(b"project\0")
    _feed(h, data)
    try:
        doc = read_json(data.decode("utf-8-sig"), str(project), limits)
    except (UnicodeDecodeError, InputError):
        doc = None
    names = mesh_files(doc)
    if len(names) > limits.objects:
        return None  # over the objects budget: refused when it renders
    for name in dict.fromkeys(names):  # each file once
        h.update(b"mesh\0" + name.encode("utf-8", "replace") + b"\0")
        try:
            path = mesh_path(name, project.parent, allow_outside=allow_outside)
            _feed(h, read_bounded(path, "mesh_bytes", limits))
        except InputFileError:
            pass
    return h.hexdigest()
