"""The scene painter's GPU buffers: every mesh's corners in one arena, the per-instance rows of
a draw, the corner indices and commands of its culled multi-draw, and one vertex array per
program over them (:class:`DrawBuffers`); and the :class:`Plan` of a draw (what it issues,
made once and kept by the painter while the frames repeat it)."""
from __future__ import annotations

import ctypes
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from . import cullkernel, gl
from .frame import Mesh

if TYPE_CHECKING:
    import moderngl

#: per-instance float32 layout: view_from_local (16, column-major), normal matrix (9,
#: column-major), rgba (4), three clip planes (12)
INSTANCE = (("i_view_from_local", 16), ("i_normal_view", 9), ("i_rgba", 4), ("i_clip0", 4),
            ("i_clip1", 4), ("i_clip2", 4))
INSTANCE_FLOATS = sum(n for _, n in INSTANCE)
_VERTEX_BYTES = 32  # position, normal and texture coordinates, float32
_MASK_BYTES = 16 << 20  # culled groups' multi-draws kept by mask: masks and draws, at most
_CORNERS = np.arange(3)
_ELEMENTS, _INDIRECT = gl.ELEMENT_ARRAY_BUFFER, gl.DRAW_INDIRECT_BUFFER
_TRIANGLES, _UINT = gl.TRIANGLES, gl.UNSIGNED_INT


class Plan(NamedTuple):
    """What one draw call of the painter issues: its instance rows (float32 bytes, ``rows`` of
    them), its whole-mesh instanced draws (the arguments of glDrawArraysInstancedBaseInstance:
    ``(TRIANGLES, base vertex, vertices, instances, base instance)``), its culled multi-draw
    ``(commands, their corner indices then the commands as bytes, the commands' offset in
    them)`` or None, and ``(mesh key, base vertex)`` of its meshes (valid while the arena
    holds them there: :meth:`DrawBuffers.holds`)."""

    rows: int
    table: bytes
    whole: tuple
    multi: tuple | None
    meshes: tuple

    @property
    def nbytes(self) -> int:
        return len(self.table) + (0 if self.multi is None else len(self.multi[1]))


