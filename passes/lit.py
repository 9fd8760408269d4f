"""The scene painter: the shared program (``lit.glsl``) and the GPU mesh cache.

Every pass that draws scene geometry goes through :meth:`ScenePainter.draw_batch` (or
:meth:`~ScenePainter.draw` for one item), so all of them run the very same vertex code (stencil
marks and redraws line up exactly). Matrices are composed in float64 relative to the camera and
uploaded as float32. Meshes are uploaded once per content key and kept until :meth:`evict`
(which the editor calls after each frame) or :meth:`release`. The module is long because
every draw of every pass goes through it: the program variants (light count, texture, light
model, visibility), the lights' upload, the instanced, culled and textured draws.

Every draw is instanced: the items of a call are grouped by mesh, their per-item data (the
matrices, colour, clip planes) written into one instance buffer, and each mesh group is one
``glDrawArraysInstancedBaseInstance``. So a frame's Python and GL work per pass does not grow
with the number of items that share meshes, and on llvmpipe per-instance attributes cost less
per vertex than any other way of feeding per-item data (uniforms per draw, or a table fetched
with ``texelFetch`` in the vertex stage: 9.6 against 11.4 and 15.7 ms for 64 icospheres).

What a draw issues (its instance rows as bytes, its whole-mesh draws, its culled multi-draw:
a :class:`~passes.drawbuffers.Plan`) is kept for the next frame (:mod:`passes.memo`), keyed
by the program, :attr:`View.draw_key` (or only the view's matrix for a draw the CPU cannot
cull), the culling switches and the draw's view-free part: a frame that repeats a draw of the
last one only uploads the rows and issues the calls. That part (model matrices, colours, clip
planes, the grouping by mesh: :class:`~passes.drawplan.FreePart`) is kept by value (each
item's :attr:`~passes.frame.DrawItem.key`, the call's arguments) and found by the identity of
the draw's items first (the same objects frame to frame), so a new view (a moving camera)
costs two matrix products for the rows and the culling. The chain starts a generation per
frame (:meth:`ScenePainter.next_frame`).

Flat draws (stencil marks, shadows, fills) use a second program compiled from the same source
with ``FLAT_ONLY`` defined in the fragment stage only: the vertex stage is the very same code,
and ``invariant gl_Position`` makes both programs produce the same positions and depths. On
llvmpipe the lit fragment code costs about 10x a flat one per pixel even when a uniform branch
skips it (docs/numerics.md, "Where the time goes").
"""
from __future__ import annotations

import operator
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from . import drawplan, gl, math3d, triangles
from .drawbuffers import INSTANCE_FLOATS, DrawBuffers, Plan
from .memo import Memo, array_key
from .base import View
from .frame import MAX_LIGHTS, DrawItem, Frame, Mesh
from .glsl import glsl_file, load_program
from .textures import linear_half

if TYPE_CHECKING:
    import moderngl

#: the texture units of the physical shadows' visibility textures (passes/visibility.py)
VIS_UNITS = (9, 10, 11, 12)  # after MATERIAL_UNIT
#: the texture unit a textured draw binds its material's texture on (the passes use 1-7)
MATERIAL_UNIT = 8
#: bytes of material textures the painter keeps on the GPU (the least recently used go)
TEXTURE_CACHE_BYTES = 512 << 20
LIT_SOURCE = glsl_file(Path(__file__).with_name("lit.glsl"))

_SCREEN_QUAD = Mesh("planefx:screen-quad",
                    np.array([[-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, -1, 1], [1, 1, 1],
                              [-1, 1, 1]], dtype=np.float64),
                    np.tile([0.0, 0.0, 1.0], (6, 1)))


def sampling_key(tex) -> tuple:
    """What a :class:`~passes.frame.Texture`'s GL texture depends on: its texels' key, wrap
    and filter (one image may be sampled two ways in one frame)."""
    return tex.key, tex.wrap, tex.filter


