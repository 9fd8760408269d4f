"""The readback and the frame target guarded (issue 27): a plugin that leaves the pixel
store, a pixel buffer, the read framebuffer, a sampler or a query changed, or that deletes,
detaches or rebinds the frame target, is disabled and the frame drawn again, the same image
as without it (and that image matches the reference renderer); the readback sets the pack
state itself, so nothing left behind makes it write past its buffer."""
from __future__ import annotations

import ctypes

import numpy as np
import pytest

from planefx import reference
from planefx.passes import bindings, gl
from planefx.passes.glstate import GLState
from planefx.passes.plugin import PluginPass

from hostile_cases import scene_frame
from pixels import compare


def _buffer(target: int):
    def bind(rc):
        buf = rc.ctx.buffer(reserve=64)
        gl.glBindBuffer(target, buf.glo)
    return bind


def _query(rc):
    q = gl.GLuint(0)
    gl.glGenQueries(1, ctypes.byref(q))
    gl.glBeginQuery(gl.ANY_SAMPLES_PASSED, q)


def _delete(label):
    def delete(rc):
        t = rc.target
        if label == "framebuffer":
            gl.glDeleteFramebuffers(1, ctypes.byref(gl.GLuint(t.glo)))
        elif label == "colour":
            delete = gl.glDeleteTextures if t.samples else gl.glDeleteRenderbuffers
            delete(1, ctypes.byref(gl.GLuint(t._color.glo)))
        elif label == "depth":
            gl.glDeleteRenderbuffers(1, ctypes.byref(gl.GLuint(t._ds.glo.value)))
        elif label == "detach":
            gl.glFramebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_STENCIL_ATTACHMENT,
                                         gl.RENDERBUFFER, 0)
        elif label == "resolve":
            gl.glDeleteFramebuffers(1, ctypes.byref(gl.GLuint(t._resolve.glo)))
        elif label == "release":
            t.release()
    return delete


#: (name, what the plugin does with rc, the words of the reason)
LEAKS = [
    ("pack_row_length", lambda rc: gl.glPixelStorei(gl.PACK_ROW_LENGTH, 1 << 16),
     "pack_row_length=65536"),
    ("pack_skip_rows", lambda rc: gl.glPixelStorei(gl.PACK_SKIP_ROWS, 5000),
     "pack_skip_rows=5000"),
    ("pack_skip_pixels", lambda rc: gl.glPixelStorei(gl.PACK_SKIP_PIXELS, 77),
     "pack_skip_pixels=77"),
    ("unpack_row_length", lambda rc: gl.glPixelStorei(gl.UNPACK_ROW_LENGTH, 999),
     "unpack_row_length=999"),
    ("unpack_skip_rows", lambda rc: gl.glPixelStorei(gl.UNPACK_SKIP_ROWS, 3),
     "unpack_skip_rows=3"),
    ("pack_buffer", _buffer(gl.PIXEL_PACK_BUFFER), "pack_buffer="),
    ("unpack_buffer", _buffer(gl.PIXEL_UNPACK_BUFFER), "unpack_buffer="),
    ("read_framebuffer", lambda rc: gl.glBindFramebuffer(gl.READ_FRAMEBUFFER, 0),
     "read_framebuffer=0"),
    ("read_buffer", lambda rc: gl.glReadBuffer(0), "read_buffer=0x0000"),
    ("sampler", lambda rc: rc.ctx.sampler().use(location=5), "samplers=(0, 0, 0, 0, 0, "),
    ("query", _query, "+query any_samples_passed"),
    ("restart_index", lambda rc: gl.glPrimitiveRestartIndex(0), "restart_index=0"),
    ("draw_buffer", lambda rc: gl.glDrawBuffer(0), "draw buffer=0x0000"),
    ("framebuffer", lambda rc: gl.glBindFramebuffer(gl.FRAMEBUFFER, 0),
     "draw framebuffer=0 (not the frame target's)"),
    ("delete_target", _delete("framebuffer"), "deleted the frame target's framebuffer"),
    ("delete_colour", _delete("colour"), "the frame target's "),
    ("delete_depth", _delete("depth"), "the frame target's "),
    ("detach_depth", _delete("detach"), "changed the frame target's attachment 0x8d00"),
    ("release_target", _delete("release"), "deleted the frame target's framebuffer"),
]
_NAMED = {n for n, _, _ in LEAKS}
for _name, _pack, _unpack, _default in bindings._STORE:  # every pixel-store parameter
    for _which, _enum in (("pack", _pack), ("unpack", _unpack)):
        if f"{_which}_{_name}" not in _NAMED and _name not in bindings.TOLERATED:
            _value = 2 if _name == "alignment" else 1 if _name in ("swap_bytes",
                                                                  "lsb_first") else 9
            LEAKS.append((f"{_which}_{_name}",
                          lambda rc, e=_enum, v=_value: gl.glPixelStorei(e, v),
                          f"{_which}_{_name}={_value}"))
SAMPLED = ["pack_row_length", "pack_skip_rows", "pack_buffer", "delete_target",
           "delete_colour"]


def leaver(name, leave):
    def draw(self, rc, frame, view):
        rc.apply(GLState(depth_test=False), view)
        rc.painter.fill((1.0, 0.0, 0.0, 1.0))  # must not survive
        leave(rc)
    return type(name.title(), (PluginPass,), {"name": name, "draw": draw})


