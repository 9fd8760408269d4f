"""Plain data for one frame: camera, lights, draw items and pass settings.

The editor turns a project into a :class:`Frame`; the GL chain and the CPU reference both
render a Frame, so they see exactly the same geometry. Nothing here touches GL or the GUI.
All arrays are float64, world space unless the name says otherwise; lengths in scene units.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from . import math3d, texcoords
from .builtin_settings import ChainSettings
from .cached import cached

#: Lights a frame may have (the lit program's arrays hold this many).
MAX_LIGHTS = 16
#: ``Frame.light_model``: "seed" (SPEC §1–§5, linear PNG) or "physical" (inverse-square
#: point lights, shadows that remove the light they block, sRGB output; docs/shadows.md)
LIGHT_MODELS = ("seed", "physical")


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle soup in local coordinates.

    ``positions`` and ``normals`` are ``(3T, 3)`` float64, one row per triangle corner, corners
    counter-clockwise seen from the front; normals are unit length. ``key`` identifies the
    content (two meshes with the same key are identical) so GPU buffers can be shared and cached.
    """

    key: str
    positions: np.ndarray
    normals: np.ndarray
    #: ``(3T, 2)`` texture coordinates per corner, or None: :func:`passes.texcoords.default_uvs`
    uvs: np.ndarray | None = None

    @cached
    def triangle_count(self) -> int:
        return len(self.positions) // 3

    @cached
    def texcoords(self) -> np.ndarray:
        """``(3T, 2)`` float64 UVs: the mesh's own, else the documented default mapping."""
        if self.uvs is not None:
            return self.uvs
        return texcoords.default_uvs(self.positions)


@dataclass(frozen=True, eq=False)
class Texture:
    """A material's base-colour texture: ``rgba`` ``(H, W, 4)`` uint8, rows from the image's
    top (UV (0, 0) is its top-left corner), colour sRGB-encoded, alpha linear. ``wrap``
    ``"repeat"`` or ``"clamp"``, ``filter`` ``"linear"`` or ``"nearest"``; texel (i, j)'s
    centre is at UV ((i + 0.5) / W, (j + 0.5) / H). ``key`` identifies the content."""

    key: str
    rgba: np.ndarray
    wrap: str = "repeat"
    filter: str = "linear"

    @cached
    def has_alpha(self) -> bool:
        """Is any texel's alpha below 1?"""
        return bool((self.rgba[..., 3] < 255).any())

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) in texels."""
        return self.rgba.shape[1], self.rgba.shape[0]


@dataclass(frozen=True)
class Plane:
    """The plane n·x + d = 0 (world space, n unit); the front side has n·x + d > 0."""

    normal: np.ndarray
    d: float

    @property
    def point(self) -> np.ndarray:
        """The plane's point nearest the origin."""
        return -self.d * self.normal

    def distance(self, x) -> np.ndarray:
        """Signed distance(s) of point(s) ``x`` (..., 3) to the plane."""
        return np.asarray(x, dtype=np.float64) @ self.normal + self.d

    @cached
    def vec4(self) -> np.ndarray:
        """``(n, d)`` as one read-only (4,) array (made once per plane)."""
        v = np.array([*np.asarray(self.normal, dtype=np.float64).tolist(), float(self.d)])
        v.flags.writeable = False
        return v


