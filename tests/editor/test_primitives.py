"""editor.primitives builds trimesh 4's box, icosphere, cylinder and torus without importing
trimesh: the triangles' corners are equal bit for bit (so images are unchanged), for the
parameters a project may give, and a project of primitives loads without importing trimesh."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from planefx.editor import primitives

ROOT = Path(__file__).resolve().parents[2]

_size = st.one_of(st.floats(1e-9, 1e3), st.sampled_from([1.0, 0.5, 0.25, 1e-9, 3.3e-7]))


def corners(vertices, faces) -> bytes:
    return np.asarray(vertices, dtype=np.float64)[np.asarray(faces).reshape(-1)].tobytes()


@settings(max_examples=60, deadline=None)
@given(st.tuples(_size, _size, _size))
def test_box(extents):
    m = trimesh.creation.box(extents=list(extents))
    assert corners(*primitives.box(extents)) == corners(m.vertices, m.faces)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 5), _size)
def test_icosphere(subdivisions, radius):
    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    assert corners(*primitives.icosphere(subdivisions, radius)) == corners(m.vertices, m.faces)


@settings(max_examples=80, deadline=None)
@given(_size, _size, st.integers(3, 256))
def test_cylinder(radius, height, sections):
    m = trimesh.creation.cylinder(radius=radius, height=height, sections=sections)
    assert corners(*primitives.cylinder(radius, height, sections)) == corners(m.vertices,
                                                                              m.faces)


@settings(max_examples=80, deadline=None)
@given(_size, st.floats(0.01, 0.99), st.integers(3, 128), st.integers(3, 64))
def test_torus(major, ratio, major_sections, minor_sections):
    minor = major * ratio
    m = trimesh.creation.torus(major_radius=major, minor_radius=minor,
                               major_sections=major_sections, minor_sections=minor_sections)
    assert corners(*primitives.torus(major, minor, major_sections, minor_sections)) == corners(
        m.vertices, m.faces)


@pytest.mark.parametrize("project", ["soft.json", "gallery.json"])
def test_primitives_and_gltf_meshes_load_without_trimesh(project):
    """Its import costs about 1 s of CPU: only OBJ, PLY, OFF and STL files need it (soft.json
    is primitives, gallery.json glb meshes and textures)."""
    code = ("import sys\nfrom planefx.api import load_frame\n"
            "load_frame(sys.argv[1])\nprint('trimesh' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, str(ROOT / "projects" / project)],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
