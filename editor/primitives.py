"""The indexed meshes (vertices, faces) of the box, sphere, cylinder and torus primitives,
built with numpy alone: the very vertices and faces of trimesh 4's ``trimesh.creation.box``,
``icosphere``, ``cylinder`` and ``torus`` (the same arithmetic in the same order, so the
corner positions are equal bit for bit: tests/editor/test_primitives.py compares them), without
importing trimesh, whose import (scipy's) is 0.6-0.7 s of every project with a primitive
(docs/limits.md, "What the budgets cost"). Units are the primitive's; Z is the axis of the
cylinder and the torus, as trimesh makes them (:mod:`editor.meshes` turns it to Y).
"""
from __future__ import annotations

import numpy as np

__all__ = ["box", "icosphere", "cylinder", "torus"]

_BOX_VERTICES = [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 1.0, 1.0],
                 [1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [1.0, 1.0, 0.0], [1.0, 1.0, 1.0]]
_BOX_FACES = [[1, 3, 0], [4, 1, 0], [0, 3, 2], [2, 4, 0], [1, 7, 3], [5, 1, 4], [5, 7, 1],
              [3, 7, 2], [6, 4, 2], [2, 7, 6], [6, 5, 4], [7, 5, 6]]
_A, _B = 0.5257311121191336, 0.85065080835204
_ICO_VERTICES = [[-_A, _B, 0.0], [_A, _B, 0.0], [-_A, -_B, 0.0], [_A, -_B, 0.0],
                 [0.0, -_A, _B], [0.0, _A, _B], [0.0, -_A, -_B], [0.0, _A, -_B],
                 [_B, 0.0, -_A], [_B, 0.0, _A], [-_B, 0.0, -_A], [-_B, 0.0, _A]]
_ICO_FACES = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9],
              [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6],
              [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
#: trimesh's tol.merge: vertices closer than this are one, faces smaller are dropped
_MERGE = 1e-8
_MERGE_DIGITS = 8


def box(extents) -> tuple[np.ndarray, np.ndarray]:
    """A box of ``extents`` (x, y, z) centred at the origin."""
    vertices = np.array(_BOX_VERTICES, order="C", dtype=np.float64)
    vertices -= 0.5
    vertices *= np.asanyarray(extents, dtype=np.float64)
    return vertices, np.array(_BOX_FACES, dtype=np.int64)


def _to_radius(vertices: np.ndarray, radius: float) -> None:
    scalar = np.sqrt(np.dot(vertices ** 2, [1, 1, 1]))
    unit = vertices / scalar.reshape((-1, 1))
    vertices += unit * (radius - scalar).reshape((-1, 1))


def icosphere(subdivisions: int, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """The icosahedron subdivided ``subdivisions`` times (each edge split at its midpoint,
    every vertex then pushed out to ``radius``)."""
    vertices = np.array(_ICO_VERTICES, dtype=np.float64)
    faces = np.array(_ICO_FACES, dtype=np.int64)
    for _ in range(int(subdivisions)):
        edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape((-1, 2)), axis=1)
        packed = edges[:, 0] * len(vertices) + edges[:, 1]  # one int64 per edge: a fast unique
        unique, inverse = np.unique(packed, return_index=True, return_inverse=True)[1:]
        mid = vertices[edges[unique]].mean(axis=1)
        m = inverse.reshape((-1, 3)) + len(vertices)
        faces = np.column_stack([faces[:, 0], m[:, 0], m[:, 2], m[:, 0], faces[:, 1], m[:, 1],
                                 m[:, 2], m[:, 1], faces[:, 2], m[:, 0], m[:, 1], m[:, 2]]
                                ).reshape((-1, 3))
        vertices = np.vstack((vertices, mid))
        _to_radius(vertices, float(radius))
    if int(subdivisions) <= 0:
        _to_radius(vertices, float(radius))
    return vertices, faces


def _revolve(linestring, sections: int) -> tuple[np.ndarray, np.ndarray]:
    """The closed line ``linestring`` (n, 2: radius, height) revolved a full turn about Z in
    ``sections`` slices, duplicate vertices merged (trimesh's ``revolve`` and processing)."""
    linestring = np.asanyarray(linestring, dtype=np.float64)
    count = int(sections) + 1
    theta = np.linspace(0, np.pi * 2.0, count)
    points = np.column_stack((np.cos(theta), np.sin(theta)))
    per = len(linestring)
    radius, height = linestring[:, 0], linestring[:, 1]
    vertices = np.column_stack((np.tile(points, (1, per)).reshape((-1, 2))
                                * np.tile(radius, len(points)).reshape((-1, 1)),
                                np.tile(height, len(points))))
    vertices = vertices[:-per]
    slices = len(theta) - 1
    single = np.tile(np.array([0, per, 1, 1, per, per + 1]), per - 1).reshape((-1, 3))
    single += np.tile(np.arange(per - 1), (2, 1)).T.reshape((-1, 1))
    tri = vertices[single]
    vectors = tri[:, 1:, :] - tri[:, :2, :]
    crosses = np.cross(vectors[:, 0], vectors[:, 1])
    single = single[np.sqrt((crosses ** 2).sum(axis=1)) / 2.0 > _MERGE]
    offset = np.tile(np.arange(slices) * per, (len(single), 1)).T.reshape((-1, 1))
    faces = (np.tile(single.ravel(), slices).reshape((-1, 3)) + offset) % len(vertices)
    # trimesh's merge_vertices: positions rounded to 8 digits, the first of each kept
    referenced = np.zeros(len(vertices), dtype=bool)
    referenced[faces] = True
    rounded = (vertices * (10 ** _MERGE_DIGITS)).round().astype(np.int64)
    first, inverse = np.unique(rounded[referenced], axis=0, return_index=True,
                               return_inverse=True)[1:]
    order = np.argsort(first, kind="stable")  # kept in the order of first occurrence
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    remap = np.zeros(len(vertices), dtype=np.int64)
    remap[referenced] = rank[inverse.reshape(-1)]
    return vertices[np.flatnonzero(referenced)[first[order]]], remap[faces]


def cylinder(radius: float, height: float, sections: int) -> tuple[np.ndarray, np.ndarray]:
    """A capped cylinder of ``radius`` along Z, ``height`` long, centred at the origin."""
    half = abs(float(height)) / 2.0
    return _revolve([[0, -half], [radius, -half], [radius, half], [0, half]], sections)


def torus(major_radius: float, minor_radius: float, major_sections: int,
          minor_sections: int) -> tuple[np.ndarray, np.ndarray]:
    """A torus about Z: a tube of ``minor_radius`` around a circle of ``major_radius``."""
    phi = np.linspace(0, 2 * np.pi, int(minor_sections) + 1, endpoint=True)
    line = np.column_stack((minor_radius * np.cos(phi), minor_radius * np.sin(phi)))
    return _revolve(line + [major_radius, 0], major_sections)

