"""Output paths (issue 13): refused before rendering when they cannot or must not be
written; PNG and stats get the umask's mode and are fsync'ed before the rename."""
from __future__ import annotations

import json
import os
import stat

import pytest

from planefx.editor import files

from hostile_cases import listing, minimal, refused, rendered, run_cli, write_project

TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


@pytest.fixture
def project(tmp_path):
    return write_project(tmp_path, minimal())


def test_output_naming_the_project_is_refused(project):
    before = project.read_bytes()
    refused(run_cli("render", project, "-o", project), "-o", "is an input of this command")
    refused(run_cli("render", project, "-o", project.with_name("o.png"), "--stats", project),
            "--stats", "is an input of this command")
    assert project.read_bytes() == before and listing(project.parent) == ["p.json"]


def test_output_through_a_symlink_to_the_project_is_refused(project):
    os.symlink(project, project.with_name("alias.png"))
    refused(run_cli("render", project, "-o", project.with_name("alias.png")), "is an input")


def test_output_naming_a_mesh_file_is_refused(tmp_path):
    (tmp_path / "m.obj").write_text(TRI)
    p = write_project(tmp_path, minimal(objects=[{"name": "m", "mesh": {"file": "m.obj"}}]))
    refused(run_cli("render", p, "-o", tmp_path / "m.obj"), "is an input of this command")
    assert (tmp_path / "m.obj").read_text() == TRI


def test_png_and_stats_must_differ(project):
    out = project.with_name("o.png")
    refused(run_cli("render", project, "-o", out, "--stats", out), "--stats",
            "is also the file of -o")
    assert listing(project.parent) == ["p.json"]


def test_an_output_that_is_a_directory(project):
    refused(run_cli("render", project, "-o", project.parent), "-o", "is a directory")
    refused(run_cli("render", project, "-o", project.with_name("o.png"), "--stats",
                    project.parent), "--stats", "is a directory")


@pytest.mark.parametrize("folder", ["/proc", "/sys"])
def test_an_output_folder_that_cannot_be_written_is_refused_before_rendering(project, folder):
    o = run_cli("render", project, "-o", f"{folder}/o.png")
    refused(o, f"-o {folder}/o.png: cannot write in {folder}")
    assert "rendered" not in o.stdout


def test_a_missing_output_folder(project):
    refused(run_cli("render", project, "-o", project.parent / "no" / "o.png"),
            "cannot write (no such directory")


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_png_and_stats_modes_follow_the_umask(project, umask, mode):
    old = os.umask(umask)
    try:
        o = run_cli("render", project, "-o", project.with_name("o.png"), "--stats",
                    project.with_name("s.json"))
    finally:
        os.umask(old)
    rendered(o, project.with_name("o.png"))
    for name in ("o.png", "s.json"):
        assert stat.S_IMODE(os.stat(project.with_name(name)).st_mode) == mode, name
    assert json.loads(project.with_name("s.json").read_text())["width"] == 32


def test_outputs_are_fsynced_before_the_rename(tmp_path, monkeypatch):
    """A spy on os.fsync and os.replace (the real calls still happen)."""
    calls = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(os, "fsync", lambda fd: (calls.append("fsync"), real_fsync(fd))[1])
    monkeypatch.setattr(os, "replace",
                        lambda a, b: (calls.append(("replace", os.path.basename(b))),
                                      real_replace(a, b))[1])
    files.write_text(tmp_path / "a.txt", "hello")
    assert calls[0] == "fsync" and calls[1] == ("replace", "a.txt")
    assert calls[2:] == ["fsync"]  # the folder, making the rename durable


def test_check_outputs_is_a_function_batch_can_call(tmp_path):
    (tmp_path / "in.json").write_text("{}")
    files.check_outputs({"a": tmp_path / "x.png", "b": tmp_path / "y.png"},
                        inputs=[tmp_path / "in.json"])
    with pytest.raises(files.OutputPathError, match="b .*y.png: is also the file of a"):
        files.check_outputs({"a": tmp_path / "y.png", "b": tmp_path / "y.png"})
    assert listing(tmp_path) == ["in.json"]  # the write probe leaves nothing behind
