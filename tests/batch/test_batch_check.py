"""``--check``'s comparison with a golden PNG (planefx.batch.check): its edge mask, and that
it agrees with how the tests compare a render with the reference renderer."""
from __future__ import annotations

import numpy as np
import pytest

from pixels import compare

from planefx import reference
from planefx.api import load_frame
from planefx.bundled import showcase as showcase_path
from planefx.batch.check import check_image, compare_golden, golden_interior
from planefx.editor.files import save_png

SIZE = (160, 90)


def test_edges_are_jumps_of_more_than_the_tolerance():
    img = np.zeros((6, 8, 3), np.uint8)
    img[:, :, 1] = np.arange(8) * 2            # a smooth ramp: 2/255 per pixel
    img[:, 5:, 0] = 200                        # a silhouette between columns 4 and 5
    mask = golden_interior(img)
    assert mask[:, [0, 1, 2, 3, 6, 7]].all()
    assert not mask[:, [4, 5]].any()
    img[:, :, 1] = np.arange(8) * 3            # a ramp of 3/255 per pixel is all "edge"
    assert not golden_interior(img).any()


@pytest.fixture(scope="module")
def showcase(gl_ctx):
    """(GL image, reference RefImage) of the bundled showcase at SIZE."""
    from planefx.passes.renderer import Renderer
    _, frame = load_frame(showcase_path(), SIZE)
    r = Renderer(ctx=gl_ctx)
    try:
        image, _ = r.render(frame)
    finally:
        r.release()
    return image, reference.render(frame)


def test_agrees_with_the_tests_comparison_against_the_reference(showcase):
    image, ref = showcase
    golden = ref.to_uint8()
    assert compare(image, ref).mismatch_fraction == 0
    c = compare_golden(image, golden)
    assert c.mismatch_fraction == 0 and c.compared > 0.75 * image.shape[0] * image.shape[1]
    # the golden's colour edges stand in for the reference's signature edges: hardly a pixel
    # the signature calls an edge is compared, and most of what it compares is
    sig, by_colour = ref.interior_mask(), golden_interior(golden)
    assert (by_colour & ~sig).mean() < 0.002 and by_colour.sum() > 0.85 * sig.sum()


def shifted(image: np.ndarray, dx: int) -> np.ndarray:
    """``image`` moved ``dx`` pixels right (the left column repeated)."""
    return np.concatenate([np.repeat(image[:, :1], dx, axis=1), image[:, :-dx]], axis=1)


def test_one_pixel_silhouette_moves_pass_larger_ones_fail(showcase, tmp_path):
    image, _ = showcase
    golden = tmp_path / "golden.png"
    save_png(image, golden)
    same = check_image(image, golden, 0.0)
    assert same == {"mismatch_fraction": 0.0, "compared_pixels": same["compared_pixels"],
                    "mean_diff": 0.0, "ok": True, "check_error": None}
    assert check_image(shifted(image, 1), golden, 0.0)["ok"]
    moved = check_image(shifted(image, 3), golden, 0.0)
    assert not moved["ok"] and moved["mismatch_fraction"] > 0.001
    assert check_image(shifted(image, 3), golden, moved["mismatch_fraction"])["ok"]


def test_missing_or_mismatched_golden_is_a_failed_check(showcase, tmp_path):
    image, _ = showcase
    missing = check_image(image, tmp_path / "none.png", 1.0)
    assert not missing["ok"] and "no golden image" in missing["check_error"]
    save_png(image[:40], tmp_path / "small.png")
    small = check_image(image, tmp_path / "small.png", 1.0)
    assert not small["ok"] and "is 160x40, the render is 160x90" in small["check_error"]
    (tmp_path / "junk.png").write_bytes(b"not a png")
    junk = check_image(image, tmp_path / "junk.png", 1.0)
    assert not junk["ok"] and "cannot read" in junk["check_error"]
