"""The pass interface, the view a pass draws through, and the context the chain hands it.

Stencil bits are shared by convention (docs/architecture.md, "Stencil bits"):
:data:`STENCIL_SHADOW_BITS` belong to the shadow pass, :data:`STENCIL_PLUGIN_BITS` to plugins,
:data:`STENCIL_LEVEL_BITS` to the reflection pass: the mirror level of each pixel, level k
stored as ``STENCIL_LEVELS[k]`` (a Gray code: one bit changes from a level to the next).
A pass leaves its own bits at 0 when it ends.
"""
from __future__ import annotations

import sys
import weakref
from dataclasses import MISSING, dataclass, field, fields, replace
from typing import TYPE_CHECKING, Callable, ClassVar

import numpy as np

from . import math3d, screen
from .screen import bounding_rect, intersect_rects
from .cached import cached
from .frame import DrawItem, Frame, Plane
from .glstate import BASELINE, GLState, Stencil
from .settings import PassSettings, settings_class

if TYPE_CHECKING:
    import moderngl

    from .lit import ScenePainter
    from .postread import FrameTexture
    from .target import FrameTarget

STENCIL_SHADOW_BITS = 0x07
STENCIL_PLUGIN_BITS = 0x30
STENCIL_LEVEL_BITS = 0xC8
#: the level field's value at mirror level 0 (the real view) … 4 (seen through four mirrors)
STENCIL_LEVELS = (0x00, 0x80, 0xC0, 0x40, 0x48)
STENCIL_MIRROR_BIT = STENCIL_LEVELS[1]  # level 1: today's one-bounce mark

#: (weak reference to the frame, its camera, the camera's view) of the last
#: :meth:`View.of_frame`: the chain asks twice per frame (a weak dictionary's entry and its
#: removal cost more than the view); weak, so a released renderer's last frame goes
_MAIN_VIEW: tuple = (lambda: None, None, None)
#: (state, what of a view confines it) -> confined state, for the views of every frame (a
#: moving camera makes new views each frame; their confined states are the same); cleared
#: when it reaches _CONFINED_LIMIT
_CONFINED: dict = {}
_CONFINED_LIMIT = 4096
#: id(projection) -> (that read-only array, {cache name: value}): what a View works out of its
#: ``clip_from_view`` alone, for the views of every frame (a moving camera's share one
#: projection object, :attr:`passes.frame.Camera.clip_from_view`); cleared at 64 entries
_OF_PROJECTION: dict = {}