class DrawBuffers:
    """Meshes are uploaded into the arena once per key (it grows by copying); the other buffers
    are rewritten per draw: on llvmpipe the vertices of a draw are processed when it is
    issued, so no draw waits for another."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._arena: moderngl.Buffer | None = None
        self._used = 0  # vertices in the arena
        self.bases: dict[str, int] = {}  # mesh key -> first vertex in the arena
        self._sizes: dict[str, int] = {}  # mesh key -> its vertices in the arena
        self._dead = 0  # vertices in the arena of forgotten meshes
        self._vaos: dict[int, moderngl.VertexArray] = {}  # program glo -> arena + instances
        self._vao_glos: dict[int, int] = {}  # program glo -> its vertex array's glo
        self._instances: moderngl.Buffer | None = None
        self._capacity = 0  # instances the buffer holds
        self._multi: moderngl.Buffer | None = None  # a multi-draw's indices and commands
        self._multi_size = 0  # its bytes
        self._write_rows = self._write_multi = None  # the two buffers' write
        self._masks: dict = {}  # a culled group's keep mask (by value) -> its multi-draw parts
        self._mask_bytes = 0  # what _masks holds
        self._draw_arrays = gl.raw(gl.glDrawArraysInstancedBaseInstance)
        self._multi_draw = gl.raw(gl.glMultiDrawElementsIndirect)
        self._bind, self._bind_vao = gl.raw(gl.glBindBuffer), gl.raw(gl.glBindVertexArray)

    def base(self, mesh: Mesh) -> int:
        """The first vertex of ``mesh`` in the arena, uploaded on first use."""
        base = self.bases.get(mesh.key)
        if base is None:
            data = np.empty((len(mesh.positions), 8), dtype=np.float32)  # no float64 copy
            data[:, :3], data[:, 3:6], data[:, 6:] = mesh.positions, mesh.normals, mesh.texcoords
            need = (self._used + len(data)) * _VERTEX_BYTES
            if self._arena is None or need > self._arena.size:
                old = self._arena.size if self._arena is not None else 0
                grown = self.ctx.buffer(reserve=max(need, 2 * old, 1 << 16))
                if self._arena is not None:
                    self.ctx.copy_buffer(grown, self._arena, self._used * _VERTEX_BYTES)
                    self._arena.release()
                self._arena = grown
                self._release_vaos()
            self._arena.write(data, offset=self._used * _VERTEX_BYTES)
            base = self.bases[mesh.key] = self._used
            self._sizes[mesh.key] = len(data)
            self._used += len(data)
        return base

    @staticmethod
    def grouping(meshes: list[Mesh]):
        """``(order, groups, keys)`` of a draw of one row per mesh of ``meshes``: the rows
        sorted so that each mesh's are contiguous (None: they are), ``(mesh, first row,
        rows)`` per mesh in the order the meshes first appear, and those meshes' keys."""
        if len(meshes) == 1:
            return None, ((meshes[0], 0, 1),), (meshes[0].key,)
        index: dict[str, int] = {}
        uniq: list[Mesh] = []
        ids = []  # per row, its mesh's place in uniq (few rows: Python lists)
        for mesh in meshes:
            i = index.get(mesh.key)
            if i is None:
                i = index[mesh.key] = len(uniq)
                uniq.append(mesh)
            ids.append(i)
        order = None
        if len(uniq) < len(meshes) and any(b < a for a, b in zip(ids, ids[1:])):
            order = np.argsort(ids, kind="stable")  # each mesh's items contiguous
        counts = [0] * len(uniq)
        for i in ids:
            counts[i] += 1
        groups, start = [], 0
        for mesh, count in zip(uniq, counts):
            groups.append((mesh, start, count))
            start += count
        return order, tuple(groups), tuple(index)

    def plan(self, grouping, table: np.ndarray, cull) -> Plan:
        """The :class:`Plan` of ``table`` (one row per mesh of the draw, in the draw's order;
        ``grouping``: :meth:`grouping` of its meshes, uploaded here): each mesh group drawn
        whole (one instanced draw), or, where ``cull`` (a :class:`~passes.triangles.Culling`,
        or None) finds it worth it, only its triangles that may change a pixel (one indirect
        multi-draw for all such groups)."""
        order, groups, keys = grouping
        if order is not None:
            table = table[order]
        known = self.bases
        bases = tuple([known.get(mesh.key) or self.base(mesh) for mesh, _, _ in groups])
        whole, commands, indices = [], [], []
        draws = at = 0  # commands, indices so far
        for (mesh, start, count), base in zip(groups, bases):
            keep = None if cull is None else cull.visible(mesh, order,
                                                          slice(start, start + count))
            if keep is None:
                whole.append((gl.TRIANGLES, base, 3 * mesh.triangle_count, count, start))
                continue
            n, cmd, idx = self._culled(keep, count, at, base, start)
            if n:
                draws += n
                at += len(idx) // 4
                commands.append(cmd)
                indices.append(idx)
        multi = None
        if draws:
            indices.extend(commands)
            multi = (draws, b"".join(indices), 4 * at)
        return Plan(len(table), table.tobytes(), tuple(whole), multi, tuple(zip(keys, bases)))

    def _culled(self, keep: np.ndarray, count: int, at: int, base: int, start: int):
        """``(n, commands, corner indices)`` of a mesh group's multi-draw from its ``keep``
        mask ((count, T), or (count, 2, T): back then front per item): its n commands (n, 5)
        uint32 and its indices after ``at`` others as bytes, its vertices at ``base``, its
        rows at ``start``. Kept by the mask's bytes: a camera that moves a little keeps most
        masks of the frame before; by the compiled kernel where there is one
        (:func:`cullkernel.draws`: faster than the mask's key)."""
        fn = cullkernel.draws()
        if fn is not None:
            return cullkernel.drawn(fn, keep, count, at, base, start)
        key = (keep.shape, keep.tobytes(), at, base, start)
        hit = self._masks.get(key)
        if hit is not None:
            return hit
        sides = keep.shape[1] if keep.ndim == 3 else 1
        k, t = np.nonzero(keep.reshape(count * sides, -1))  # k = item * sides + side
        per_draw = np.bincount(k, minlength=count * sides)  # triangles
        first = at + 3 * (np.cumsum(per_draw) - per_draw)
        live = np.flatnonzero(per_draw)
        cmd = np.zeros((len(live), 5), dtype=np.uint32)
        cmd[:, 0] = 3 * per_draw[live]
        cmd[:, 1] = 1
        cmd[:, 2] = first[live]
        cmd[:, 3] = base
        cmd[:, 4] = start + live // sides
        idx = (3 * t[:, None] + _CORNERS).astype(np.uint32).tobytes()
        size = len(key[1]) + cmd.nbytes + len(idx)
        if self._mask_bytes + size > _MASK_BYTES:
            self._masks.clear()
            self._mask_bytes = 0
        self._mask_bytes += size
        hit = self._masks[key] = (len(cmd), cmd.tobytes(), idx)
        return hit

    def holds(self, plan: Plan) -> bool:
        """Are ``plan``'s meshes still in the arena where it found them?"""
        bases = self.bases
        for key, base in plan.meshes:
            if bases.get(key) != base:
                return False
        return True

    def evict(self, keep: set[str]) -> int:
        """Forget the meshes whose key is not in ``keep``; once forgotten meshes hold half the
        arena, copy the others into a new arena of their size (so memory stays bounded by
        what recent frames use). Returns how many were forgotten."""
        gone = [k for k in self.bases if k not in keep]
        for k in gone:
            del self.bases[k]
            self._dead += self._sizes.pop(k)
        if self._arena is not None and 2 * self._dead > self._used:
            live = sum(self._sizes.values())
            arena = self.ctx.buffer(reserve=max(live * _VERTEX_BYTES, 1 << 16))
            at = 0
            for k, base in self.bases.items():
                n = self._sizes[k]
                self.ctx.copy_buffer(arena, self._arena, n * _VERTEX_BYTES,
                                     read_offset=base * _VERTEX_BYTES,
                                     write_offset=at * _VERTEX_BYTES)
                self.bases[k] = at
                at += n
            self._arena.release()
            self._arena, self._used, self._dead = arena, at, 0
            self._release_vaos()
        return len(gone)

    @property
    def object_count(self) -> int:
        """GL buffers and vertex arrays held."""
        return len(self._vaos) + sum(b is not None for b in (
            self._arena, self._instances, self._multi))

    def issue(self, plan: Plan, prog, glo: int) -> None:
        """Upload ``plan``'s instance rows and issue its draws in the vertex array of ``prog``
        (its glo ``glo``; the program in use) over the arena and the instance buffer, through
        the C functions with no argument types (:func:`gl.raw`: the arguments are ints, bar
        the commands' offset). Its multi-draw is one glMultiDrawElementsIndirect of the (n, 5)
        uint32 commands (count, instances, first index, base vertex, base instance) over the
        uint32 corner indices before them, both in one buffer bound as the element and the
        indirect buffer (the element binding is the vertex array's: set again by each
        multi-draw)."""
        if plan.rows > self._capacity:
            self._grow(plan.rows)
        self._write_rows(plan.table, 0)
        vao = self._vao_glos.get(glo)
        if vao is None:
            vao = self._vao(prog)
        bind_vao = self._bind_vao
        bind_vao(vao)
        draw = self._draw_arrays
        for a in plan.whole:
            draw(*a)
        multi = plan.multi
        if multi is not None:
            n, data, offset = multi
            if len(data) > self._multi_size:
                self._grow_multi(len(data))
            self._write_multi(data, 0)
            bind, buf = self._bind, self._multi.glo
            bind(_ELEMENTS, buf)
            bind(_INDIRECT, buf)
            self._multi_draw(_TRIANGLES, _UINT, ctypes.c_void_p(offset), n, 0)
            bind(_INDIRECT, 0)
        bind_vao(0)

    def _grow(self, rows: int) -> None:
        """An instance buffer for at least ``rows`` rows (the vertex arrays over the old one
        go)."""
        self._release_vaos()
        if self._instances is not None:
            self._instances.release()
        self._capacity = max(64, 1 << (rows - 1).bit_length())
        self._instances = self.ctx.buffer(reserve=self._capacity * INSTANCE_FLOATS * 4,
                                          dynamic=True)
        self._write_rows = self._instances.mglo.write  # (moderngl's Buffer.write calls it)

    def _grow_multi(self, nbytes: int) -> None:
        if self._multi is not None:
            self._multi.release()
        self._multi_size = max(1 << 12, 1 << (nbytes - 1).bit_length())
        self._multi = self.ctx.buffer(reserve=self._multi_size, dynamic=True)
        self._write_multi = self._multi.mglo.write

    def _vao(self, prog) -> int:
        """The glo of ``prog``'s vertex array over the arena and the instance buffer, made on
        first use (after :meth:`_grow` and :meth:`base`: they may replace the buffers)."""
        def layout(attrs):  # attributes a stage does not use are optimised away: skip them
            fmt, names = [], []
            for name, n in attrs:
                if name in prog:
                    fmt.append(f"{n}f")
                    names.append(name)
                else:
                    fmt.append(f"{4 * n}x")
            return " ".join(fmt), names

        vfmt, vnames = layout((("in_position", 3), ("in_normal", 3), ("in_uv", 2)))
        ifmt, inames = layout(INSTANCE)
        vao = self._vaos[prog.glo] = self.ctx.vertex_array(
            prog, [(self._arena, vfmt, *vnames), (self._instances, ifmt + "/i", *inames)])
        glo = self._vao_glos[prog.glo] = vao.glo
        return glo

    def _release_vaos(self) -> None:
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        self._vao_glos.clear()

    def release(self) -> None:
        self._release_vaos()
        for buf in (self._arena, self._instances, self._multi):
            if buf is not None:
                buf.release()
        self._arena = self._instances = self._multi = None
        self.bases.clear()
        self._sizes.clear()
        self._masks.clear()
        self._used = self._capacity = self._dead = self._mask_bytes = self._multi_size = 0
        self._write_rows = self._write_multi = None