@dataclass(eq=False)
class DrawItem:
    """One object of the scene, ready to draw.

    ``alpha`` < 1 makes an ordinary object transparent; on a mirror it is the weight of the
    mirror's shaded color over its reflection. ``plane`` is set for mirrors and receivers.
    """

    name: str
    mesh: Mesh
    world_from_local: np.ndarray
    color: np.ndarray
    alpha: float = 1.0
    mirror: bool = False
    receiver: bool = False
    casts_shadow: bool = True
    plane: Plane | None = None
    #: the base-colour texture (colour and alpha multiply ``color`` and ``alpha``), or None
    texture: Texture | None = None

    @cached
    def see_through(self) -> bool:
        """alpha < 1, or a texture with a texel of alpha < 1."""
        return self.alpha < 1.0 or (self.texture is not None and self.texture.has_alpha)

    @cached
    def transparent(self) -> bool:
        """Drawn by the transparent pass: not a mirror, :attr:`see_through` (worked out once,
        like :attr:`key`: the passes ask per view and frame)."""
        return not self.mirror and self.see_through

    @cached
    def key(self) -> tuple:
        """Everything the item is, by value (name, mesh key, matrix, colour, flags, plane,
        texture):
        equal for equal items of other frames (for :class:`passes.memo.Memo` keys). Like the
        other cached properties it assumes the item is not changed after it is made."""
        plane = self.plane
        return (self.name, self.mesh.key, self.world_from_local.tobytes(),
                np.asarray(self.color, dtype=np.float64).tobytes(), float(self.alpha),
                self.mirror, self.receiver, self.casts_shadow,
                None if plane is None else plane.vec4.tobytes(),
                None if self.texture is None else (self.texture.key, self.texture.wrap,
                                                   self.texture.filter))

    @cached
    def world_positions(self) -> np.ndarray:
        """``(3T, 3)`` corner positions in world space."""
        p = self.mesh.positions
        m = self.world_from_local
        return p @ m[:3, :3].T + m[:3, 3]

    @cached
    def world_points(self) -> tuple:
        """The distinct points of :attr:`world_positions` as ``(x, y, z)`` tuples of Python
        floats, in order (for the screen rectangle of an item of few corners, a mirror's:
        its triangles share corners)."""
        return tuple(dict.fromkeys(map(tuple, self.world_positions.tolist())))

    @cached
    def world_normals(self) -> np.ndarray:
        """``(3T, 3)`` unit corner normals in world space (inverse transpose, renormalised)."""
        n = self.mesh.normals @ math3d.normal_matrix(self.world_from_local).T
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    @cached
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World axis-aligned bounding box ``(lo, hi)``."""
        p = self.world_positions
        return p.min(axis=0), p.max(axis=0)

    @cached
    def box_corners(self) -> np.ndarray:
        """``(8, 4)`` homogeneous corners of :attr:`bounds` (:func:`box_corners`' order)."""
        lo, hi = self.bounds
        return np.concatenate([np.where(_BOX, hi, lo), np.ones((8, 1))], axis=1)

    @cached
    def box_centre(self) -> tuple:
        """The centre of :attr:`bounds` as ``(x, y, z)`` Python floats (inside the box)."""
        lo, hi = self.bounds
        return tuple(((lo + hi) / 2).tolist())

    @cached
    def box_corner_points(self) -> tuple:
        """The 8 corners of :attr:`bounds` as ``(x, y, z)`` tuples of Python floats (the
        screen rectangles of few points take them so; tuples: a read-only frame shares
        them)."""
        return tuple(map(tuple, self.box_corners[:, :3].tolist()))


_BOX = np.array([[(i >> 2) & 1, (i >> 1) & 1, i & 1] for i in range(8)], dtype=bool)


def box_corners(items: list[DrawItem]) -> np.ndarray:
    """``(M, 8, 4)`` homogeneous corners of the items' world bounding boxes (each item's kept
    with it: items do not change once made)."""
    if len(items) == 1:
        return items[0].box_corners[None]
    return np.stack([it.box_corners for it in items]).reshape(-1, 8, 4)


@dataclass(frozen=True)
class Light:
    """``position`` homogeneous (4,): w = 1 a point light at xyz; w = 0 directional, xyz
    pointing from the scene towards the light. ``color`` linear RGB.

    An area light (SPEC "Soft shadows") casts from ``samples`` sample lights: a point light
    of ``radius`` (scene units) > 0, or a directional light of angular radius ``angle_rad``
    > 0. Shading (SPEC §1) always uses the centre / direction."""

    position: np.ndarray
    color: np.ndarray = field(default_factory=lambda: np.ones(3))
    intensity: float = 1.0
    name: str = ""
    radius: float = 0.0
    angle_rad: float = 0.0
    samples: int = 16

    @cached
    def key(self) -> tuple:
        """The light by value (for :class:`passes.memo.Memo` keys)."""
        return (np.asarray(self.position, dtype=np.float64).tobytes(),
                np.asarray(self.color, dtype=np.float64).tobytes(), float(self.intensity),
                self.name, float(self.radius), float(self.angle_rad), int(self.samples))

    @property
    def area(self) -> bool:
        """Does it cast soft shadows (a radius or an angle > 0)?"""
        return self.radius > 0.0 or self.angle_rad > 0.0

    @property
    def directional(self) -> bool:
        return self.position[3] == 0.0


@dataclass(frozen=True)
class Camera:
    """A perspective camera; ``fov_y_rad`` vertical, ``size_px`` = (width, height)."""

    eye: np.ndarray
    target: np.ndarray
    up: np.ndarray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))
    fov_y_rad: float = math.radians(45.0)
    near: float = 0.1
    far: float = 100.0
    size_px: tuple[int, int] = (1280, 720)

    @property
    def view_from_world(self) -> np.ndarray:
        return math3d.look_at(self.eye, self.target, self.up)

    @property
    def clip_from_view(self) -> np.ndarray:
        """The projection (read-only, kept per field of view, aspect, near and far: a moving
        camera's frames share it)."""
        w, h = self.size_px
        key = (float(self.fov_y_rad), w / h, float(self.near), float(self.far))
        m = _PROJECTIONS.get(key)
        if m is None:
            m = math3d.perspective(*key)
            m.flags.writeable = False
            if len(_PROJECTIONS) >= 64:
                _PROJECTIONS.clear()
            _PROJECTIONS[key] = m
        return m

    @property
    def clip_from_world(self) -> np.ndarray:
        return self.clip_from_view @ self.view_from_world