@dataclass(frozen=True)
class View:
    """What a draw sees the scene through.

    ``view_from_world`` may contain a reflection (``mirrored``: det < 0, so the chain flips the
    front face); lights and the world stay where they are. ``eye`` is the (virtual) eye in world
    space, for sorting. ``clip_plane`` keeps only its front side. ``stencil_require`` = (ref,
    mask) confines every draw to the pixels whose stencil & mask == ref. ``scissor`` is
    (x, y, w, h) in pixels from the bottom left. ``exclude`` names items not to draw.
    ``mirrors`` names the mirrors the view is seen through, the real view's first (its
    ``level``: how many reflections it holds; the main view's is 0).
    """

    view_from_world: np.ndarray
    clip_from_view: np.ndarray
    eye: np.ndarray
    #: (width, height) of the target in pixels: the viewport every pass draws into (a
    #: full-screen pass's ``gl_FragCoord.xy`` runs over it)
    size_px: tuple[int, int]
    mirrored: bool = False
    clip_plane: Plane | None = None
    stencil_require: tuple[int, int] = (0, 0)
    scissor: tuple[int, int, int, int] | None = None
    exclude: frozenset[str] = frozenset()
    mirrors: tuple[str, ...] = ()

    @property
    def level(self) -> int:
        return len(self.mirrors)

    def derived(self, **changes) -> "View":
        """``dataclasses.replace(self, **changes)`` without ``__init__``'s work per field (a
        View checks nothing when made; a reflection makes several per view and frame), sharing
        the caches of ``self`` that depend on none of the fields changed (:data:`_CACHES`)."""
        names = type(self).__dataclass_fields__
        if not changes.keys() <= names.keys():
            raise TypeError(f"View has no field {sorted(changes.keys() - names.keys())}")
        view = object.__new__(type(self))
        fields, own = view.__dict__, self.__dict__
        for name in names:
            fields[name] = own[name]
        fields.update(changes)
        for name, depends in _CACHES.items():
            if name in own and depends.isdisjoint(changes):
                fields[name] = own[name]
        key = own.get("draw_key")
        if key is not None and changes.keys() == {"scissor"}:  # (a mirror's rectangle)
            fields["draw_key"] = (*key[:4], fields["scissor"], key[5])
        return view

    @classmethod
    def of_frame(cls, frame: Frame) -> "View":
        """The camera's view of ``frame`` (made once per frame and camera while it is the last
        frame asked for)."""
        global _MAIN_VIEW
        last = _MAIN_VIEW
        if last[0]() is not frame or last[1] is not frame.camera:
            cam = frame.camera
            view = object.__new__(cls)  # as derived(): no __init__ setting field by field
            view.__dict__.update(view_from_world=cam.view_from_world,
                                 clip_from_view=cam.clip_from_view,
                                 eye=np.asarray(cam.eye, dtype=float),
                                 size_px=tuple(cam.size_px), **_DEFAULTS)
            last = _MAIN_VIEW = (weakref.ref(frame), cam, view)
        return last[2]

    def draws(self, item: DrawItem) -> bool:
        return item.name not in self.exclude

    def confine(self, state: GLState) -> GLState:
        """``state`` as this view requires it: front face, stencil region, clip plane, scissor."""
        hit = self._confined.get(id(state))
        if hit is not None and hit[0] is state:
            return hit[1]
        key = (state, self.mirrored, self.stencil_require, self.clip_plane is not None,
               self.scissor)
        confined = _CONFINED.get(key)
        if confined is None:
            if len(_CONFINED) >= _CONFINED_LIMIT:
                _CONFINED.clear()
            confined = _CONFINED[key] = self._confine(state)
        self._confined[id(state)] = (state, confined)
        return confined

    @cached
    def _confined(self) -> dict:
        """id(state) -> (state, confined state): what :meth:`confine` gave in this view,
        found without hashing the state (checked by identity)."""
        return {}

    def _confine(self, state: GLState) -> GLState:
        """:meth:`confine` worked out: depends on ``state``, ``mirrored``,
        ``stencil_require``, whether there is a ``clip_plane`` and ``scissor`` only."""
        s = state
        if self.mirrored:
            s = replace(s, front_face="cw" if s.front_face == "ccw" else "ccw")
        ref, mask = self.stencil_require
        if mask:
            s = replace(s, stencil=(s.stencil or Stencil()).require(ref, mask))
        if self.clip_plane is not None and s.clip_distances < 1:
            s = replace(s, clip_distances=1)
        if self.scissor is not None:
            s = replace(s, scissor=intersect_rects(s.scissor, self.scissor))
        return s

    @cached
    def draw_key(self) -> tuple:
        """What a draw of the scene painter depends on in this view, by value (matrices, eye,
        size, scissor, clip plane; not the stencil or ``exclude``): equal for equal views of
        other frames."""
        plane = self.clip_plane
        return (self.view_from_world.tobytes(), self.clip_from_view.tobytes(),
                np.asarray(self.eye, dtype=np.float64).tobytes(), tuple(self.size_px),
                self.scissor, None if plane is None else plane.vec4.tobytes())

    @cached
    def key(self) -> tuple:
        """The whole view by value: :attr:`draw_key` and the stencil, exclusions, mirrors."""
        return (*self.draw_key, self.mirrored, self.stencil_require, self.exclude, self.mirrors)

    @cached
    def clip_from_view_bytes(self) -> bytes:
        """``clip_from_view`` as the float32 column-major bytes a shader reads."""
        return _of_projection(self.clip_from_view, "bytes", math3d.gl_bytes)

    @cached
    def eye_xyz(self) -> tuple[float, float, float]:
        """``eye`` as three Python floats (for the tests of few numbers per item)."""
        x, y, z = np.asarray(self.eye, dtype=np.float64)[:3].tolist()
        return x, y, z

    @cached
    def near_radius(self) -> float:
        """Distance from the eye to the corners of the near plane (scene units): what lies
        farther than this from the eye is not cut by the near plane."""
        return _of_projection(self.clip_from_view, "near", math3d.near_corner_distance)

    @cached
    def clip_from_world(self) -> np.ndarray:
        """``clip_from_view @ view_from_world`` (computed once per View; by ``ndarray.dot``,
        the same sums as ``@`` at less than half its cost for one 4x4 pair)."""
        return self.clip_from_view.dot(self.view_from_world)

    @cached
    def _clip_rows(self) -> list:
        """:attr:`clip_from_world` as four rows of Python floats."""
        return self.clip_from_world.tolist()

    def box_rects(self, items: list[DrawItem]) -> list:
        """Per item, :meth:`screen_rects` of its world bounding box's corners (not scissored),
        kept in this view per item by value (and in the views :meth:`derived` from it with the
        same matrices and size)."""
        kept = self._box_rects
        missing = [it for it in items if it.key not in kept]
        if missing:
            for it, r in zip(missing, self.point_set_rects(
                    [it.box_corner_points for it in missing])):
                kept[it.key] = r
        return [kept[it.key] for it in items]

    @cached
    def _box_rects(self) -> dict:
        return {}

    def screen_rect(self, points) -> tuple[int, int, int, int] | None:
        """Pixel rectangle (x, y, w, h, from bottom left) covering world ``points`` (N, 3), or
        None when none of the convex hull's part in front of the near plane is on screen.
        The hull is cut at the near plane as GL clips it (more than
        :data:`passes.screen.MAX_CUT_POINTS` points partly behind it give the whole screen,
        conservatively)."""
        return self.screen_rects(np.asarray(points, dtype=np.float64)[None])[0]

    def item_rect(self, item: DrawItem) -> tuple[int, int, int, int] | None:
        """:meth:`screen_rect` of ``item``'s world corners (of few corners, from the Python
        floats kept with the item: :attr:`~passes.frame.DrawItem.world_points`)."""
        if len(item.world_positions) > screen.FEW_POINTS:
            return self.screen_rect(item.world_positions)
        return self.point_set_rects([item.world_points])[0]

    def shows_inside(self, point, rect) -> bool:
        """:func:`passes.screen.shows_inside` in this view: does world ``point`` show inside
        pixel rectangle ``rect`` (then every :meth:`screen_rects` hull holding it overlaps it)?"""
        return screen.shows_inside(self._clip_rows, point, rect, self.size_px)

    def screen_rects(self, points) -> list[tuple[int, int, int, int] | None]:
        """:meth:`screen_rect` of each of M point sets at once: ``points`` (M, N, 3)
        (:func:`passes.screen.rects`)."""
        return screen.rects(self.clip_from_world, self._clip_rows, points, self.size_px)

    def point_set_rects(self, sets: list) -> list[tuple[int, int, int, int] | None]:
        """:meth:`screen_rects` of M point sets of N points given as sequences of ``(x, y,
        z)`` in Python floats (:func:`passes.screen.rects_of_sets`)."""
        return screen.rects_of_sets(self.clip_from_world, self._clip_rows, sets, self.size_px)

