"""Output paths (issues 13 and 27): refused before rendering when they cannot or must not be
written (a directory, a FIFO, a device, a socket, in every command that writes); PNG and
stats get the umask's mode and are fsync'ed before the rename, at the paths named when the
command started; a standard stream closed on the way fails nothing."""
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


# --- issue 27: outputs that are not regular files, paths fixed at the start ---------------------

def _special(folder, kind):
    """A path of ``kind`` in ``folder`` (and what keeps a socket alive): the fuzz test's."""
    from fuzz import special_output
    return special_output(folder, kind)


KINDS = {"fifo": "is a named pipe (FIFO), not a regular file", "socket": "is a socket, not",
         "devlink": "is a device, not a regular file", "device": "is a device, not a regular",
         "dir": "is a directory"}


def _kind(p) -> int:
    return stat.S_IFMT(os.stat(p).st_mode)


@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("option", ["-o", "--stats"])
def test_an_output_that_is_not_a_regular_file_is_refused_before_rendering(tmp_path, project,
                                                                          kind, option):
    (tmp_path / "out").mkdir()
    special, keep = _special(tmp_path / "out", kind)
    before = _kind(special)
    args = ["-o", special] if option == "-o" else ["-o", tmp_path / "out" / "o.png",
                                                    "--stats", special]
    o = run_cli("render", project, *args)
    refused(o, f"{option} {special}: {KINDS[kind]}")
    assert "rendered" not in o.stdout
    assert _kind(special) == before  # still a FIFO, a device...
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == \
        ([] if kind == "device" else [os.path.basename(special)])
    if keep is not None:
        keep.close()


@pytest.mark.parametrize("kind", ["fifo", "devlink"])
def test_reference_refuses_them_too(tmp_path, project, kind):
    special, _ = _special(tmp_path, kind)
    refused(run_cli("reference", project, "-o", special), f"-o {special}: {KINDS[kind]}")


def test_bench_refuses_an_output_in_its_folder_that_is_a_fifo(tmp_path, project):
    out = tmp_path / "bench"
    out.mkdir()
    os.mkfifo(out / "bench.md")
    o = run_cli("bench", project, "--quick", "--out", out)
    refused(o, f"--out {out / 'bench.md'}: is a named pipe (FIFO)")
    assert listing(out) == ["bench.md"]
    refused(run_cli("bench", project, "--quick", "--out", "/dev/null"), "not a folder")


def test_batch_refuses_an_image_or_manifest_that_is_not_a_regular_file(tmp_path, project):
    out = tmp_path / "batch"
    out.mkdir()
    os.mkfifo(out / "p.png")
    refused(run_cli("batch", project, "--out", out), f"--out: {out / 'p.png'}: is a named pipe")
    os.unlink(out / "p.png")
    os.symlink("/dev/zero", out / "manifest.jsonl")
    refused(run_cli("batch", project, "--out", out), "manifest.jsonl: is a device")
    assert listing(out) == ["manifest.jsonl"]


def test_atomic_write_checks_the_file_type_again(tmp_path):
    os.mkfifo(tmp_path / "f")
    with pytest.raises(OSError, match="it is a named pipe"):
        files.write_text(tmp_path / "f", "x")
    with pytest.raises(IsADirectoryError):
        files.write_text(tmp_path, "x")
    assert listing(tmp_path) == ["f"] and stat.S_ISFIFO(os.stat(tmp_path / "f").st_mode)


def test_check_outputs_returns_absolute_paths(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    got = files.check_outputs({"-o": "o.png", "--stats": None})
    assert got == {"-o": tmp_path / "o.png"}


PLUGIN = '''
import os
from planefx.passes.plugin import PluginPass
class P(PluginPass):
    name = "{name}"
    def draw(self, rc, frame, view):
        {body}
'''


def _plugin_run(tmp_path, name, body, *args, cwd=None):
    from hostile_cases import minimal, run_sub, write_project
    folder = tmp_path / "plugins"
    folder.mkdir(exist_ok=True)
    (folder / f"{name}.py").write_text(PLUGIN.format(name=name, body=body))
    p = write_project(tmp_path, minimal(passes={name: {}}))
    return run_sub("render", p, *args, env={"PLANEFX_PLUGIN_PATH": str(folder)}, cwd=cwd)


def test_a_plugin_changing_the_directory_does_not_move_the_png(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    work = tmp_path / "work"
    work.mkdir()
    o = _plugin_run(tmp_path, "mover", f"os.chdir({str(elsewhere)!r})", "-o", "o.png",
                    "--stats", "s.json", cwd=work)
    assert o.code == 0, o.stderr
    assert listing(work) == ["o.png", "s.json"] and listing(elsewhere) == []


@pytest.mark.parametrize("fd", [1, 2])
def test_a_closed_standard_stream_does_not_fail_the_render(tmp_path, fd):
    o = _plugin_run(tmp_path, "closer", f"os.close({fd})", "-o", tmp_path / "o.png",
                    "--stats", tmp_path / "s.json")
    assert o.code == 0, (o.stdout, o.stderr)
    assert "cannot write" not in o.stderr and "Traceback" not in o.stderr
    assert (tmp_path / "o.png").is_file() and json.loads((tmp_path / "s.json").read_text())


def test_stdout_closed_by_the_caller(tmp_path, project):
    import subprocess
    import sys
    from hostile_cases import ROOT
    r = subprocess.run([sys.executable, "-m", "planefx", "render", str(project), "-o",
                        str(tmp_path / "o.png")], cwd=ROOT, stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, text=True, timeout=120,
                       env={**os.environ, "PYTHONPATH": str(ROOT)},
                       preexec_fn=lambda: os.close(1))
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert (tmp_path / "o.png").is_file()


def test_a_plugin_s_umask_does_not_change_the_outputs_mode(tmp_path):
    old = os.umask(0o022)
    try:
        o = _plugin_run(tmp_path, "masker", "os.umask(0o777)", "-o", tmp_path / "o.png")
    finally:
        os.umask(old)
    assert o.code == 0, o.stderr
    assert stat.S_IMODE(os.stat(tmp_path / "o.png").st_mode) == 0o644
