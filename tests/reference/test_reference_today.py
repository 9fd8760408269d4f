"""B = 1 and hard lights (r = θ = 0) render exactly today's images (SPEC "Extensions": "every
new key has a default that keeps today's image").

``DIGESTS`` are SHA-256 digests of ``rgb``, ``signature`` and ``item`` of each scene, rendered
by the reference as it was before mirrors in mirrors and soft shadows (main at acb41bf, numpy
2.4.6, this machine). ``python tests/reference/test_reference_today.py`` prints them again.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from planefx import reference  # noqa: E402
from planefx.passes import math3d  # noqa: E402
from refscenes import (box_mesh, dir_light, facing_mirrors, frame, item, point_light,  # noqa: E402
                       quad_mesh, showcase_like, sphere_mesh, top_camera)

T = math3d.translation
RX = math3d.rotation_x


def _facing():
    f = facing_mirrors((96, 54), floor=True, ambient=0.2,
                       lights=[point_light([1.0, 1.5, 2.0]),
                               dir_light([-1.0, 2.0, 1.0], color=(0.3, 0.3, 0.4))])
    f.items.append(item("pane", quad_mesh(1.0, 1.0), T([-0.8, 0.2, 1.2]) @ RX(1.2),
                        color=(0.2, 0.9, 0.9), alpha=0.5))
    f.items.append(item("box", box_mesh((0.5, 0.5, 0.5)), T([0.6, -0.75, 1.5]),
                        color=(0.3, 0.8, 0.3)))
    return f


def _polished():
    cam = type(top_camera())(eye=np.array([3.0, 3.0, 5.0]), target=np.array([0.0, 0.5, 0.0]),
                             size_px=(96, 72))
    items = [item("floor", quad_mesh(8, 8), color=(0.7, 0.7, 0.75), alpha=0.6, mirror=True,
                  receiver=True),
             item("wall", quad_mesh(6, 3), T([0, 1.5, -3]) @ RX(math.radians(90)),
                  color=(0.7, 0.8, 0.9), alpha=0.3, mirror=True),
             item("ball", sphere_mesh(0.6, 2), T([0.5, 0.8, -0.5]), color=(0.9, 0.3, 0.2)),
             item("crate", box_mesh((0.8, 0.8, 0.8)), T([-1.2, 0.4, 0.6]), color=(0.3, 0.8, 0.3)),
             item("glass", box_mesh((0.6, 1.2, 0.6)), T([1.4, 0.6, 0.8]), color=(0.2, 0.4, 1.0),
                  alpha=0.4)]
    lights = [point_light([2.0, 4.0, 1.0]), dir_light([1.0, 2.0, -1.0], color=(0.4, 0.4, 0.3))]
    return frame(cam, items, lights, ambient=0.2)


def _receivers():
    cam = type(top_camera())(eye=np.array([4.0, 3.0, 5.0]), target=np.array([0.0, 0.5, 0.0]),
                             size_px=(96, 72))
    items = [item("floor", quad_mesh(8, 8), receiver=True),
             item("back", quad_mesh(8, 4), T([0, 2, -3]) @ RX(math.radians(90)), receiver=True,
                  color=(0.6, 0.7, 0.8)),
             item("box", box_mesh((0.6, 0.6, 0.6)), T([0, 1.0, 0]), color=(0.2, 0.3, 0.9)),
             item("post", box_mesh((0.2, 2.0, 0.2)), T([1.0, 1.0, -1.5]), color=(0.9, 0.9, 0.2))]
    lights = [point_light([1.0, 3.0, 2.0], intensity=0.6), point_light([2.0, 1e-9, 0.0]),
              dir_light([-1.0, 1.5, 2.0], intensity=0.5)]
    return frame(cam, items, lights, ambient=0.25)


SCENES = {
    "showcase": lambda: showcase_like((96, 72), sphere_subdiv=2),
    "facing": _facing,
    "polished": _polished,
    "receivers": _receivers,
}

DIGESTS = {
    "facing": "92e9247028c0d4520ad6c351df2022d8b24329f88fe9cc97d40c5571ecd18faa",
    "polished": "7c738063ff92b29679c7bd3736a07c4b6cd9527f994c3296964573d736359ba9",
    "receivers": "3257cf7ebecb6aa419a9d5103718f1df84622b0725daa587426acb81068a94d4",
    "showcase": "5da3ca74817083b5ba39eac3d91f2bf9bd915ef8ee00a3a7e2195f18abe17fb9",
}


def digest(img) -> str:
    h = hashlib.sha256()
    for a in (img.rgb, img.signature, img.item):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def hard_area_lights(f):
    """The same frame with every light spelled as an area light of radius / angle 0."""
    lights = [dataclasses.replace(L, radius=0.0, angle_rad=0.0, samples=64) for L in f.lights]
    return dataclasses.replace(f, lights=lights)


@pytest.mark.parametrize("name", sorted(SCENES))
def test_bounces_1_and_hard_lights_render_todays_image(name):
    f = SCENES[name]()
    assert f.passes.reflection.bounces == 1
    assert digest(reference.render(f)) == DIGESTS[name]
    assert digest(reference.render(hard_area_lights(f))) == DIGESTS[name]


if __name__ == "__main__":
    for name in sorted(SCENES):
        print(f'    "{name}": "{digest(reference.render(SCENES[name]()))}",')