#: the defaults of View's fields (those that have one)
_DEFAULTS = {f.name: f.default for f in fields(View) if f.default is not MISSING}
#: View's caches -> the fields they depend on: :meth:`View.derived` shares a cache with the
#: view it makes when none of them changes (a cache not named here is not shared)
_CACHES = {
    "draw_key": {"view_from_world", "clip_from_view", "eye", "size_px", "scissor", "clip_plane"},
    "clip_from_view_bytes": {"clip_from_view"},
    "near_radius": {"clip_from_view"},
    "eye_xyz": {"eye"},
    "clip_from_world": {"view_from_world", "clip_from_view"},
    "_clip_rows": {"view_from_world", "clip_from_view"},
    "_box_rects": {"view_from_world", "clip_from_view", "size_px"},
    "_confined": {"mirrored", "stencil_require", "clip_plane", "scissor"},
}


def _of_projection(p, name: str, fn):
    """``fn(p)``, kept with projection ``p`` when it is a read-only array owning its data (it
    cannot change: the camera's), by identity (:data:`_OF_PROJECTION`)."""
    hit = _OF_PROJECTION.get(id(p))
    if hit is None or hit[0] is not p:
        if not (isinstance(p, np.ndarray) and p.base is None and not p.flags.writeable):
            return fn(p)
        if len(_OF_PROJECTION) >= 64:
            _OF_PROJECTION.clear()
        hit = _OF_PROJECTION[id(p)] = (p, {})
    kept = hit[1]
    value = kept.get(name)
    if value is None:
        value = kept[name] = fn(p)
    return value


def _names_of(table: dict, view: View, *, add: bool = False) -> set[str]:
    """The set of names ``table`` keeps for ``view`` (keyed by its id, checked against the
    view itself: a view's id may be reused once it is gone); with ``add``, made when
    missing, else an empty set that is not kept."""
    entry = table.get(id(view))
    if entry is None or entry[0] is not view:
        if not add:
            return set()
        entry = table[id(view)] = (view, set())
    return entry[1]