class ScenePainter:
    """Draws DrawItems with SPEC shading (§1) or a flat colour, through a :class:`View`.

    The lit program is compiled once per light count (``LIGHT_COUNT`` defined in its fragment
    stage) when :meth:`set_lights` first meets that count; ``program`` is the one in use.
    ``source`` replaces ``lit.glsl`` for a pass that needs a variant of it (it must keep every
    uniform and input of ``lit.glsl``, e.g. by wrapping its ``main``: see ``LIT_SOURCE``), and
    ``on_compile(program)`` sets up each lit program it compiles (e.g. sampler units).
    :attr:`uniforms` holds that source's own per-draw values: every lit program a draw uses
    (the untextured one and its ``TEXTURED`` variant alike) gets them.
    """

    def __init__(self, ctx: moderngl.Context, source: str | None = None, *,
                 on_compile: Callable[[moderngl.Program], None] | None = None) -> None:
        self.ctx = ctx
        self._source = LIT_SOURCE if source is None else source
        self._on_compile = on_compile
        # (light count, textured, physical, visibility textures, multisample) -> program
        self._lit: dict[tuple, moderngl.Program] = {}
        self.program = self._lit_program(0)
        self._flat: moderngl.Program | None = None  # compiled on the first flat draw
        self._buffers = DrawBuffers(ctx)
        self._use_program = gl.raw(gl.glUseProgram)
        # mesh key -> (vbo, {program glo: vertex array}) for plugins' own programs (vao())
        self._plugin_meshes: dict[str, tuple[moderngl.Buffer, dict]] = {}
        #: triangles that cover no pixel centre may be left out (no MSAA; set per frame)
        self.exact_coverage = False
        #: False: GL sees every triangle of every draw (to measure or check the culling)
        self.cpu_culling = True
        #: sample material textures through mipmaps (trilinear; nearest textures pick the
        #: nearest level): faster for minified textures, but no longer the reference's texel
        self.mipmaps = False
        self._clip_from_view: dict[int, bytes] = {}  # program glo -> last upload
        self._positions = None  # the lights' float32 view-space positions last computed
        self._colours = None  # (their float32 rgb bytes, ambient), last computed
        self._colours_of = None  # (ambient, light keys) of _colours
        self._light_world = None  # (L, 4) the lights' world positions, of _colours_of
        self._light_count = 0
        self._variant = (False, 0, False)  # set_lights: (physical, visibility, multisample)
        # program glo -> [positions, colours it holds, its position, colour, ambient uniforms]
        self._uploaded: dict[int, list] = {}
        #: name -> value of the source's own uniforms, given to every lit program drawn with
        self.uniforms: dict[str, object] = {}
        self._uniforms_of: dict[int, tuple] = {}  # program glo -> the uniforms it holds
        self._textures: dict[tuple, tuple] = {}  # (key, mipmaps) -> (moderngl texture, bytes)
        self._lights_for = None  # (frame, visibility, multisample, ambient, lights...)
        self._lights_view = None  # the view of the last set_lights
        self._lights_of = None  # the view matrix's bytes of _positions
        self._plans = Memo()  # the Plan of each draw of this frame and the last one
        # a draw's inputs' identities and values -> (its FreePart, most triangles, the
        # inputs), for this frame and the last (so it holds no older frame's items or meshes)
        self._free_of = Memo()
        self._view_inverse = (None, None)  # (a view_from_world, its 3x3 part's inverse)

    # ------------------------------------------------------------------ programs
    def _lit_program(self, count: int, textured: bool = False, physical: bool = False,
                     visibility: int = 0, multisample: bool = False) -> moderngl.Program:
        """The lit program for ``count`` lights (``textured``: its colour times the
        material's texture); ``physical``: the physical light model's falloff;
        ``visibility`` > 0: a receiver's redraw reading that many visibility textures
        (:mod:`passes.visibility`, on :data:`VIS_UNITS`), per sample when ``multisample``."""
        key = (count, textured, physical, visibility, multisample and visibility > 0)
        prog = self._lit.get(key)
        if prog is None:
            defines = [f"LIGHT_COUNT {count}", *(("TEXTURED",) if textured else ())]
            if physical:
                defines.append("PHYSICAL")
            if visibility:
                defines.append(f"VISIBILITY {visibility}")
                if multisample:
                    defines.append("MULTISAMPLE")
            prog = load_program(self.ctx, self._source, fragment_defines=tuple(defines))
            if self._on_compile is not None:
                self._on_compile(prog)
            if textured and "u_texture" in prog:
                prog["u_texture"].value = MATERIAL_UNIT
            if visibility:
                units = VIS_UNITS[:visibility]
                prog["u_vis"].value = units if len(units) > 1 else units[0]
            self._lit[key] = prog
        return prog

    def vao(self, mesh: Mesh, *, program: moderngl.Program) -> moderngl.VertexArray:
        """The vertex array of ``mesh`` for a plugin's own ``program``, its vertices uploaded
        once per mesh key as float32: ``in_position`` and, when the program declares it,
        ``in_normal``; ``render()`` draws the mesh. (The painter's own programs draw through
        :meth:`draw` and :meth:`draw_batch`, from the arena.)"""
        hit = self._plugin_meshes.get(mesh.key)
        if hit is None:
            data = np.hstack([mesh.positions, mesh.normals]).astype(np.float32)
            hit = self._plugin_meshes[mesh.key] = (self.ctx.buffer(data.tobytes()), {})
        vbo, vaos = hit
        vao = vaos.get(program.glo)
        if vao is None:
            layout = (("3f 3f", "in_position", "in_normal") if "in_normal" in program
                      else ("3f 12x", "in_position"))  # a stage may drop the normal
            vao = vaos[program.glo] = self.ctx.vertex_array(program, [(vbo, *layout)])
        return vao

    def _flat_program(self) -> moderngl.Program:
        if self._flat is None:
            self._flat = load_program(self.ctx, self._source, fragment_defines=("FLAT_ONLY",))
        return self._flat

    def set_lights(self, frame: Frame, view: View, *, visibility: int = 0,
                   multisample: bool = False) -> None:
        """Select the lit program for the frame's light count and light model (with
        ``visibility`` textures: the physical shadows' receiver redraw) and upload ambient
        and the lights, moved into ``view``'s space (float64 → float32)."""
        same = (frame, visibility, multisample, frame.ambient, *frame.lights)
        last = self._lights_for
        if last is None or len(same) != len(last) or not all(map(operator.is_, same, last)):
            self._select_lights(frame, visibility, multisample)
            self._lights_for = same
        elif view is self._lights_view:
            return  # this very view and frame: its program selected, its lights uploaded
        self._lights_view = view
        # by value: the views of a frame that share a matrix (a mirror's region, the real
        # view) share the rows
        key = view.draw_key[0]
        if key != self._lights_of:
            self._lights_of = key
            self._positions = (self._light_world @ view.view_from_world.T).astype(
                np.float32).tobytes() + bytes(16 * (MAX_LIGHTS - self._light_count))
        self._upload_lights(self.program)

    def _select_lights(self, frame: Frame, visibility: int, multisample: bool) -> None:
        """:meth:`set_lights`' work that needs no view: the program, and the lights' world
        positions, colours and ambient (by value: an editor's rebuilt frame keeps them)."""
        if len(frame.lights) > MAX_LIGHTS:
            raise ValueError(f"at most {MAX_LIGHTS} lights are supported, got {len(frame.lights)}")
        count = self._light_count = len(frame.lights)
        self._variant = (frame.physical, visibility, multisample)
        self.program = self._lit_program(count, False, *self._variant)
        colours_of = (float(frame.ambient), *[light.key for light in frame.lights])
        if colours_of != self._colours_of:
            self._colours_of = colours_of
            self._light_world = np.array([light.position for light in frame.lights],
                                         dtype=np.float64).reshape(count, 4)
            rgb = np.array([np.asarray(light.color) * light.intensity for light in frame.lights],
                           dtype=np.float32).reshape(count, 3)
            self._colours = (rgb.tobytes() + bytes(12 * (MAX_LIGHTS - count)),
                             float(frame.ambient))
            self._lights_of = None

    def _upload_lights(self, prog: moderngl.Program) -> None:
        """Give ``prog`` the light uniforms :meth:`set_lights` made last (those it lacks)."""
        if self._colours is None:
            return
        held = self._uploaded.get(prog.glo)
        if held is None:  # the compiler sizes the arrays to the light count (or drops them)
            has = "u_light_pos" in prog
            held = self._uploaded[prog.glo] = [
                None, None, prog["u_light_pos"] if has else None,
                prog["u_light_rgb"] if has else None,
                prog["u_ambient"] if "u_ambient" in prog else None]
        pos_u, rgb_u, ambient_u = held[2:]
        if held[0] != self._positions:
            held[0] = self._positions
            if pos_u is not None:
                pos_u.write(self._positions[:16 * pos_u.array_length])
        if held[1] != self._colours:
            held[1] = self._colours
            rgb_b, ambient = self._colours
            if rgb_u is not None:
                rgb_u.write(rgb_b[:12 * rgb_u.array_length])
            if ambient_u is not None:
                ambient_u.value = ambient

    def _set_uniforms(self, prog: moderngl.Program) -> None:
        """Give the lit program ``prog`` the values of :attr:`uniforms` (if it lacks them)."""
        key = tuple(self.uniforms.items())
        if self._uniforms_of.get(prog.glo) != key:
            self._uniforms_of[prog.glo] = key
            for name, value in key:
                if name in prog:  # (a stage may leave it out)
                    prog[name].value = value

    # ------------------------------------------------------------------ drawing
    def draw(self, item: DrawItem, view: View, *, alpha: float | None = None,
             flat: tuple[float, float, float, float] | None = None,
             world_from_local: np.ndarray | None = None,
             clip_planes_local: tuple[np.ndarray, ...] = ()) -> None:
        """Draw ``item`` through ``view`` in the current GL state.

        ``flat`` draws an unlit RGBA colour instead of SPEC shading (call :meth:`set_lights`
        first otherwise). ``world_from_local`` replaces the item's model matrix (e.g. composed
        with a shadow matrix). ``clip_planes_local`` are extra clip planes (4,) in the item's
        local coordinates, after the view's clip plane; at most 3 in all.
        """
        self.draw_batch(
            [item], view, alpha=alpha, flat=flat,
            world_from_local=None if world_from_local is None else world_from_local[None],
            clip_planes_local=(np.asarray(clip_planes_local, dtype=np.float64)[None]
                               if len(clip_planes_local) else None))

    def draw_batch(self, items: list[DrawItem], view: View, *, alpha: float | None = None,
                   flat: tuple[float, float, float, float] | None = None,
                   world_from_local: np.ndarray | None = None,
                   clip_planes_local: np.ndarray | None = None, faces: str = "all",
                   toward: np.ndarray | None = None,
                   flat_program: moderngl.Program | None = None) -> None:
        """Draw ``items`` as :meth:`draw` would one by one, in one instanced draw per mesh.

        Items are drawn grouped by mesh (in the order the meshes first appear), so use it where
        the order of the items does not matter (depth-tested opaque draws, stencil marks,
        shadows blended once per pixel, transparent items that do not overlap on screen).
        ``world_from_local`` (M, 4, 4) and ``clip_planes_local`` (M, k, 4) are per item.

        ``faces`` "front" or "back" says that the current state culls the other side (GL
        culling, the faces turned away from / towards ``toward``, a homogeneous world point
        (4,), by default the view's eye): the painter may then leave those triangles out
        before GL sees them (:mod:`triangles`), and those that cover no pixel centre, when
        that saves time (small triangles, no MSAA: :attr:`exact_coverage`). ``faces``
        "back_then_front" (only where :meth:`splits_faces`, with no culling in the state) draws
        each item's faces turned away from ``toward`` first, then the others: the two draws of
        the transparent pass in one. ``flat_program`` replaces the flat program of a ``flat``
        draw (a variant of ``lit.glsl``'s with its vertex stage, e.g. the physical shadows'
        fast path).
        """
        if not items:
            return
        if faces not in _FACES:
            raise ValueError(f"faces must be one of {_FACES}, not {faces!r}")
        if flat is not None or not any([it.texture is not None for it in items]):
            prog = self.program if flat is None else (
                self._flat_program() if flat_program is None else flat_program)
            if flat is None:
                self._set_uniforms(prog)
            self._draw(prog, items, view,
                       alpha, flat, world_from_local, clip_planes_local, faces, toward)
            return
        # textured items: one draw per texture (bound on MATERIAL_UNIT), the others first
        groups: dict = {}
        for k, it in enumerate(items):
            groups.setdefault(None if it.texture is None else sampling_key(it.texture),
                              []).append(k)
        for tkey in sorted(groups, key=lambda t: t is not None):
            rows = groups[tkey]
            prog = self.program
            if tkey is not None:
                prog = self._lit_program(self._light_count, True, *self._variant)
                self._upload_lights(prog)
                self.use_material_texture(items[rows[0]].texture)
            self._set_uniforms(prog)
            pick = (lambda a: None if a is None else np.asarray(a)[rows])
            self._draw(prog, [items[k] for k in rows], view, alpha, flat,
                       pick(world_from_local), pick(clip_planes_local), faces, toward)

    def use_material_texture(self, tex) -> None:
        """Bind the GL texture of ``tex`` (a :class:`~passes.frame.Texture`) on
        :data:`MATERIAL_UNIT` as the textured draws sample it (for a pass's own textured
        ``flat_program``)."""
        self._texture(tex).use(location=MATERIAL_UNIT)

    def _texture(self, tex) -> "moderngl.Texture":
        """The GL texture of a :class:`~passes.frame.Texture` (RGBA16F, its colour decoded
        from sRGB by :func:`~passes.textures.linear_half`; its wrap and filter; no mipmaps),
        uploaded once per :func:`sampling_key`; the least recently used ones go once they
        hold more than :data:`TEXTURE_CACHE_BYTES`."""
        key = (*sampling_key(tex), self.mipmaps)
        hit = self._textures.pop(key, None)
        if hit is None:
            w, h = tex.size
            t = self.ctx.texture((w, h), 4, linear_half(tex.rgba).tobytes(), dtype="f2")
            f = gl.NEAREST if tex.filter == "nearest" else gl.LINEAR
            t.filter = (f, f)
            if self.mipmaps:
                t.build_mipmaps()
                t.filter = (_MIPMAPPED[f], f)
            t.repeat_x = t.repeat_y = tex.wrap == "repeat"
            hit = (t, w * h * 8)
            total = sum(b for _, b in self._textures.values())
            while self._textures and total + hit[1] > TEXTURE_CACHE_BYTES:
                old, nbytes = self._textures.pop(next(iter(self._textures)))
                old.release()
                total -= nbytes
        self._textures[key] = hit  # the most recently used last
        return hit[0]

    def _draw(self, prog, items, view, alpha, flat, world_from_local, clip_planes_local, faces,
              toward) -> None:
        free, most = self._free(items, view.clip_plane, alpha, flat, world_from_local,
                                clip_planes_local)
        culls = faces == "back_then_front" or (
            self.exact_coverage and self.cpu_culling and most >= triangles.Culling.MIN_TRIANGLES)
        # without culling, a plan depends on the view's matrix alone (not its scissor or eye);
        # the free part by identity (found by value, or by its inputs' identities)
        vkey = view.draw_key
        glo = prog.glo
        key = (glo, vkey if culls else vkey[0], self.exact_coverage, self.cpu_culling, faces,
               None if toward is None else array_key(toward), free)
        plan = self._plan_of(key) or self._remember(
            key, self._plan_batch(view, flat, faces, toward, culls, free))
        self._issue(prog, glo, view.clip_from_view_bytes, plan)

    def _free(self, items, plane, alpha, flat, world_from_local, clip_planes_local):
        """``(free part, most triangles of an item)`` of a draw
        (:func:`~passes.drawplan.free_part`): kept for this frame and the last by the identity
        of its items, clip plane and flat tuple (held by the entry, so no other object takes
        their ids: they are not changed once made) and the values of the rest; else found by
        value in the memo."""
        ident = (None if alpha is None else float(alpha),
                 id(flat) if type(flat) is tuple else None if flat is None else array_key(flat),
                 None if world_from_local is None else array_key(world_from_local),
                 None if clip_planes_local is None else array_key(clip_planes_local), id(plane),
                 *map(id, items))
        hit = self._free_of.get(ident)
        if hit is not None:
            return hit[0], hit[1]
        free_key = ("free", ident[0], array_key(flat), ident[2], ident[3],
                    None if plane is None else plane.vec4.tobytes(), *[it.key for it in items])
        free = self._plans.get(free_key)
        if free is None:
            free = drawplan.free_part(items, alpha, flat, world_from_local,
                                      clip_planes_local, plane,
                                      self._buffers.grouping([it.mesh for it in items]))
            self._plans.put(free_key, free, free.nbytes)
        most = max([it.mesh.triangle_count for it in items])
        self._free_of.put(ident, (free, most, tuple(items), plane, flat), free.nbytes)
        return free, most

    def _plan_batch(self, view, flat, faces, toward, culls, free) -> Plan:
        """The instance rows and draws of :meth:`draw_batch` through ``view`` (before any
        cache), from the ``free`` part (:class:`~passes.drawplan.FreePart`); ``culls``: the
        draw may be culled on the CPU."""
        lit = flat is None
        vfw = view.view_from_world
        inverse = None
        if lit:
            if self._view_inverse[0] is not vfw:
                self._view_inverse = (vfw, drawplan.inverse3(vfw[:3, :3]))
            inverse = self._view_inverse[1]
        table = free.view_rows(vfw, inverse, lit)
        if culls:
            return self._buffers.plan(free.grouping, table, triangles.Culling(
                view, free, faces, toward, coverage=self.exact_coverage and self.cpu_culling))
        last = free.whole  # an unculled draw's calls are those of any view: only rows change
        if last is not None and self._buffers.holds(last):
            order = free.grouping[0]
            return Plan(last.rows, (table if order is None else table[order]).tobytes(),
                        last.whole, None, last.meshes)
        plan = self._buffers.plan(free.grouping, table, None)
        free.whole = plan._replace(table=b"")  # (its rows are the view's)
        return plan

    @staticmethod
    def splits_faces(items: list[DrawItem]) -> bool:
        """Can :meth:`draw_batch` draw ``items`` with ``faces="back_then_front"``? (It sorts
        their triangles on the CPU: not for more than :attr:`triangles.Culling.MAX_TRIANGLES`.)"""
        return (sum(it.mesh.triangle_count for it in items) <= triangles.Culling.MAX_TRIANGLES
                and all(it.mesh.triangle_count <= triangles.Culling.MAX_MESH for it in items))

    def fill(self, rgba, *, depth: float = 1.0) -> None:
        """Cover the whole viewport (within the current state's stencil and scissor) with a flat
        colour at window depth ``depth`` (0 near .. 1 far)."""
        prog = self._flat_program()
        key = ("fill", prog.glo, array_key(rgba), float(depth))
        plan = self._plan_of(key)
        if plan is None:
            quad = np.eye(4)
            quad[2, 2] = 0.0
            quad[2, 3] = 2.0 * depth - 1.0
            table = np.zeros((1, INSTANCE_FLOATS), dtype=np.float32)
            table[0, 0:16] = quad.T.ravel()
            table[0, 25:29] = rgba
            table[0, 29:41] = np.tile(drawplan.NO_CLIP, 3)
            plan = self._remember(key, self._buffers.plan(
                self._buffers.grouping([_SCREEN_QUAD]), table, None))
        self._issue(prog, prog.glo, _IDENTITY_BYTES, plan)

    # ------------------------------------------------------------------ plans of draws
    def next_frame(self) -> None:
        """Start a frame: the plans of draws the last two frames made are kept, older ones
        dropped."""
        self._plans.next_frame()
        self._free_of.next_frame()

    def _plan_of(self, key) -> Plan | None:
        """The plan made for ``key`` this frame or the last one, if the arena still holds its
        meshes where it did."""
        plan = self._plans.get(key)
        return plan if plan is not None and self._buffers.holds(plan) else None

    def _remember(self, key, plan: Plan) -> Plan:
        return self._plans.put(key, plan, plan.nbytes)

    def _issue(self, prog, glo: int, cfv: bytes, plan: Plan) -> None:
        """Upload ``plan``'s instance rows and issue its draws with ``prog`` (its ``glo``),
        ``cfv`` its clip_from_view (float32 bytes)."""
        last = self._clip_from_view.get(glo)
        if last is not cfv and last != cfv:
            prog["u_clip_from_view"].write(cfv)
            self._clip_from_view[glo] = cfv
        self._use_program(glo)
        self._buffers.issue(plan, prog, glo)

    @property
    def mesh_count(self) -> int:
        return len(self._buffers.bases)

    @property
    def gl_object_count(self) -> int:
        """Buffers and vertex arrays the painter holds for scene meshes."""
        return self._buffers.object_count + sum(1 + len(vaos) for _, vaos in
                                                self._plugin_meshes.values())

    def evict(self, keep_keys) -> int:
        """Forget every mesh whose key is not in ``keep_keys`` (e.g. those of the frame just
        drawn), freeing its GPU memory: an editor whose edits make new meshes keeps a bounded
        amount. Returns how many meshes were forgotten."""
        keep = {*keep_keys, _SCREEN_QUAD.key}  # the painter's own (fill)
        gone = [k for k in self._plugin_meshes if k not in keep]
        for k in gone:
            vbo, vaos = self._plugin_meshes.pop(k)
            for vao in vaos.values():
                vao.release()
            vbo.release()
        return self._buffers.evict(keep) + len(gone)

    def release(self) -> None:
        self._buffers.release()
        for vbo, vaos in self._plugin_meshes.values():
            for vao in vaos.values():
                vao.release()
            vbo.release()
        self._plugin_meshes.clear()
        for prog in self._lit.values():
            prog.release()
        self._lit.clear()
        if self._flat is not None:
            self._flat.release()
            self._flat = None
        self._clip_from_view.clear()
        self._positions = self._colours = self._colours_of = self._light_world = None
        self._lights_for = self._lights_of = self._lights_view = None
        self._view_inverse = (None, None)
        self._uploaded.clear()
        self._uniforms_of.clear()
        for t, _ in self._textures.values():
            t.release()
        self._textures.clear()
        self._plans.clear()
        self._free_of.clear()


#: the sides :meth:`ScenePainter.draw_batch` may be asked to draw (``faces``)
_FACES = ("all", "front", "back", "back_then_front")
_MIPMAPPED = {gl.NEAREST: gl.NEAREST_MIPMAP_NEAREST, gl.LINEAR: gl.LINEAR_MIPMAP_LINEAR}
_IDENTITY_BYTES = math3d.gl_bytes(np.eye(4))
