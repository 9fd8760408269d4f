"""What textures cost a frame, measured: 8 objects each with its own 2048² texture against the
same frame untextured must cost at most 1.2x.

The scene: a floor (a mirror and a shadow receiver), a transparent glass and six boxes, at
1280x720, every built-in pass on; textured, each object has its own 2048x2048 RGBA texture
(random texels), linear filtering, without mipmaps (the default: the reference's texel) and
with them (``Renderer(mipmaps=True)``). Each pair of frames is rendered by one chain on one
context, interleaved in blocks whose order alternates (machine-load drift hits
both alike); the ratio is the median of the per-pair ratios of ``frame_ms``. The textures are
uploaded during the warm-up (once per key, as in the editor). A script, not a test (timing):

    PYTHONPATH=. .venv/bin/python benchmarks/bench_textures.py [--frames N] [--size WxH]
        [--explain]

``--explain`` also times what the sampling alone costs: one screen-filling lit quad (the opaque
pass only), untextured against a 4² texture (no cache misses), a 2048² one (about 1.6 texels
per pixel) and a 2048² one repeated 8 times (about 13 texels per pixel: each fetch misses).
Exit code 0 when the ratio without mipmaps is <= 1.2, 1 otherwise.
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tests" / "passes"))

from bench_skip import paired_ratio  # noqa: E402
from glscenes import QUAD, box_item, frame_of, quad_item  # noqa: E402
from planefx.passes.frame import Light, Mesh, Texture  # noqa: E402
from planefx.passes.renderer import Renderer  # noqa: E402
from planefx.passes.target import create_context  # noqa: E402

LIMIT = 1.2
TEXELS = 2048


def scene(size):
    items = [quad_item("floor", size=8.0, alpha=0.3, mirror=True, receiver=True),
             box_item("glass", at=(0.0, 0.6, 1.2), scale=(0.8, 1.2, 0.8), alpha=0.5)]
    for k in range(6):
        a = 2 * np.pi * k / 6
        items.append(box_item(f"box{k}", at=(2.2 * np.cos(a), 0.5, 2.2 * np.sin(a) - 0.5)))
    return frame_of(items, size=size, eye=(5.0, 3.5, 6.5), target=(0.0, 0.4, 0.0),
                    lights=[Light(np.array([2.0, 6.0, 3.0, 1.0]))])


def textured(frame, seed=0):
    return replace(frame, items=[
        replace(it, texture=random_texture(f"bench:{k}", TEXELS, seed + k), color=np.ones(3))
        for k, it in enumerate(frame.items)])


def random_texture(key, n, seed=0):
    rgba = np.random.default_rng(seed).integers(0, 256, (n, n, 4), dtype=np.uint8)
    rgba[..., 3] = 255
    return Texture(key, rgba)


def sampling_alone(ctx, size, frames):
    """{label: paired_ratio(...)} of a screen-filling quad seen from above, textured against
    untextured (:func:`paired_ratio`), the opaque pass alone."""
    quad = frame_of([quad_item("quad", size=20.0)], size=size, eye=(0.0, 6.0, 0.01),
                    target=(0.0, 0.0, 0.0), lights=[Light(np.array([2.0, 6.0, 3.0, 1.0]))])
    item = quad.items[0]
    uv = np.array([[0, 0], [0, 1], [1, 1], [0, 0], [1, 1], [1, 0]], float)
    cases = {"4²": (4, 1), "2048²": (TEXELS, 1), "2048² x8": (TEXELS, 8)}
    r = Renderer(ctx=ctx)
    off = [p.name for p in r.chain.passes if p.name != "opaque"]
    try:
        out = {}
        for label, (n, rep) in cases.items():
            mesh = Mesh(f"bench:quad:{rep}", QUAD.positions, QUAD.normals, uv * rep)
            tex = replace(quad, items=[replace(item, mesh=mesh,
                                               texture=random_texture(f"bench:{label}", n))])
            out[label] = paired_ratio(lambda: r.render(tex, disabled=off)[1].frame_ms,
                                      lambda: r.render(quad, disabled=off)[1].frame_ms, frames)
        return out
    finally:
        r.release()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=31)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--explain", action="store_true",
                    help="also time the sampling alone (a screen-filling quad)")
    args = ap.parse_args(argv)
    size = tuple(int(v) for v in args.size.split("x"))
    plain = scene(size)
    tex = textured(plain)
    assert sum(it.texture is not None for it in tex.items) == 8
    ctx = create_context()
    exact, mipmapped = Renderer(ctx=ctx), Renderer(ctx=ctx, mipmaps=True)
    alone = sampling_alone(ctx, size, args.frames) if args.explain else {}
    try:
        results = {name: paired_ratio(lambda r=r: r.render(tex)[1].frame_ms,
                                      lambda r=r: r.render(plain)[1].frame_ms, args.frames)
                   for name, r in (("no mipmaps (exact)", exact), ("mipmaps", mipmapped))}
    finally:
        exact.release()
        mipmapped.release()
    print(f"{size[0]}x{size[1]}, 8 textures of {TEXELS}², {args.frames} interleaved pairs")
    for name, (ratio, iqr, a, b) in results.items():
        print(f"  {name:18s} textured {a:.1f} ms, untextured {b:.1f} ms: ratio {ratio:.3f} "
              f"(IQR {iqr:.3f}; limit {LIMIT})")
    if alone:
        print("the sampling alone: a screen-filling quad, the opaque pass only")
    for name, (ratio, iqr, a, b) in alone.items():
        print(f"  {name:18s} textured {a:.1f} ms, untextured {b:.1f} ms: ratio {ratio:.3f} "
              f"(IQR {iqr:.3f})")
    return 0 if results["no mipmaps (exact)"][0] <= LIMIT else 1

if __name__ == "__main__":
    sys.exit(main())