@dataclass
class RenderContext:
    """What the chain hands a pass: the GL context, the target, the shared scene painter, and
    the chain's services. Passes change GL state only through :meth:`apply`.

    ``color_texture`` / ``depth_texture``: the frame drawn so far, copied for a pass that
    declares it ``reads`` it, bound on their texture units while it draws (None for the
    others; see :mod:`passes.postread`)."""

    ctx: "moderngl.Context"
    target: "FrameTarget"
    painter: "ScenePainter"
    _apply: Callable[[GLState], None]
    draw_scene: Callable[[Frame, View], None] = field(default=lambda frame, view: None)
    notes: list[str] = field(default_factory=list)
    color_texture: "FrameTexture | None" = None
    depth_texture: "FrameTexture | None" = None
    #: id(view) -> (view, names of the items already final in it); one frame's worth
    _resolved: dict = field(default_factory=dict)
    #: the names of the passes that run in this frame
    running: frozenset = frozenset()
    #: id(view) -> (view, mirrors whose colour a later pass draws over their reflection)
    _deferred: dict = field(default_factory=dict)
    #: (notes, its length, the set of its messages): what :meth:`note` knows, or None
    _noted: tuple | None = field(default=None, repr=False)

    def apply(self, state: GLState, view: View | None = None) -> None:
        """Make ``state`` (confined by ``view``) the current GL state."""
        self._apply(view.confine(state) if view is not None else state)

    def resolve(self, view: View, name: str) -> None:
        """Say that item ``name`` is final in ``view`` (colour and depth): a reflected mirror,
        which the reflection pass has drawn over its reflection. Passes that draw an item's
        own shading (the opaque pass) leave it out of that view; passes that work on what is
        there (shadows, fog) still see it."""
        _names_of(self._resolved, view, add=True).add(name)

    def resolved(self, view: View) -> set[str]:
        """Names of the items already final in ``view`` (see :meth:`resolve`)."""
        return _names_of(self._resolved, view)

    def defer(self, view: View, name: str) -> None:
        """Say that mirror ``name``, resolved in ``view`` (its depth written, its reflection
        drawn), still waits for its own colour: the physical shadows draw a polished floor
        over its reflection with the light each point receives (passes/visibility.py)."""
        _names_of(self._deferred, view, add=True).add(name)

    def deferred(self, view: View) -> set[str]:
        """Names of the mirrors of ``view`` waiting for their colour (:meth:`defer`)."""
        return _names_of(self._deferred, view)

    def note(self, message: str) -> None:
        """Record a detail for this pass's report (e.g. a mirror skipped, and why), once. The
        notes already there are known by a set (a frame of many receivers notes tens of
        thousands: a scan of the list each time was quadratic), rebuilt when ``notes`` was
        replaced or changed in length; a message the set knows is looked for in the list too
        (the chain rewrites notes in place)."""
        notes, known = self.notes, self._noted
        if known is None or known[0] is not notes or known[1] != len(notes):
            known = (notes, len(notes), set(notes))
        if not (message in known[2] and message in notes):
            notes.append(message)
            known[2].add(message)
        self._noted = (notes, len(notes), known[2])


class Pass:
    """A step of the render chain.

    Subclasses set ``name``; ``after``/``before`` name passes it must follow/precede;
    ``in_reflections`` says whether the reflection pass redraws it inside a mirror. Each draw's
    GL state is declared as :class:`~passes.glstate.GLState` data and issued with
    ``rc.apply(state, view)``; the chain restores the baseline after the pass.

    ``reads`` names what the pass samples as textures from the frame drawn before it
    ("color", "depth": the chain copies them, ``rc.color_texture``; :mod:`passes.postread`);
    depth tests and blending are not reads. ``writes`` names what it may change ("color",
    "depth", "stencil"), so a later reader knows whether its copy is still current.
    """

    name: ClassVar[str] = ""
    after: ClassVar[tuple[str, ...]] = ()
    before: ClassVar[tuple[str, ...]] = ()
    in_reflections: ClassVar[bool] = False
    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ("color", "depth", "stencil")
    #: The pass's declared settings (:mod:`passes.settings`); a plugin may give
    #: ``settings_schema`` ({key: (type, default)}) instead. A frame carries every pass's
    #: current settings (``frame.passes``).
    Settings: ClassVar[type[PassSettings]] = PassSettings
    settings_schema: ClassVar[dict[str, tuple[type, object]]] = {}

    def __init__(self) -> None:
        self.settings: PassSettings = settings_class(type(self))()

    def setup(self, rc: RenderContext) -> None:
        """Compile programs and allocate what the pass owns (not timed)."""

    def enabled(self, frame: Frame) -> bool:
        """Whether the project enables this pass: its ``enabled`` setting (True when the
        project does not name it)."""
        s = frame.passes.of(self.name)
        return True if s is None else bool(s.get("enabled", True))

    def skip_reason(self, frame: Frame) -> str | None:
        """None when the frame needs this pass, else why it does not (shown in stats)."""
        return None

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        """Draw this pass's contribution seen through ``view``."""
        cls = type(self)
        where = getattr(sys.modules.get(cls.__module__), "__file__", None) or cls.__module__
        raise NotImplementedError(f"{cls.__qualname__} ({where}) defines no "
                                  f"draw(self, rc, frame, view) method")

    def release(self) -> None:
        """Free GL objects the pass owns."""


__all__ = ["Pass", "View", "RenderContext", "BASELINE", "STENCIL_SHADOW_BITS",
           "STENCIL_PLUGIN_BITS", "STENCIL_LEVEL_BITS", "STENCIL_LEVELS", "STENCIL_MIRROR_BIT",
           "intersect_rects", "bounding_rect"]
