"""The stencil layout (docs/architecture.md, "Stencil bits"): the reflection pass's level
field, the shadow pass's bits and the plugins' bits do not collide, the level codes step by
one bit, and every pass leaves its bits at 0 (read back from the real stencil buffer after
every pass, in every view, four bounces deep, with both bundled plugins on)."""
from __future__ import annotations

import copy
import ctypes
import ctypes.util
import json
from pathlib import Path

import numpy as np
import pytest

from planefx.editor.build import build_frame
from planefx.editor.project import parse_project
from planefx.passes.base import (STENCIL_LEVEL_BITS, STENCIL_LEVELS, STENCIL_MIRROR_BIT,
                                 STENCIL_PLUGIN_BITS, STENCIL_SHADOW_BITS, Pass, View)
from planefx.passes.builtin import builtin_passes
from planefx.passes.discovery import discover
from planefx.passes.glstate import Stencil
from planefx.passes.reflection import MARK, MAX_BOUNCES, RESET, RESOLVE
from planefx.passes.shadow import MARK as SHADOW_MARK
from planefx.plugins import fog, outline

ROOT = Path(__file__).resolve().parents[2]
OWNERS = {"reflection levels": STENCIL_LEVEL_BITS, "plugins": STENCIL_PLUGIN_BITS,
          "shadow": STENCIL_SHADOW_BITS}


def test_the_owners_bits_do_not_overlap():
    bits = list(OWNERS.values())
    for i, a in enumerate(bits):
        for b in bits[i + 1:]:
            assert a & b == 0
    assert sum(bits) == 0xFF  # every bit has an owner
    assert SHADOW_MARK & STENCIL_SHADOW_BITS == SHADOW_MARK
    for plugin in (fog, outline):
        assert plugin.BIT & STENCIL_PLUGIN_BITS == plugin.BIT
    assert fog.BIT != outline.BIT


def test_the_level_codes():
    assert len(STENCIL_LEVELS) == MAX_BOUNCES + 1 == 5
    assert len(set(STENCIL_LEVELS)) == len(STENCIL_LEVELS)
    assert all(c & ~STENCIL_LEVEL_BITS == 0 for c in STENCIL_LEVELS)
    assert STENCIL_LEVELS[0] == 0 and STENCIL_LEVELS[1] == STENCIL_MIRROR_BIT == 0x80
    for k in range(1, len(STENCIL_LEVELS)):  # a Gray code: one bit flips per level
        assert bin(STENCIL_LEVELS[k - 1] ^ STENCIL_LEVELS[k]).count("1") == 1


_OPS = {"keep": lambda v, ref: v, "zero": lambda v, ref: 0, "replace": lambda v, ref: ref,
        "invert": lambda v, ref: ~v & 0xFF}


def stencil_after(s: Stencil, value: int, depth_passes: bool = True) -> int | None:
    """GL's stencil test and update on one value: the new value, or None if the test fails
    (only the funcs the chain uses: always, ==)."""
    if s.func == "==" and (s.ref & s.mask) != (value & s.mask):
        return None
    assert s.func in ("always", "==")
    new = _OPS[s.pass_ if depth_passes else s.depth_fail](value, s.ref)
    return (value & ~s.write_mask) | (new & s.write_mask)


@pytest.mark.parametrize("level", range(1, MAX_BOUNCES + 1))
def test_mark_and_resolve_move_one_level_and_touch_nothing_else(level):
    others = [0, SHADOW_MARK, fog.BIT | outline.BIT, 0x37]  # the other owners' bits
    for code in STENCIL_LEVELS:
        for rest in others:
            v = code | rest
            marked = stencil_after(MARK[level].stencil, v)
            if code == STENCIL_LEVELS[level - 1]:
                assert marked == STENCIL_LEVELS[level] | rest
                assert stencil_after(RESOLVE[level].stencil, marked) == v
                assert stencil_after(RESET[level].stencil, marked) == marked
            else:
                assert marked is None
            if code != STENCIL_LEVELS[level]:
                assert stencil_after(RESOLVE[level].stencil, v) is None
                assert stencil_after(RESET[level].stencil, v) is None


