"""The scene painter's light uniforms (set_lights): each view's light positions, read back from
the program, whatever order the views and frames come in; the work without a view done once per
frame, and done again when the frame's lights change in place."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from planefx.passes.base import View
from planefx.passes.frame import Light
from planefx.passes.lit import ScenePainter
from stress import scenes

_FLIP_Y = np.diag([1.0, -1.0, 1.0, 1.0])


def _held(painter: ScenePainter) -> tuple[np.ndarray, np.ndarray]:
    """The (L, 4) light positions and (L, 3) colours the lit program holds."""
    prog = painter.program
    n = prog["u_light_pos"].array_length
    return (np.frombuffer(prog["u_light_pos"].read(), dtype=np.float32).reshape(n, 4),
            np.frombuffer(prog["u_light_rgb"].read(), dtype=np.float32).reshape(n, 3))


def _expected(frame, view) -> tuple[np.ndarray, np.ndarray]:
    world = np.array([light.position for light in frame.lights], dtype=np.float64)
    rgb = [np.asarray(light.color) * light.intensity for light in frame.lights]
    return ((world @ view.view_from_world.T).astype(np.float32),
            np.array(rgb, dtype=np.float32))


def test_each_view_gets_its_own_light_positions(gl_ctx):
    frame = scenes.frame_of(scenes.showcase_like(size=(48, 27)))
    frame.lights.append(Light(np.array([-2.0, 5.0, 1.0, 1.0]), np.array([0.5, 0.7, 1.0]), 0.5))
    main = View.of_frame(frame)
    mirrored = main.derived(view_from_world=_FLIP_Y @ main.view_from_world)
    painter = ScenePainter(gl_ctx)
    try:
        for view in (mirrored, mirrored, main, main, mirrored, main):
            painter.set_lights(frame, view)
            held, expected = _held(painter), _expected(frame, view)
            assert np.array_equal(held[0], expected[0]) and np.array_equal(held[1], expected[1])
        moved = replace(frame, camera=replace(frame.camera, eye=frame.camera.eye + 0.5))
        view = View.of_frame(moved)  # another frame, its own view
        painter.set_lights(moved, view)
        assert np.array_equal(_held(painter)[0], _expected(moved, view)[0])
    finally:
        painter.release()


def test_lights_changed_in_place_are_uploaded(gl_ctx):
    """The same frame and view again, its light list changed in place or its ambient set:
    the new values, not the ones held."""
    frame = scenes.frame_of(scenes.showcase_like(size=(48, 27)))
    view = View.of_frame(frame)
    painter = ScenePainter(gl_ctx)
    try:
        painter.set_lights(frame, view)
        frame.lights[0] = replace(frame.lights[0], intensity=0.25,
                                  position=np.array([1.0, 6.0, -2.0, 1.0]))
        painter.set_lights(frame, view)
        held, expected = _held(painter), _expected(frame, view)
        assert np.array_equal(held[0], expected[0]) and np.array_equal(held[1], expected[1])
        frame.ambient = 0.45
        painter.set_lights(frame, view)
        assert np.float32(painter.program["u_ambient"].value) == np.float32(0.45)
    finally:
        painter.release()
