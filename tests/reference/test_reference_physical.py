"""The reference renderer's physical light model (SPEC "Physical light") against the image
worked out by hand (``physscenes``: slab tests per shadow ray): 1/d² falloff, V = Π (1 − a)
per crossing, several lights, area lights, a polished floor, the sRGB PNG."""
from __future__ import annotations

import numpy as np
import pytest

from planefx import reference
from planefx.passes.area_light import physical_samples
from planefx.reference.image import encode_srgb, srgb

from physscenes import (box, expected_floor, floor, floor_points, frame, project, sheet,
                        through_box, through_sheet)

LAMP = {"name": "lamp", "position": [0.4, 3.0, 0.3, 1], "intensity": 6.0}


def floor_pixels(ref, f):
    """Interior pixels whose primary hit is the floor, and their floor points."""
    mask = (ref.item.ravel() == 0) & ref.interior_mask().ravel()
    return mask, floor_points(f)[mask]


def seen_through(f, p, casters):
    """Floor points whose view ray crosses a transparent caster (composited over them)."""
    eye = np.asarray(f.camera.eye, float)
    out = np.zeros(len(p), dtype=bool)
    for kind, a, b, alpha in casters:
        if alpha < 1:
            out |= (through_box(p, eye, np.asarray(a), np.asarray(b), False) if kind == "box"
                    else through_sheet(p, eye, a, b, False))
    return out


def assert_floor(data, casters, samples_of=None, tol=1e-9):
    f = frame(data)
    ref = reference.render(f)
    mask, p = floor_pixels(ref, f)
    clear = ~seen_through(f, p, casters)
    mask[np.flatnonzero(mask)[~clear]] = False
    p = p[clear]
    assert mask.sum() > 500
    want = expected_floor(f, p, casters, samples_of)
    got = ref.rgb.reshape(-1, 3)[mask]
    assert np.abs(got - want).max() < tol
    return f, ref, mask, want


def test_srgb_output_formula():
    c = np.array([0.0, 0.002, 0.0031308, 0.01, 0.2, 0.5, 1.0, 1.5, -0.1])
    s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.abs(c) ** (1 / 2.4) - 0.055)
    assert np.array_equal(encode_srgb(c), np.floor(255 * np.clip(s, 0, 1) + 0.5).astype(np.uint8))
    assert list(encode_srgb(np.array([0.0, 0.5, 1.0]))) == [0, 188, 255]
    assert srgb(np.array([0.0031308]))[0] == pytest.approx(0.0404500, abs=1e-6)


def test_point_under_an_opaque_caster_is_exactly_its_ambient_colour():
    data = project([floor(), box("slab", (-0.8, 1.0, -0.8), (0.8, 1.2, 0.8))], [LAMP],
                   eye=(3.0, 0.9, 3.2), target=(0, 0, 0))
    f = frame(data)
    ref = reference.render(f)
    mask, p = floor_pixels(ref, f)
    under = np.all(np.abs(p[:, [0, 2]]) < 0.5, axis=1)  # straight below the slab: umbra
    assert under.sum() > 50
    img = ref.to_uint8().reshape(-1, 3)[mask][under]
    ambient = np.asarray(f.items[0].color) * f.ambient
    assert (img == encode_srgb(ambient)).all()