@pytest.mark.parametrize("level", range(1, MAX_BOUNCES + 1))
def test_a_view_confines_other_passes_to_its_level(level):
    """Any state a pass declares, confined by a level-k view, passes only where the field is
    k and never writes the field."""
    view = View(np.eye(4), np.eye(4), np.zeros(3), (4, 4),
                stencil_require=(STENCIL_LEVELS[level], STENCIL_LEVEL_BITS))
    declared = [Stencil("always", SHADOW_MARK, 0xFF, pass_="replace", write_mask=SHADOW_MARK),
                Stencil("==", SHADOW_MARK, SHADOW_MARK, pass_="zero", write_mask=SHADOW_MARK),
                Stencil("always", pass_="invert"), Stencil("always", pass_="zero")]
    for s in declared:
        confined = s.require(*view.stencil_require)
        for code in STENCIL_LEVELS:
            for rest in (0, SHADOW_MARK, 0x37):
                after = stencil_after(confined, code | rest)
                if code != STENCIL_LEVELS[level]:
                    assert after is None
                elif after is not None:
                    assert after & STENCIL_LEVEL_BITS == code


# ---------------------------------------------------------------------------- real GL

_GL = ctypes.CDLL(ctypes.util.find_library("OpenGL") or "libOpenGL.so.0")
_GL.glReadPixels.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                             ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p]
STENCIL_INDEX, UNSIGNED_BYTE = 0x1901, 0x1401


def read_stencil(target) -> np.ndarray:
    w, h = target.size_px
    out = np.zeros((h, w), dtype=np.uint8)
    target.bind()
    _GL.glReadPixels(0, 0, w, h, STENCIL_INDEX, UNSIGNED_BYTE, out.ctypes.data)
    return out


class StencilReader(Pass):
    """Reads the stencil buffer back where the chain places it, in every view it is drawn in
    (``in_reflections``) or in the real view only."""

    name = "stencil_reader"

    def __init__(self, name, *, after=(), before=(), in_reflections=True):
        super().__init__()
        self.name, self.after, self.before = name, after, before
        self.in_reflections = in_reflections
        self.seen: list[tuple[int, np.ndarray]] = []

    def draw(self, rc, frame, view):
        self.seen.append((view.level, read_stencil(rc.target)))


def test_every_pass_leaves_its_bits_at_zero(make_renderer):
    data = json.loads((ROOT / "projects" / "barbershop.json").read_text())
    data["passes"]["reflection"]["bounces"] = 4
    data["passes"]["fog"] = {"density": 0.05}
    data["passes"]["outline"] = {"objects": ["customer", "jar"]}
    frame = build_frame(parse_project(copy.deepcopy(data), str(ROOT / "projects" / "x.json"),
                                      ROOT / "projects"), size=(160, 90))
    reg = discover(entry_points=False)
    plugins, problems = reg.instantiate(frame.passes.plugins)
    assert not problems and {p.name for p in plugins} == {"fog", "outline"}
    readers = [StencilReader("after_opaque", after=("opaque",), before=("shadow",)),
               StencilReader("after_shadow", after=("shadow",), before=("fog",)),
               StencilReader("after_fog", after=("fog",), before=("transparent",),
                             in_reflections=False),
               StencilReader("after_transparent", after=("transparent",), before=("outline",)),
               StencilReader("after_all", after=("outline",), in_reflections=False)]
    r = make_renderer(passes=[*builtin_passes(), *readers], extra_passes=plugins)
    _, stats = r.render(frame)
    assert all(p.ran for p in stats.passes), stats.as_json()
    levels = [b.views for b in r.chain.pass_named("reflection").bounce_reports]
    assert len(levels) == 4 and all(levels[:3]), levels
    for reader in readers:
        seen_levels = {lv for lv, _ in reader.seen}
        assert seen_levels == ({0} if not reader.in_reflections else set(range(5)) - (
            set() if levels[3] else {4})), (reader.name, seen_levels)
        holds = set()  # levels some view of which had pixels
        for level, s in reader.seen:
            assert not (s & (0xFF ^ STENCIL_LEVEL_BITS)).any(), (reader.name, level)  # shadow, plugins
            field = s & STENCIL_LEVEL_BITS
            assert set(np.unique(field)) <= set(STENCIL_LEVELS[:level + 1]), (reader.name, level)
            if (field == STENCIL_LEVELS[level]).any():
                holds.add(level)
        assert holds == seen_levels, (reader.name, holds)
    assert not readers[-1].seen[0][1].any()  # the whole frame leaves the stencil clean
