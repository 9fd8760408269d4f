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
from planefx.passes.frame import LIGHT_MODELS
from planefx.passes.validate import At, num_str, quote, show

from .declared import Decl, Model, boolean, choice, group, integer, number, rgb, text, vector
from .inputs import path_text_problem

__all__ = [
    "FORMAT", "VERSION", "ParamSpec", "PRIMITIVES", "CameraSpec", "LightSpec", "MeshSpec",
    "TransformSpec", "MaterialSpec", "WRAPS", "FILTERS", "ObjectSpec", "Project", "default_light_name",
    "mesh_params_problem", "primitive_triangles", "MAX_MAGNITUDE",
]

FORMAT = "planefx-project"
VERSION = 1

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]

#: The largest size, coordinate or intensity a project may give (beyond it float32
#: shading overflows: squared lengths must stay below 3.4e38).
MAX_MAGNITUDE = 1e15

_LENGTH = "scene units"


@dataclass(frozen=True)
class ParamSpec:
    """One parameter of a mesh primitive, declared: ``kind`` is ``"length"`` (a float > 0),
    ``"lengths2"`` / ``"lengths3"`` (2 or 3 floats > 0) or ``"count"`` (an int in [``lo``,
    ``hi``]); ``help`` says what it is (the inspector's tooltip, the docs)."""

    kind: str
    default: Any
    lo: int | None = None
    hi: int | None = None
    help: str = ""
    range: str = ""

    @property
    def decl(self) -> Decl:
        """The parameter as a :class:`~editor.declared.Decl` (its check, schema and row)."""
        ui = {"speed": 0.01, **({"range": self.range} if self.range else {})}
        if self.kind == "count":
            return Decl("int", item="int", ge=self.lo, le=self.hi, help=self.help, ui={})
        if self.kind == "length":
            return Decl("float", gt=0, max_abs=MAX_MAGNITUDE, unit=_LENGTH, help=self.help, ui=ui)
        return Decl("vector", length=2 if self.kind == "lengths2" else 3, gt=0,
                    max_abs=MAX_MAGNITUDE, unit=_LENGTH, help=self.help, ui=ui)

    def check(self, at: At) -> Any:
        """The value at ``at`` as this parameter wants it (the loader and the editor both
        check through here), or :class:`~passes.validate.InputError` there."""
        return self.decl.check(at)