@pytest.fixture(scope="module")
def scene():
    fr = scene_frame()
    return fr, reference.render(fr)


@pytest.fixture(scope="module")
def clean_images(gl_ctx, scene):
    """The frame without plugins at 0 and 4 samples; the exact one matches the reference."""
    from planefx.passes.renderer import Renderer
    out = {}
    for samples in (0, 4):
        r = Renderer(ctx=gl_ctx, samples=samples)
        out[samples] = r.render(scene[0])[0].copy()
        r.release()
    c = compare(out[0], scene[1])
    assert c.mismatch_fraction == 0.0, str(c)
    return out


def _render_with(make_renderer, scene, name, leave, samples):
    r = make_renderer(extra_passes=[leaver(name, leave)()], samples=samples)
    img, stats = r.render(scene[0])
    img2, _ = r.render(scene[0])  # the next frame too: nothing was left behind
    assert f"plugin pass {name!r} disabled: " in " ".join(stats.problems), stats.problems
    return img.copy(), img2.copy(), {p.name: p for p in stats.passes}[name]


@pytest.mark.parametrize("name, leave, reason", LEAKS, ids=[n for n, _, _ in LEAKS])
def test_a_plugin_leaving_readback_or_target_state_is_disabled(make_renderer, scene,
                                                               clean_images, name, leave,
                                                               reason):
    img, img2, rep = _render_with(make_renderer, scene, name, leave, 0)
    assert not rep.ran and rep.reason.startswith("disabled: "), rep
    assert reason in rep.reason, rep.reason
    assert np.array_equal(img, clean_images[0]) and np.array_equal(img2, clean_images[0])
    assert compare(img, scene[1]).mismatch_fraction == 0.0
    assert bindings.read_bindings().pack[1:] == bindings.BINDINGS_BASELINE.pack[1:]  # (read: 1)


@pytest.mark.parametrize("name", SAMPLED)
def test_the_same_with_msaa(make_renderer, scene, clean_images, name):
    leave, reason = next((lv, rs) for n, lv, rs in LEAKS if n == name)
    img, img2, rep = _render_with(make_renderer, scene, name, leave, 4)
    assert not rep.ran and reason in rep.reason, rep.reason
    assert np.array_equal(img, clean_images[4]) and np.array_equal(img2, clean_images[4])


def test_deleting_the_resolve_framebuffer_under_msaa(make_renderer, scene, clean_images):
    img, _, rep = _render_with(make_renderer, scene, "resolve", _delete("resolve"), 4)
    assert "deleted the frame target's resolve framebuffer" in rep.reason, rep.reason
    assert np.array_equal(img, clean_images[4])


def test_the_readback_sets_the_pack_state_itself(make_renderer, scene, clean_images):
    """State changed between frames, behind the chain's back (no plugin to blame): the
    read still fills the image's buffer exactly."""
    r = make_renderer()
    r.render(scene[0])
    keep = r.ctx.buffer(reserve=1 << 16)
    gl.glPixelStorei(gl.PACK_ROW_LENGTH, 1 << 16)
    gl.glPixelStorei(gl.PACK_SKIP_ROWS, 4000)
    gl.glPixelStorei(gl.PACK_ALIGNMENT, 8)
    gl.glBindBuffer(gl.PIXEL_PACK_BUFFER, keep.glo)
    img, _ = r.render(scene[0])
    assert np.array_equal(img, clean_images[0])
    keep.release()


@pytest.mark.parametrize("where", ["setup", "skip_reason"])
def test_a_target_deleted_outside_draw_is_caught_too(make_renderer, scene, clean_images,
                                                     where):
    class Deleter(PluginPass):
        name = "deleter"

        def setup(self, rc):
            self.rc = rc
            if where == "setup":
                _delete("framebuffer")(rc)

        def skip_reason(self, frame):
            if where == "skip_reason":
                _delete("framebuffer")(self.rc)

        def draw(self, rc, frame, view):
            pass

    r = make_renderer(extra_passes=[Deleter()])
    img, stats = r.render(scene[0])
    rep = {p.name: p for p in stats.passes}["deleter"]
    assert "deleted the frame target's framebuffer" in rep.reason, rep.reason
    assert np.array_equal(img, clean_images[0])


def test_what_moderngl_changes_itself_is_put_back_not_blamed(make_renderer, scene,
                                                            clean_images):
    """A plugin using moderngl (a texture made and used on its own unit) leaves the
    alignments and the active texture unit changed: it keeps running, the state is put back."""
    class Textured(PluginPass):
        name = "textured"

        def setup(self, rc):
            self.tex = rc.ctx.texture((2, 2), 4)

        def draw(self, rc, frame, view):
            self.tex.use(location=9)
            gl.glPixelStorei(gl.PACK_ALIGNMENT, 8)
            gl.glPixelStorei(gl.UNPACK_ALIGNMENT, 2)

        def release(self):
            self.tex.release()

    r = make_renderer(extra_passes=[Textured()])
    img, stats = r.render(scene[0])
    assert {p.name: p.ran for p in stats.passes}["textured"] and stats.problems == []
    assert np.array_equal(img, clean_images[0])
    assert gl.get_int(gl.ACTIVE_TEXTURE) == gl.TEXTURE0
    assert gl.get_int(gl.UNPACK_ALIGNMENT) == 4
