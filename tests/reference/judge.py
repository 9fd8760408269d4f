"""The path-tracer judge: an image of a physical-light frame against :mod:`tracer`'s.

A pixel is compared when it is non-edge both by the reference's record of each ray
(``RefImage.interior_mask``, the mask every GL test uses) and by the tracer's own (its 3x3
neighbourhood sees the same surfaces with the same V); it passes when every channel is within
2/255. The bar: at least :data:`BAR` of the compared pixels pass.

Offline, over many more scenes than CI runs (from the repository root)::

    .venv/bin/python tests/reference/judge.py 0 500        # seeds 0..499, reference only
    .venv/bin/python tests/reference/judge.py 0 50 --gl    # GL (planefx render) too
"""
from __future__ import annotations

import argparse
import copy
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
for p in (HERE, HERE.parent, HERE.parents[1]):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

from planefx import reference  # noqa: E402
from physscenes import frame as build  # noqa: E402
from pixels import TOLERANCE  # noqa: E402
import randscenes  # noqa: E402
import tracer  # noqa: E402

BAR = 0.995  # fraction of the compared pixels within TOLERANCE


@dataclass
class Verdict:
    name: str
    within: float  # fraction of the compared pixels within TOLERANCE
    compared: int
    max_diff: int
    off: np.ndarray  # (H, W) bool: compared and off by more than TOLERANCE

    @property
    def ok(self) -> bool:
        return self.within >= BAR

    def __str__(self) -> str:
        return (f"{self.name}: {self.within:.4%} of {self.compared} non-edge pixels within "
                f"{TOLERANCE}/255 (max {self.max_diff})")


def judge(name, frame, image=None, ref=None, traced=None) -> Verdict:
    """``image`` (H, W, 3) uint8 (default: the reference's PNG) against the tracer's."""
    ref = reference.render(frame) if ref is None else ref
    traced = tracer.trace(frame) if traced is None else traced
    image = ref.to_uint8() if image is None else image
    mask = ref.interior_mask() & traced.interior()
    diff = np.abs(image.astype(int) - traced.to_uint8().astype(int)).max(axis=2)
    off = (diff > TOLERANCE) & mask
    n = int(mask.sum())
    return Verdict(name, 1.0 - off.sum() / max(n, 1), n, int(diff[mask].max()) if n else 0,
                   off)


def scene_frame(seed, **kw):
    return build(randscenes.scene(seed, **kw))


def worst(verdicts, count=5) -> str:
    return "\n".join(str(v) for v in sorted(verdicts, key=lambda v: v.within)[:count])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("first", type=int)
    ap.add_argument("stop", type=int)
    ap.add_argument("--gl", action="store_true", help="judge planefx's GL image too")
    ap.add_argument("--samples", type=int, default=16, help="per area light")
    ap.add_argument("--size", default="160x90")
    a = ap.parse_args(argv)
    size = tuple(int(v) for v in a.size.split("x"))
    renderer = None
    if a.gl:
        from planefx.passes.renderer import Renderer
        renderer = Renderer(samples=0)
    verdicts = []
    for seed in range(a.first, a.stop):
        f = scene_frame(seed, size=size, samples=a.samples)
        ref, traced = reference.render(f), tracer.trace(f)
        v = judge(f"seed {seed} reference", f, ref=ref, traced=traced)
        verdicts.append(v)
        line = str(v)
        if renderer is not None:
            g = judge(f"seed {seed} GL", f, renderer.render(copy.deepcopy(f))[0], ref, traced)
            verdicts.append(g)
            line += f" | GL {g.within:.4%} (max {g.max_diff})"
        print(("   " if v.ok else "BAD") + " " + line, flush=True)
    bad = [v for v in verdicts if not v.ok]
    print(f"{len(bad)} of {len(verdicts)} below {BAR:.1%}; worst:\n{worst(verdicts)}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