#: Parameters of each primitive, in file order, with defaults. The SPEC gives defaults only for
#: the section counts; the sizes default to a primitive that fits the unit cube [-0.5, 0.5]^3.
_RADIUS = "the sphere's radius, or the radius of the cylinder's section"
PRIMITIVES: dict[str, dict[str, ParamSpec]] = {
    "plane": {"size": ParamSpec("lengths2", (1.0, 1.0),
                                help="the plane's size along its local X and Z")},
    "box": {"extents": ParamSpec("lengths3", (1.0, 1.0, 1.0),
                                 help="the box's size along its local X, Y and Z")},
    "sphere": {"radius": ParamSpec("length", 0.5, help=_RADIUS),
               "subdivisions": ParamSpec("count", 3, 0, 7,
                                         help="icosphere subdivisions (20·4^n triangles)")},
    "cylinder": {"radius": ParamSpec("length", 0.5, help=_RADIUS),
                 "height": ParamSpec("length", 1.0,
                                     help="the cylinder's height along its local Y axis"),
                 "sections": ParamSpec("count", 32, 3, 4096, help="facets around the cylinder")},
    "torus": {"major_radius": ParamSpec("length", 0.4, help="distance from the torus's centre "
                                        "to the middle of its tube"),
              "minor_radius": ParamSpec("length", 0.1, help="the radius of the torus's tube; "
                                        "< major_radius",
                                        range="> 0 and < major_radius"),
              "major_sections": ParamSpec("count", 32, 3, 1024,
                                          help="segments around the torus's ring"),
              "minor_sections": ParamSpec("count", 16, 3, 1024,
                                          help="segments around the torus's tube")},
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


#: the camera's largest image side (pixels)
MAX_SIZE_PX = 16384


def _coord(default, n: int = 3, **kw):
    """A point or direction: ``n`` numbers of magnitude at most MAX_MAGNITUDE."""
    return vector(default, n, max_abs=MAX_MAGNITUDE, **kw)


@dataclass
class CameraSpec(Model):
    """``eye``, ``target``, ``up`` world points/direction; ``fov_y_deg`` vertical, in degrees;
    ``size`` the default image size (width, height) in pixels."""

    WHAT = "camera"

    eye: Vec3 = _coord((6.0, 4.0, 8.0), required=True, unit=_LENGTH,
                       help="where the camera is", ui={"speed": 0.05})
    target: Vec3 = _coord((0.0, 0.5, 0.0), required=True, unit=_LENGTH,
                          help="the point the camera looks at and orbits around; "
                               "distinct from eye", ui={"speed": 0.05})
    up: Vec3 = _coord((0.0, 1.0, 0.0), help="the camera's up direction; not zero, not "
                                             "parallel to the view direction")
    fov_y_deg: float = number(45.0, gt=0, lt=180, key="fov_y", unit="degrees",
                              help="vertical field of view",
                              ui={"label": "fov y°", "min": 1.0, "max": 179.0,
                                  "format": "%.1f", "range": "> 0 and < 180"})
    near: float = number(0.1, gt=0, max_abs=MAX_MAGNITUDE, unit=_LENGTH,
                         help="near clipping distance", ui={"widget": "input"})
    far: float = number(100.0, max_abs=MAX_MAGNITUDE, unit=_LENGTH,
                        help="far clipping distance; > near",
                        ui={"widget": "input", "range": "> near"})
    size: tuple[int, int] = vector((1280, 720), 2, item="int", ge=1, le=MAX_SIZE_PX,
                                   unit="pixels", help="the default image size (width, height)")


@dataclass
class LightSpec(Model):
    """``position`` homogeneous (x, y, z, w): w = 1 a point light at xyz, w = 0 a directional
    light whose xyz points from the scene towards the light. An area light (SPEC "Soft
    shadows") has a ``radius`` (point, scene units) or an ``angle_deg`` (directional, its
    angular radius in degrees) > 0, and casts from ``samples`` sample lights."""

    WHAT = "a light"

    name: str = text("light0", help="the name (default light<i>); unique among the objects "
                                    "and the lights")
    position: Vec4 = _coord((4.0, 8.0, 3.0, 1.0), 4, required=True,
                            help="w = 1: a point light at xyz; w = 0: a directional light, "
                                 "xyz towards the light (not zero)")
    color: Vec3 = rgb((1.0, 1.0, 1.0), help="the light's colour", ui={})
    intensity: float = number(1.0, ge=0, max_abs=MAX_MAGNITUDE,
                              unit="factor; physical light: a point light's at 1 unit, times "
                                   "1/d² at distance d",
                              help="multiplies the light's colour (seed light model: no "
                                   "falloff; physical: a point light falls off as 1/d², a "
                                   "directional one does not)", ui={"speed": 0.01})
    radius: float = number(0.0, ge=0, max_abs=MAX_MAGNITUDE, unit=_LENGTH,
                           help="a point light's radius: its shadows get a penumbra (0: a "
                                "hard point light; point lights only)", ui={"format": "%.3f",
                                                                           "speed": 0.01})
    angle_deg: float = number(0.0, ge=0, le=10, unit="degrees",
                              help="a directional light's angular radius, like the sun's 0.27 "
                                   "(0: hard shadows; directional lights only)",
                              ui={"label": "angle°", "speed": 0.02, "format": "%.2f"})
    samples: int = integer(16, ge=1, le=64, help="the sample lights an area light's shadows "
                                                  "are cast from (a Fibonacci set, docs/image.md §2)", ui={})

    @property
    def directional(self) -> bool:
        return self.position[3] == 0.0

    @property
    def area(self) -> bool:
        return self.radius > 0.0 or self.angle_deg > 0.0

    def rules(self, at: At) -> None:
        pos = self.position
        if pos[3] not in (0.0, 1.0):
            at.at("position", pos).at(3, pos[3]).fail(
                f"w must be 0 (directional) or 1 (point), got {show(pos[3])}")
        if pos[3] == 0.0 and not any(pos[:3]):
            at.at("position", pos).fail("a directional light (w = 0) needs a non-zero "
                                        "direction xyz")
        wrong = "radius" if pos[3] == 0.0 else "angle_deg"
        if wrong in at.value:
            at.at(wrong, None).fail(
                "a directional light (w = 0) has an angle_deg, not a radius" if wrong == "radius"
                else "a point light (w = 1) has a radius, not an angle_deg")

    def to_json(self) -> dict:
        """The area-light keys only where they matter (SPEC "Soft shadows")."""
        d = super().to_json()
        for key in ("radius", "angle_deg", "samples"):
            del d[key]
        if self.area:
            d["angle_deg" if self.directional else "radius"] = (self.angle_deg if self.directional
                                                                else self.radius)
            d["samples"] = self.samples
        return d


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
class TransformSpec(Model):
    """model = T · Rz · Ry · Rx · S; ``rotation_deg`` in degrees about world X, then Y, then Z."""

    WHAT = "transform"

    translation: Vec3 = _coord((0.0, 0.0, 0.0), unit=_LENGTH,
                               help="where the object's origin is (world X, Y, Z)",
                               ui={"label": "translate", "speed": 0.02})
    rotation_deg: Vec3 = vector((0.0, 0.0, 0.0), 3, unit="degrees",
                                help="rotation about world X, then Y, then Z "
                                     "(model = T·Rz·Ry·Rx·S)",
                                ui={"label": "rotate°", "speed": 0.5, "format": "%.2f"})
    scale: Vec3 = vector((1.0, 1.0, 1.0), 3, gt=0, max_abs=MAX_MAGNITUDE, unit="factor",
                         help="scale along the object's own X, Y and Z axes",
                         ui={"speed": 0.01})


#: a material texture's wrap modes and filters (the default first)
WRAPS = ("repeat", "clamp")
FILTERS = ("linear", "nearest")


@dataclass
class MaterialSpec(Model):
    """A surface's material (docs/image.md §1)."""

    WHAT = "material"

    color: Vec3 = rgb((0.8, 0.8, 0.8), help="the surface's base colour", ui={})
    alpha: float = number(1.0, ge=0, le=1, help="opacity: below 1 an ordinary object is "
                          "transparent; on a mirror, the weight of its own colour over the "
                          "reflection", ui={})
    texture: str | None = text(None, help="a PNG or JPEG file (relative to the project file, "
                                          "inside its folder) whose colour (sRGB, decoded to "
                                          "linear) and alpha multiply color and alpha at the "
                                          "mesh's UVs (default: none)", ui={})
    wrap: str = choice(WRAPS[0], WRAPS, help="the texture's UVs outside [0, 1]: repeat, or "
                                             "clamp to the edge texels", ui={})
    filter: str = choice(FILTERS[0], FILTERS, help="the texture's sampling: linear "
                                                   "(bilinear) or nearest", ui={})

    def rules(self, at: At) -> None:
        if self.texture is not None:
            problem = path_text_problem(self.texture)
            if problem:
                at.at("texture", self.texture).fail(problem)

    def to_json(self) -> dict:
        """The texture's keys only with a texture."""
        d = super().to_json()
        if self.texture is None:
            del d["wrap"], d["filter"]
        return d


@dataclass
class ObjectSpec(Model):
    """One object. ``casts_shadow`` None means the default: True, except False for mirrors and
    shadow receivers (see :attr:`casts_shadow_effective`)."""

    WHAT = "an object"

    name: str = text("object", required=True, help="the name; unique among the objects and "
                                                   "the lights", ui={})
    mesh: MeshSpec = field(default_factory=MeshSpec)
    transform: TransformSpec = group(TransformSpec)
    material: MaterialSpec = group(MaterialSpec)
    mirror: bool = boolean(False, help="reflects the scene on the side its normal points to "
                                       "(the mesh must be planar)", ui={})
    shadow_receiver: bool = boolean(False, help="receives projected shadows on the side its "
                                                "normal points to (the mesh must be planar)",
                                    ui={})
    casts_shadow: bool | None = boolean(None, help="casts shadows onto receivers (default: "
                                                   "yes, except for mirrors and receivers)",
                                        ui={"shown": "casts_shadow_effective"})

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
class Project(Model):
    """A whole project. ``path`` is where it was loaded from / saved to (None for a new one);
    mesh files resolve against its directory. ``path`` is not part of equality."""

    camera: CameraSpec = group(CameraSpec, required=True)
    background: Vec3 = rgb((0.0, 0.0, 0.0), help="the colour where nothing is drawn", ui={})
    ambient: float = number(0.2, ge=0, le=1, help="ambient light added to every surface's "
                                                  "lighting (docs/image.md §1)", ui={})
    light_model: str = choice("seed", LIGHT_MODELS, help=(
        "seed: the seed's model (no falloff, a shadow is a grey blend, linear PNG); "
        "physical: what a path tracer computes with direct light only (point lights fall "
        "off as 1/d², a shadow removes the light it blocks, glass lets 1 - alpha through, "
        "sRGB PNG)"), ui={"label": "light model"})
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
