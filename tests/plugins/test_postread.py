"""Reading the frame as textures (passes/postread.py): copies only for passes that declare
``reads``, once per frame and stale buffer, resolved with MSAA, depth as the depth test sees
it; the full-screen triangle; declarations checked."""
from __future__ import annotations

import numpy as np
import pytest

from planefx import reference
from planefx.passes import gl, math3d
from planefx.passes.chain import Chain
from planefx.passes.discovery import discover
from planefx.passes.plugin import (COLOR_UNIT, DEPTH_UNIT, FULLSCREEN_STATE, FullScreen,
                                   PluginPass)
from planefx.passes.postread import check_declaration
from plugscenes import BOX, FLOOR, SPHERE, dilate, frame, without_plugins
from test_fog import view_depth

TEXTURE_BINDING_2D = 0x8069

COPY = """
uniform sampler2D u_color;
out vec4 f_color;
void main() { f_color = texelFetch(u_color, ivec2(gl_FragCoord.xy), 0); }
"""
DEPTH = """
uniform sampler2D u_depth;
uniform mat4 u_clip_from_view;
out vec4 f_color;
void main() {
    float z = texelFetch(u_depth, ivec2(gl_FragCoord.xy), 0).r;
    float d = u_clip_from_view[3][2] / (2.0 * z - 1.0 + u_clip_from_view[2][2]);
    f_color = vec4(d / 20.0, z == 1.0 ? 1.0 : 0.0, 0.0, 1.0);
}
"""


class Copy(PluginPass):
    """Writes the colour copy back as it is: the image must not change."""

    name = "copy"
    reads = ("color",)

    def setup(self, rc):
        self.fs = FullScreen(rc.ctx, COPY)
        self.fs["u_color"].value = COLOR_UNIT

    def draw(self, rc, frame, view):
        assert rc.color_texture.unit == COLOR_UNIT and rc.depth_texture is None
        assert rc.color_texture.size_px == view.size_px
        rc.apply(FULLSCREEN_STATE, view)
        self.fs.draw()

    def release(self):
        self.fs.release()


class Again(Copy):
    name = "again"


class Quiet(Copy):
    """Reads colour and writes nothing (e.g. a pass that only measures)."""

    name = "quiet"
    writes = ()

    def draw(self, rc, frame, view):
        assert rc.color_texture is not None


class Depth(PluginPass):
    """Writes the view depth d / 20 from the depth copy into red, green where nothing was
    drawn (z = 1)."""

    name = "depthviz"
    reads = ("depth",)

    def setup(self, rc):
        self.fs = FullScreen(rc.ctx, DEPTH)
        self.fs["u_depth"].value = DEPTH_UNIT

    def draw(self, rc, frame, view):
        self.fs["u_clip_from_view"].write(math3d.gl_bytes(view.clip_from_view))
        rc.apply(FULLSCREEN_STATE, view)
        self.fs.draw()

    def release(self):
        self.fs.release()


def _frame(*names, objects=(FLOOR, BOX, SPHERE)):
    return frame(list(objects), plugins={n: {"enabled": True} for n in names})


def test_a_frame_with_no_reading_pass_copies_nothing(make_renderer):
    fr = _frame()
    fr.passes.plugins["copy"] = {"enabled": False}  # in the chain, switched off
    for r in (make_renderer(extra_passes=[Copy()]), make_renderer()):
        _, stats = r.render(fr)
        assert all(p.ran == (p.name == "opaque") for p in stats.passes)
        assert r.chain.reads.copies == [] and r.chain.reads.allocated == []


@pytest.mark.parametrize("samples", [0, 4])
def test_the_colour_copy_is_the_frame_resolved(make_renderer, samples):
    fr = _frame("copy")
    r = make_renderer(extra_passes=[Copy()], samples=samples)
    img, stats = r.render(fr)
    assert {p.name: p.ran for p in stats.passes}["copy"]
    assert r.chain.reads.copies == [("copy", "color")]
    plain, _ = make_renderer(samples=samples).render(without_plugins(fr))
    assert np.array_equal(img, plain)  # the resolve of identical samples is the resolve
    img, _ = r.render(fr)  # once per frame, every frame
    assert r.chain.reads.copies == [("copy", "color")]
    for unit in (COLOR_UNIT, DEPTH_UNIT):  # unbound after the pass
        gl.glActiveTexture(gl.TEXTURE0 + unit)
        assert gl.get_int(TEXTURE_BINDING_2D) == 0
    gl.glActiveTexture(gl.TEXTURE0)


def test_a_copy_is_made_again_only_after_a_pass_wrote_that_buffer(make_renderer):
    r = make_renderer(extra_passes=[Copy(), Again()])
    r.render(_frame("copy", "again"))
    assert r.chain.reads.copies == [("copy", "color"), ("again", "color")]  # copy wrote
    r = make_renderer(extra_passes=[Quiet(), Copy()])
    img, _ = r.render(_frame("quiet", "copy"))
    assert r.chain.reads.copies == [("quiet", "color")]  # quiet wrote nothing: still current