def test_inverse_square_falloff_quarters_the_light_at_twice_the_distance():
    def at(h):
        f = frame(project([floor()], [], ambient=0.0))
        p0 = floor_points(f)[(f.camera.size_px[1] // 2) * f.camera.size_px[0]
                             + f.camera.size_px[0] // 2]
        data = project([floor()], [{"name": "lamp", "position": [*(p0 + [0, h, 0]), 1],
                                    "intensity": 2.0}], ambient=0.0)
        fr = frame(data)
        ref = reference.render(fr)
        w, hgt = fr.camera.size_px
        return ref.rgb[hgt // 2, w // 2]
    near, far = at(1.5), at(3.0)
    assert np.allclose(near, 4.0 * far, rtol=1e-12)
    assert np.allclose(near, np.clip(np.array([0.8, 0.75, 0.7]) * 2.0 / 1.5 ** 2, 0, 1))


def test_a_glass_sheet_of_alpha_half_passes_half_the_light():
    sh = sheet("glass", 1.0, 0.7, alpha=0.5)
    f, ref, mask, want = assert_floor(project([floor(), sh], [LAMP]),
                                      [("sheet", 1.0, 0.7, 0.5)])
    lit = expected_floor(f, floor_points(f)[mask], [])
    half = ~np.isclose(want, lit).all(axis=1)
    assert half.sum() > 50  # the sheet's shadow is compared


def test_a_closed_glass_box_passes_one_minus_alpha_squared():
    b = box("glass", (-0.5, 0.8, -0.5), (0.5, 1.4, 0.5), alpha=0.4)
    assert_floor(project([floor(), b], [LAMP]), [("box", (-0.5, 0.8, -0.5), (0.5, 1.4, 0.5), 0.4)])


def test_two_lights_each_blocked_separately():
    red = {"name": "red", "position": [-1.5, 3.0, 0.5, 1], "color": [1, 0.2, 0.1],
           "intensity": 5.0}
    blue = {"name": "blue", "position": [1.8, 2.5, -0.4, 0.0], "color": [0.2, 0.4, 1],
            "intensity": 0.7}
    post = box("post", (-0.2, 0.0, -0.2), (0.2, 1.5, 0.2))
    f, ref, mask, want = assert_floor(project([floor(), post], [red, blue]),
                                      [("box", (-0.2, 0.0, -0.2), (0.2, 1.5, 0.2), 1.0)])
    p = floor_points(f)[mask]
    lo, hi = np.array([-0.2, 0, -0.2]), np.array([0.2, 1.5, 0.2])
    in_red = through_box(p, np.array([-1.5, 3.0, 0.5]), lo, hi, False)
    in_blue = through_box(p, np.array([1.8, 2.5, -0.4]) / np.linalg.norm([1.8, 2.5, -0.4]),
                          lo, hi, True)
    assert (in_red & ~in_blue).sum() > 20 and (in_blue & ~in_red).sum() > 20


@pytest.mark.parametrize("light", [dict(LAMP, radius=0.5, samples=16),
                                   {"name": "sun", "position": [0.5, 2.0, 0.3, 0],
                                    "intensity": 0.8, "angle_deg": 8, "samples": 12}])
def test_an_area_light_lets_through_the_mean_over_its_samples(light):
    b = box("crate", (-0.4, 0.5, -0.4), (0.4, 1.0, 0.4), alpha=0.5)
    n = np.array([0.0, 1.0, 0.0])
    assert_floor(project([floor(), b], [light]),
                 [("box", (-0.4, 0.5, -0.4), (0.4, 1.0, 0.4), 0.5)],
                 samples_of=lambda L: physical_samples(L, n))


def test_a_point_area_light_samples_a_disc_facing_the_receiver():
    f = frame(project([floor()], [dict(LAMP, radius=0.5, samples=16)]))
    s = physical_samples(f.lights[0], np.array([0.0, 1.0, 0.0]))
    centre = np.array(LAMP["position"][:3])
    assert np.allclose(s[:, 1], centre[1])  # in the plane through L parallel to the floor
    r = np.linalg.norm(s[:, :3] - centre, axis=1)
    assert np.allclose(r, 0.5 * np.sqrt((np.arange(16) + 0.5) / 16))


def test_a_polished_floor_takes_v_into_its_own_colour():
    a_m = 0.6
    data = project([floor(alpha=a_m, mirror=True),
                    box("slab", (-0.8, 1.0, -0.8), (0.8, 1.2, 0.8))], [LAMP],
                   eye=(3.0, 0.9, 3.2), target=(0, 0, 0))
    f = frame(data)
    ref = reference.render(f)
    mask, p = floor_pixels(ref, f)
    under = np.all(np.abs(p[:, [0, 2]]) < 0.5, axis=1)
    # the floor's own colour in the slab's umbra is its ambient one; the reflection there,
    # seen from this low eye, passes under the slab and shows the background
    want = a_m * np.asarray(f.items[0].color) * f.ambient + (1 - a_m) * f.background
    got = ref.rgb.reshape(-1, 3)[mask][under]
    assert under.sum() > 50 and np.abs(got - want).max() < 1e-9


def test_the_seed_model_is_unchanged():
    objs = [floor(), box("glass", (-0.5, 0.8, -0.5), (0.5, 1.4, 0.5), alpha=0.4)]
    seed = reference.render(frame(project(objs, [LAMP], model="seed")))
    phys = reference.render(frame(project(objs, [LAMP])))
    assert not seed.srgb and phys.srgb
    assert not np.allclose(seed.rgb, phys.rgb)
    assert np.array_equal(seed.to_uint8(), reference.quantize(seed.rgb))
