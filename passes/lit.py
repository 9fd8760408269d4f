"""The scene painter: the shared program (``lit.glsl``) and the GPU mesh cache.

Every pass that draws scene geometry goes through :meth:`ScenePainter.draw`, so all of them
compute the very same vertex positions (stencil marks and redraws line up exactly). Matrices
are composed in float64 relative to the camera and uploaded as float32 (:func:`math3d.gl_bytes`).
Meshes are uploaded once per content key and kept until :meth:`evict` (which the editor
calls after each frame) or :meth:`release`.

Flat draws (stencil marks, shadows, fills) use a second program compiled from the same source
with ``FLAT_ONLY`` defined in the fragment stage only: the vertex stage is the very same code,
and ``invariant gl_Position`` makes both programs produce the same positions and depths. On
llvmpipe the lit fragment code costs about 10x a flat one per pixel even when a uniform branch
skips it (docs/numerics.md, "Where the time goes").
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from . import gl, math3d
from .base import View
from .frame import MAX_LIGHTS, DrawItem, Frame, Mesh

if TYPE_CHECKING:
    import moderngl

NO_CLIP = np.array([0.0, 0.0, 0.0, 1.0])
LIT_SOURCE = (Path(__file__).with_name("lit.glsl")).read_text()


def load_program(ctx: moderngl.Context, source: str, *, defines: tuple[str, ...] = (),
                 fragment_defines: tuple[str, ...] = ()) -> moderngl.Program:
    """A program from one ``.glsl`` file holding both stages behind VERTEX_SHADER /
    FRAGMENT_SHADER defines (cf. moderngl-window's single-file programs); ``defines`` are
    defined in both stages, ``fragment_defines`` in the fragment stage only."""
    head, _, body = source.partition("\n") if source.startswith("#version") else ("", "", source)
    version = head or "#version 330 core"
    both = "".join(f"#define {d}\n" for d in defines)
    extra = "".join(f"#define {d}\n" for d in fragment_defines)
    return ctx.program(vertex_shader=f"{version}\n#define VERTEX_SHADER\n{both}{body}",
                       fragment_shader=f"{version}\n#define FRAGMENT_SHADER\n{both}{extra}{body}")


_NO_CLIP_BYTES = np.tile(NO_CLIP, (3, 1)).astype(np.float32).tobytes()


class ScenePainter:
    """Draws DrawItems with SPEC shading (§1) or a flat colour, through a :class:`View`.

    The lit program is compiled once per light count (``LIGHT_COUNT`` defined in its fragment
    stage) when :meth:`set_lights` first meets that count; ``program`` is the one in use.
    ``source`` replaces ``lit.glsl`` for a pass that needs a variant of it (it must keep every
    uniform and input of ``lit.glsl``, e.g. by wrapping its ``main``: see ``LIT_SOURCE``), and
    ``on_compile(program)`` sets up each lit program it compiles (e.g. sampler units).
    """

    _LIT_UNIFORMS = ("u_view_from_local", "u_clip_from_view", "u_normal_view", "u_clip_local",
                     "u_color", "u_alpha", "u_ambient", "u_light_pos", "u_light_rgb", "u_items")
    #: texture unit of the batched programs' per-item table
    ITEMS_UNIT = 5
    #: batches (vertex buffers of several meshes) kept; the oldest is freed past this
    MAX_BATCHES = 8
    #: larger meshes are not batched
    BATCH_MAX_TRIANGLES = 4096

    def __init__(self, ctx: moderngl.Context, source: str | None = None, *,
                 on_compile: Callable[[moderngl.Program], None] | None = None) -> None:
        self.ctx = ctx
        self._source = LIT_SOURCE if source is None else source
        self._on_compile = on_compile
        # (light count, batched) -> (program, its uniforms)
        self._lit: dict[tuple[int, bool], tuple[moderngl.Program, dict]] = {}
        self.program, self._u = self._lit_program(0)
        self._light_count = 0
        # mesh keys of the items -> (vertex buffer, {program glo: vertex array})
        self._batches: dict[tuple[str, ...], tuple[moderngl.Buffer, dict]] = {}
        self._items_table: moderngl.Texture | None = None
        self._flat: moderngl.Program | None = None  # compiled on the first flat draw
        self._uf: dict = {}
        # mesh key -> (vbo, {program glo: vertex array})
        self._meshes: dict[str, tuple[moderngl.Buffer, dict]] = {}
        quad = np.array([[-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, -1, 1], [1, 1, 1], [-1, 1, 1]],
                        dtype=np.float64)
        self._screen = Mesh("planefx:screen-quad", quad, np.tile([0.0, 0.0, 1.0], (6, 1)))

    def _lit_program(self, count: int, batched: bool = False) -> tuple[moderngl.Program, dict]:
        hit = self._lit.get((count, batched))
        if hit is None:
            prog = load_program(self.ctx, self._source, defines=("BATCHED",) if batched else (),
                                fragment_defines=(f"LIGHT_COUNT {count}",))
            if self._on_compile is not None:
                self._on_compile(prog)
            u = {n: prog[n] for n in self._LIT_UNIFORMS if n in prog}
            if batched:
                u["u_items"].value = self.ITEMS_UNIT
            hit = self._lit[(count, batched)] = (prog, u)
        return hit

    def vao(self, mesh: Mesh, *, flat: bool = False,
            program: moderngl.Program | None = None) -> moderngl.VertexArray:
        """The vertex array of ``mesh`` for ``program`` (default: the current lit program, or
        the flat one), its vertices uploaded once per mesh key as float32: ``in_position``
        and, when the program declares it, ``in_normal``. Plugins draw scene meshes with
        their own programs through this."""
        hit = self._meshes.get(mesh.key)
        if hit is None:
            data = np.hstack([mesh.positions, mesh.normals]).astype(np.float32)
            hit = self._meshes[mesh.key] = (self.ctx.buffer(data.tobytes()), {})
        vbo, vaos = hit
        prog = program or (self._flat_program() if flat else self.program)
        vao = vaos.get(prog.glo)
        if vao is None:
            layout = (("3f 3f", "in_position", "in_normal") if "in_normal" in prog
                      else ("3f 12x", "in_position"))  # a stage may drop the normal
            vao = vaos[prog.glo] = self.ctx.vertex_array(prog, [(vbo, *layout)])
        return vao

    def _flat_program(self) -> moderngl.Program:
        if self._flat is None:
            self._flat = load_program(self.ctx, self._source, fragment_defines=("FLAT_ONLY",))
            self._uf = {n: self._flat[n] for n in ("u_view_from_local", "u_clip_from_view",
                                                   "u_clip_local", "u_flat")}
        return self._flat

    @property
    def mesh_count(self) -> int:
        return len(self._meshes)

    @property
    def gl_object_count(self) -> int:
        """Buffers and vertex arrays the painter holds for scene meshes and batches."""
        return sum(1 + len(hit[-1]) for hit in (*self._meshes.values(),
                                                 *self._batches.values()))

    def evict(self, keep_keys) -> int:
        """Free the GPU buffers of every mesh whose key is not in ``keep_keys`` (e.g. those of
        the frame just drawn), and the batches holding one: an editor whose edits make new
        meshes keeps a bounded number. Returns how many meshes were freed."""
        keep = set(keep_keys) | {self._screen.key}
        gone = [k for k in self._meshes if k not in keep]
        for k in gone:
            self._release_batch(self._meshes.pop(k))
        for k in [k for k in self._batches if not keep.issuperset(k)]:
            self._release_batch(self._batches.pop(k))
        return len(gone)

    def set_lights(self, frame: Frame, view: View) -> None:
        """Select the lit program for the frame's light count and upload ambient and the
        lights, moved into ``view``'s space (float64 → float32)."""
        if len(frame.lights) > MAX_LIGHTS:
            raise ValueError(f"at most {MAX_LIGHTS} lights are supported, got {len(frame.lights)}")
        count = len(frame.lights)
        self._light_count = count
        self.program, self._u = self._lit_program(count)
        pos = rgb = None
        if count:
            pos = np.zeros((MAX_LIGHTS, 4))
            rgb = np.zeros((MAX_LIGHTS, 3))
            for i, light in enumerate(frame.lights):
                pos[i] = view.view_from_world @ light.position
                rgb[i] = np.asarray(light.color) * light.intensity
        for batched in (False, True):
            u = self._lit_program(count, batched)[1]
            if count:  # the compiler may size the arrays down to the light count (none: no arrays)
                n = u["u_light_pos"].array_length
                u["u_light_pos"].write(pos[:n].astype(np.float32).tobytes())
                u["u_light_rgb"].write(rgb[:n].astype(np.float32).tobytes())
            u["u_ambient"].value = float(frame.ambient)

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
        m = item.world_from_local if world_from_local is None else world_from_local
        view_from_local = view.view_from_world @ m
        if flat is None:
            u = self._u
        else:
            self._flat_program()
            u = self._uf
        u["u_view_from_local"].write(math3d.gl_bytes(view_from_local))
        u["u_clip_from_view"].write(math3d.gl_bytes(view.clip_from_view))
        if flat is None:
            if "u_normal_view" in u:  # optimised away when there are no lights
                nm = np.linalg.inv(view_from_local[:3, :3]).T
                u["u_normal_view"].write(math3d.gl_bytes(nm))
            u["u_color"].value = tuple(float(c) for c in item.color)
            u["u_alpha"].value = float(item.alpha if alpha is None else alpha)
        else:
            u["u_flat"].value = tuple(float(c) for c in flat)
        planes = [view.clip_plane.vec4 @ m] if view.clip_plane is not None else []
        planes += list(clip_planes_local)
        if len(planes) > 3:
            raise ValueError("at most 3 clip planes per draw")
        if planes:
            clip = np.tile(NO_CLIP, (3, 1))
            clip[:len(planes)] = planes
            u["u_clip_local"].write(clip.astype(np.float32).tobytes())
        else:
            u["u_clip_local"].write(_NO_CLIP_BYTES)
        self.vao(item.mesh, flat=flat is not None).render(gl.TRIANGLES)

    def draw_batch(self, items: list[DrawItem], view: View) -> None:
        """Draw ``items`` with SPEC shading in one draw call, exactly as :meth:`draw` would one
        by one (call :meth:`set_lights` first). Their vertices are concatenated once per list
        of meshes; per draw only a table of their matrices, colours and clip planes (9 RGBA32F
        texels an item) is uploaded, so a scene of many objects costs one draw, not one each.
        Items of more than :data:`BATCH_MAX_TRIANGLES` are drawn on their own (a batch copies
        its vertices, and one draw per large mesh costs nothing extra)."""
        small = [it for it in items if it.mesh.triangle_count <= self.BATCH_MAX_TRIANGLES]
        for it in items:
            if len(small) < 2 or it.mesh.triangle_count > self.BATCH_MAX_TRIANGLES:
                self.draw(it, view)
        if len(small) < 2:
            return
        items = small
        prog, u = self._lit_program(self._light_count, batched=True)
        m = np.stack([it.world_from_local for it in items])
        view_from_local = view.view_from_world @ m
        table = np.zeros((len(items), 9, 4))
        table[:, 0:4] = view_from_local.transpose(0, 2, 1)  # texel j = column j
        table[:, 4:7, :3] = np.linalg.inv(view_from_local[:, :3, :3])  # columns of inv.T
        table[:, 7, :3] = [it.color for it in items]
        table[:, 7, 3] = [it.alpha for it in items]
        table[:, 8] = (np.einsum("j,nji->ni", view.clip_plane.vec4, m)
                       if view.clip_plane is not None else NO_CLIP)
        tex = self._items_table
        if tex is None or tex.height < len(items):
            if tex is not None:
                tex.release()
            tex = self._items_table = self.ctx.texture(
                (9, max(64, 1 << (len(items) - 1).bit_length())), 4, dtype="f4")
        tex.write(table.astype(np.float32).tobytes(), viewport=(0, 0, 9, len(items)))
        tex.use(location=self.ITEMS_UNIT)
        u["u_clip_from_view"].write(math3d.gl_bytes(view.clip_from_view))
        self._batch_vao(items, prog).render(gl.TRIANGLES)

    def _batch_vao(self, items: list[DrawItem], prog: moderngl.Program) -> moderngl.VertexArray:
        key = tuple(it.mesh.key for it in items)
        hit = self._batches.pop(key, None)  # re-inserted last: the dict is in LRU order
        if hit is None:
            data = np.concatenate([
                np.hstack([it.mesh.positions, it.mesh.normals,
                           np.full((len(it.mesh.positions), 1), k)])
                for k, it in enumerate(items)]).astype(np.float32)
            hit = (self.ctx.buffer(data.tobytes()), {})
            while len(self._batches) >= self.MAX_BATCHES:
                self._release_batch(self._batches.pop(next(iter(self._batches))))
        self._batches[key] = hit
        vbo, vaos = hit
        vao = vaos.get(prog.glo)
        if vao is None:
            layout = (("3f 3f 1f", "in_position", "in_normal", "in_item") if "in_normal" in prog
                      else ("3f 12x 1f", "in_position", "in_item"))  # no lights: no normals
            vao = vaos[prog.glo] = self.ctx.vertex_array(prog, [(vbo, *layout)])
        return vao

    @staticmethod
    def _release_batch(batch) -> None:
        """Free a ``(buffer, ..., {program: vertex array})`` entry (a batch or a mesh)."""
        vbo, vaos = batch[0], batch[-1]
        for vao in vaos.values():
            vao.release()
        vbo.release()

    def fill(self, rgba, *, depth: float = 1.0) -> None:
        """Cover the whole viewport (within the current state's stencil and scissor) with a flat
        colour at window depth ``depth`` (0 near .. 1 far)."""
        ndc_z = 2.0 * depth - 1.0
        quad = np.eye(4)
        quad[2, 2] = 0.0
        quad[2, 3] = ndc_z
        self._flat_program()
        self._uf["u_view_from_local"].write(math3d.gl_bytes(quad))
        self._uf["u_clip_from_view"].write(math3d.gl_bytes(np.eye(4)))
        self._uf["u_flat"].value = tuple(float(c) for c in rgba)
        self._uf["u_clip_local"].write(_NO_CLIP_BYTES)
        self.vao(self._screen, flat=True).render(gl.TRIANGLES)

    def release(self) -> None:
        for vbo, vaos in self._meshes.values():
            for vao in vaos.values():
                vao.release()
            vbo.release()
        self._meshes.clear()
        for batch in self._batches.values():
            self._release_batch(batch)
        self._batches.clear()
        if self._items_table is not None:
            self._items_table.release()
            self._items_table = None
        for prog, _ in self._lit.values():
            prog.release()
        self._lit.clear()
        if self._flat is not None:
            self._flat.release()
            self._flat = None