@pytest.mark.parametrize("samples, depth", [(0, "depth24"), (0, "depth32f"), (4, "depth24")])
def test_the_depth_copy_gives_the_view_depth(make_renderer, samples, depth):
    fr = _frame("depthviz", objects=(FLOOR, BOX))
    r = make_renderer(extra_passes=[Depth()], samples=samples, depth=depth)
    img, _ = r.render(fr)
    assert r.chain.reads.copies == [("depthviz", "depth")]
    d = view_depth(fr)  # float64, from the rays through the pixel centres (floor: y = 0)
    hit = d < 12.0  # surely on the 30 x 30 floor or the box
    assert (img[~np.isfinite(d)][:, 1] == 255).all() and (img[hit][:, 1] == 0).all()
    allowed = np.full(d.shape, 20.0 / 255)  # 8-bit red
    if samples:  # one sample per pixel, at that sample's position, up to ~½ px off centre
        gy, gx = np.gradient(np.where(np.isfinite(d), d, 100.0))
        allowed += 0.75 * (np.abs(gx) + np.abs(gy))
        hit &= reference.render(without_plugins(fr)).interior_mask()  # not on silhouettes
    err = np.abs(img[..., 0] / 255.0 * 20.0 - d)[hit]
    assert (err <= allowed[hit]).all(), f"{(err > allowed[hit]).sum()} pixels off"


def test_declarations_are_checked():
    class Normals(PluginPass):
        name = "normals"
        reads = ("normals",)

    class Mirrored(Copy):
        name = "mirrored"
        in_reflections = True

    class Listed(Copy):
        name = "listed"
        reads = ["color"]

    with pytest.raises(ValueError, match="reads names 'normals'; allowed: color, depth"):
        check_declaration(Normals)
    with pytest.raises(ValueError, match="cannot be redrawn inside mirrors"):
        check_declaration(Mirrored)
    with pytest.raises(TypeError, match="reads must be a tuple of names"):
        check_declaration(Listed)
    with pytest.raises(ValueError, match="cannot be redrawn inside mirrors"):
        Chain(None, [Mirrored()])


def test_the_registry_refuses_a_bad_declaration(tmp_path):
    (tmp_path / "mirrored.py").write_text(
        "from planefx.passes.plugin import PluginPass\n"
        "class Post(PluginPass):\n"
        "    name = 'mirrored'\n"
        "    reads = ('color',)\n"
        "    in_reflections = True\n")
    reg = discover([tmp_path], entry_points=False)
    assert reg.names() == []
    assert "cannot be redrawn inside mirrors" in reg.refused["mirrored"]


def test_the_full_screen_triangle_covers_the_view_inside_the_scissor(make_renderer):
    """v_uv is (i + ½) / w at pixel centres; the view's scissor and the state confine it."""
    from dataclasses import replace as dreplace

    class Uv(PluginPass):
        name = "uv"

        def setup(self, rc):
            self.fs = FullScreen(rc.ctx, "in vec2 v_uv; out vec4 f_color;\n"
                                         "void main() { f_color = vec4(v_uv, 0.0, 1.0); }")

        def draw(self, rc, frame, view):
            rc.apply(dreplace(FULLSCREEN_STATE, scissor=(8, 4, 40, 20)), view)
            self.fs.draw()

        def release(self):
            self.fs.release()

    fr = _frame("uv")
    img, _ = make_renderer(extra_passes=[Uv()]).render(fr)
    plain, _ = make_renderer().render(without_plugins(fr))
    w, h = fr.camera.size_px
    rows = slice(h - 24, h - 4)  # GL rows 4..23, top row first
    inside = np.zeros((h, w), dtype=bool)
    inside[rows, 8:48] = True
    assert np.array_equal(img[~inside], plain[~inside])
    u = (np.arange(w) + 0.5) / w
    v = ((h - 1 - np.arange(h)) + 0.5) / h
    want = np.floor(255 * np.stack(np.broadcast_arrays(u[None, :], v[:, None]), -1) + 0.5)
    assert np.abs(img[inside][:, :2] - want[inside]).max() <= 1
    assert (img[inside][:, 2] == 0).all()


def test_a_full_screen_draw_in_a_mirrored_view_stays_inside_the_mirror(make_renderer):
    """Through ``rc.apply(state, view)`` the view's stencil region confines the triangle."""

    class MirrorTint(PluginPass):
        name = "mirror_tint"
        in_reflections = True

        def setup(self, rc):
            self.fs = FullScreen(rc.ctx, "out vec4 c; void main() { c = vec4(1, 0, 0, 1); }")

        def draw(self, rc, frame, view):
            if view.mirrored:  # only inside mirrors
                rc.apply(FULLSCREEN_STATE, view)
                self.fs.draw()

        def release(self):
            self.fs.release()

    mirror = {"name": "mirror", "mesh": {"primitive": "plane", "size": [4, 3]},
              "transform": {"translation": [0, 1.5, -3], "rotation_deg": [90, 0, 0]},
              "material": {"color": [0.7, 0.8, 0.9], "alpha": 0.3}, "mirror": True}
    fr = frame([FLOOR, BOX, mirror], plugins={"mirror_tint": {"enabled": True}})
    img, stats = make_renderer(extra_passes=[MirrorTint()]).render(fr)
    plain, _ = make_renderer().render(without_plugins(fr))
    ref = reference.render(without_plugins(fr))
    on_mirror = ref.item == [it.name for it in fr.items].index("mirror")
    changed = (img != plain).any(axis=2)
    assert on_mirror.sum() > 500
    assert not (changed & ~dilate(on_mirror, 1)).any()
    inner = on_mirror & ref.interior_mask()
    assert changed[inner].mean() > 0.99
    # C = a_m · C_mirror + (1 − a_m) · red there: red at least 0.7
    assert img[inner][:, 0].min() >= np.floor(255 * 0.7)