#: (fov_y_rad, aspect, near, far) -> Camera.clip_from_view
_PROJECTIONS: dict[tuple, np.ndarray] = {}
#: the items' keys -> their scene size (:attr:`Frame.scene_size`), for the frames of any camera
_SCENE_SIZES: dict[tuple, float] = {}


@dataclass(eq=False)
class Frame:
    """Everything one frame needs. ``items`` in file order."""

    camera: Camera
    items: list[DrawItem]
    lights: list[Light] = field(default_factory=list)
    background: np.ndarray = field(default_factory=lambda: np.zeros(3))
    ambient: float = 0.2
    passes: ChainSettings = field(default_factory=ChainSettings)
    light_model: str = "seed"

    @property
    def physical(self) -> bool:
        """Is the frame lit by the physical model (``light_model`` "physical")?"""
        return self.light_model == "physical"

    @cached
    def items_key(self) -> tuple:
        """Every item by value (their :attr:`DrawItem.key`, in order), worked out once per
        frame (like :attr:`scene_size`, it assumes the items are not changed once the frame
        is made)."""
        return tuple(it.key for it in self.items)

    @cached
    def scene_size(self) -> float:
        """Diagonal of the world bounding box of all items (1.0 for an empty scene)."""
        if not self.items:
            return 1.0
        key = self.items_key  # kept by value: a moving camera's frames
        size = _SCENE_SIZES.get(key)
        if size is None:
            lo = np.min([it.bounds[0] for it in self.items], axis=0)
            hi = np.max([it.bounds[1] for it in self.items], axis=0)
            size = float(np.linalg.norm(hi - lo)) or 1.0
            if len(_SCENE_SIZES) >= 16:
                _SCENE_SIZES.clear()
            _SCENE_SIZES[key] = size
        return size

    def with_camera(self, camera: Camera) -> "Frame":
        """``dataclasses.replace(self, camera=camera)`` keeping what the frame worked out of
        its items (:attr:`items_key`, :attr:`scene_size`: no property of a frame depends on
        its camera), the items, lights and settings shared (a moving camera's frames)."""
        frame = object.__new__(type(self))
        frame.__dict__.update(self.__dict__)
        frame.__dict__["camera"] = camera
        return frame

    def with_size(self, size_px: tuple[int, int]) -> "Frame":
        """The same frame rendered at another size (the camera keeps its field of view)."""
        return self.with_camera(replace(self.camera, size_px=tuple(size_px)))
