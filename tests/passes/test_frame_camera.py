"""Frame.with_camera: dataclasses.replace of the camera, keeping what the frame worked out of
its items (a moving camera's frames through planefx.Renderer)."""
from __future__ import annotations

from dataclasses import fields, replace

import numpy as np

from planefx.passes.frame import Camera, DrawItem, Frame, Mesh


def _frame() -> Frame:
    tri = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    mesh = Mesh("tri", tri, np.tile([0.0, 0.0, 1.0], (3, 1)))
    item = DrawItem("a", mesh, np.eye(4), np.ones(3))
    return Frame(Camera(np.array([0.0, 0.0, 5.0]), np.zeros(3)), [item])


def test_with_camera_is_replace_of_the_camera():
    frame = _frame()
    camera = Camera(np.array([1.0, 2.0, 5.0]), np.zeros(3), size_px=(16, 9))
    moved, replaced = frame.with_camera(camera), replace(frame, camera=camera)
    assert type(moved) is Frame and moved.camera is camera
    for f in fields(Frame):
        assert getattr(moved, f.name) is getattr(replaced, f.name)
    assert frame.camera is not camera  # the frame itself unchanged


def test_with_camera_keeps_what_the_items_gave():
    frame = _frame()
    key, size = frame.items_key, frame.scene_size
    moved = frame.with_camera(Camera(np.array([3.0, 0.0, 4.0]), np.zeros(3)))
    assert moved.__dict__["items_key"] is key and moved.__dict__["scene_size"] == size
    assert moved.items_key == _frame().items_key and moved.scene_size == _frame().scene_size
