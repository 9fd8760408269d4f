"""The typed scene model: a project file as plain, mutable dataclasses.

No GL and no GUI here. :mod:`editor.project` reads and writes it (and validates), the editor's
actions edit it, :mod:`editor.build` turns it into :class:`passes.frame.Frame` data.

Conventions
-----------
- Right-handed world, +Y up, lengths in scene units, colors linear RGB in [0, 1].
- Angles stay in **degrees** here, as in the file (``rotation_deg``, ``fov_y_deg``); they are
  converted to radians once, when the frame is built.
- Vectors are tuples of floats (so a snapshot for undo is a cheap ``copy.deepcopy``); the
  dataclasses themselves are mutable: the editor assigns fields.
- Defaults are SPEC's defaults; a model built from a file has every default filled in.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planefx.passes.builtin import ChainSettings
from planefx.passes.validate import At, num_str, quote, show

__all__ = [
    "FORMAT", "VERSION", "ParamSpec", "PRIMITIVES", "CameraSpec", "LightSpec", "MeshSpec",
    "TransformSpec", "MaterialSpec", "ObjectSpec", "Project", "default_light_name",
    "mesh_params_problem", "primitive_triangles", "MAX_MAGNITUDE",
]

FORMAT = "planefx-project"
VERSION = 1

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]

#: The largest size, coordinate or intensity a project may give (beyond it float32
#: shading overflows: squared lengths must stay below 3.4e38).
MAX_MAGNITUDE = 1e15

@dataclass(frozen=True)
class ParamSpec:
    """One parameter of a mesh primitive.

    ``kind`` is ``"length"`` (a float > 0), ``"lengths2"`` / ``"lengths3"`` (2 or 3 floats > 0)
    or ``"count"`` (an int in [``lo``, ``hi``]).
    """

    kind: str
    default: Any
    lo: int | None = None
    hi: int | None = None

    def check(self, at: At) -> Any:
        """The value at ``at`` as this parameter wants it (the loader and the editor both
        check through here), or :class:`~passes.validate.InputError` there."""
        if self.kind == "length":
            return at.number(gt=0, max_abs=MAX_MAGNITUDE)
        if self.kind in ("lengths2", "lengths3"):
            return at.vector(2 if self.kind == "lengths2" else 3,
                             lambda e: e.number(gt=0, max_abs=MAX_MAGNITUDE))
        return at.integer(self.lo, self.hi)


#: Parameters of each primitive, in file order, with defaults. The SPEC gives defaults only for
#: the section counts; the sizes default to a primitive that fits the unit cube [-0.5, 0.5]^3.
PRIMITIVES: dict[str, dict[str, ParamSpec]] = {
    "plane": {"size": ParamSpec("lengths2", (1.0, 1.0))},
    "box": {"extents": ParamSpec("lengths3", (1.0, 1.0, 1.0))},
    "sphere": {"radius": ParamSpec("length", 0.5),
               "subdivisions": ParamSpec("count", 3, 0, 7)},
    "cylinder": {"radius": ParamSpec("length", 0.5), "height": ParamSpec("length", 1.0),
                 "sections": ParamSpec("count", 32, 3, 4096)},
    "torus": {"major_radius": ParamSpec("length", 0.4), "minor_radius": ParamSpec("length", 0.1),
              "major_sections": ParamSpec("count", 32, 3, 1024),
              "minor_sections": ParamSpec("count", 16, 3, 1024)},
}


def mesh_params_problem(primitive: str, params: dict) -> tuple[str, str] | None:
    """``(key, reason)`` when a primitive's parameters are each valid but wrong together
    (a torus's minor radius not below its major radius), else None."""
    if primitive == "torus" and not params["minor_radius"] < params["major_radius"]:
        return "minor_radius", (f"must be < major_radius ({num_str(params['major_radius'])}), "
                                f"got {show(params['minor_radius'])}")
    return None


def primitive_triangles(primitive: str, params: dict) -> int:
    """How many triangles the primitive builds (before degenerate ones are dropped): known
    from its parameters, so a budget is checked before anything is allocated."""
    if primitive == "plane":
        return 2
    if primitive == "box":
        return 12
    if primitive == "sphere":
        return 20 * 4 ** int(params["subdivisions"])
    if primitive == "cylinder":
        return 4 * int(params["sections"])
    if primitive == "torus":
        return 2 * int(params["major_sections"]) * int(params["minor_sections"])
    raise ValueError(f"unknown primitive {quote(primitive)}")


def default_light_name(index: int) -> str:
    """Name of the light at ``index`` (0-based) when the file gives none: ``light0``, ..."""
    return f"light{index}"


@dataclass
class CameraSpec:
    """``eye``, ``target``, ``up`` world points/direction; ``fov_y_deg`` vertical, in degrees;
    ``size`` the default image size (width, height) in pixels."""

    eye: Vec3 = (6.0, 4.0, 8.0)
    target: Vec3 = (0.0, 0.5, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    fov_y_deg: float = 45.0
    near: float = 0.1
    far: float = 100.0
    size: tuple[int, int] = (1280, 720)


@dataclass
class LightSpec:
    """``position`` homogeneous (x, y, z, w): w = 1 a point light at xyz, w = 0 a directional
    light whose xyz points from the scene towards the light. An area light (SPEC "Soft
    shadows") has a ``radius`` (point, scene units) or an ``angle_deg`` (directional, its
    angular radius in degrees) > 0, and casts from ``samples`` sample lights."""

    name: str = "light0"
    position: Vec4 = (4.0, 8.0, 3.0, 1.0)
    color: Vec3 = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    radius: float = 0.0
    angle_deg: float = 0.0
    samples: int = 16

    @property
    def directional(self) -> bool:
        return self.position[3] == 0.0

    @property
    def area(self) -> bool:
        return self.radius > 0.0 or self.angle_deg > 0.0


@dataclass
class MeshSpec:
    """A mesh: a primitive with its parameters, or a file (relative to the project file).

    Exactly one of ``primitive`` and ``file`` is set. ``params`` holds every parameter of the
    primitive (defaults filled in by the loader and by :meth:`of`). Reads like the file's dict:
    ``spec["radius"]``, ``spec.get("sections")``, ``spec.to_dict()``.
    """

    primitive: str | None = "box"
    params: dict[str, Any] = field(default_factory=dict)
    file: str | None = None

    def __post_init__(self):
        # Fill in the defaults of a known primitive's missing parameters (no validation here:
        # the loader reports bad values with their JSON path).
        for k, p in PRIMITIVES.get(self.primitive or "", {}).items():
            self.params.setdefault(k, p.default)

    @classmethod
    def of(cls, primitive: str, **params) -> "MeshSpec":
        """A primitive with SPEC's defaults for the parameters not given."""
        if primitive not in PRIMITIVES:
            raise ValueError(f"unknown primitive {quote(primitive)}; expected one of "
                             f"{', '.join(PRIMITIVES)}")
        table = PRIMITIVES[primitive]
        unknown = set(params) - set(table)
        if unknown:
            raise ValueError(f"{primitive} has no parameter(s) {sorted(unknown)!r}; expected "
                             f"{', '.join(table)}")
        full = {k: params.get(k, p.default) for k, p in table.items()}
        return cls(primitive=primitive, params=full)

    @classmethod
    def from_file(cls, file: str) -> "MeshSpec":
        return cls(primitive=None, params={}, file=str(file))

    def to_dict(self) -> dict[str, Any]:
        """The file's form: ``{"primitive": ..., **params}`` or ``{"file": ...}`` (lists, not
        tuples, so it is JSON-ready)."""
        if self.file is not None:
            return {"file": self.file}
        out: dict[str, Any] = {"primitive": self.primitive}
        for k, v in self.params.items():
            out[k] = list(v) if isinstance(v, (tuple, list)) else v
        return out

    def __getitem__(self, key: str) -> Any:
        return self.to_dict()[key]

    def get(self, key: str, default: Any = None) -> Any:
        return self.to_dict().get(key, default)

    def __contains__(self, key: str) -> bool:
        return key in self.to_dict()


@dataclass
class TransformSpec:
    """model = T · Rz · Ry · Rx · S; ``rotation_deg`` in degrees about world X, then Y, then Z."""

    translation: Vec3 = (0.0, 0.0, 0.0)
    rotation_deg: Vec3 = (0.0, 0.0, 0.0)
    scale: Vec3 = (1.0, 1.0, 1.0)


@dataclass
class MaterialSpec:
    color: Vec3 = (0.8, 0.8, 0.8)
    alpha: float = 1.0


@dataclass
class ObjectSpec:
    """One object. ``casts_shadow`` None means the default: True, except False for mirrors and
    shadow receivers (see :attr:`casts_shadow_effective`)."""

    name: str
    mesh: MeshSpec = field(default_factory=MeshSpec)
    transform: TransformSpec = field(default_factory=TransformSpec)
    material: MaterialSpec = field(default_factory=MaterialSpec)
    mirror: bool = False
    shadow_receiver: bool = False
    casts_shadow: bool | None = None

    @property
    def casts_shadow_effective(self) -> bool:
        if self.casts_shadow is not None:
            return self.casts_shadow
        return not (self.mirror or self.shadow_receiver)

    @property
    def planar(self) -> bool:
        """Must the mesh be planar (a mirror or a receiver)?"""
        return self.mirror or self.shadow_receiver


@dataclass
class Project:
    """A whole project. ``path`` is where it was loaded from / saved to (None for a new one);
    mesh files resolve against its directory. ``path`` is not part of equality."""

    camera: CameraSpec = field(default_factory=CameraSpec)
    background: Vec3 = (0.0, 0.0, 0.0)
    ambient: float = 0.2
    lights: list[LightSpec] = field(default_factory=list)
    objects: list[ObjectSpec] = field(default_factory=list)
    passes: ChainSettings = field(default_factory=ChainSettings)
    path: Path | None = field(default=None, compare=False)
    #: the file's ``"$schema"`` (where an editor finds the JSON Schema), kept as it is
    schema: str | None = None

    @property
    def base_dir(self) -> Path:
        """Directory that relative mesh files resolve against (cwd for an unsaved project)."""
        return self.path.parent if self.path is not None else Path(".")

    def object(self, name: str) -> ObjectSpec:
        """The object called ``name``; KeyError if there is none."""
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise KeyError(name)
