"""What a plugin pass author imports: :class:`PluginPass` and the settings declarations.

A plugin is a :class:`~passes.base.Pass` subclass with a ``name``, usually a
:class:`PluginPass`, declaring its settings like a built-in pass does::

    class TintSettings(PassSettings):
        color: RGB = Field((1.0, 0.5, 0.2), help="tint colour")
        strength: float = Field(0.5, ge=0.0, le=1.0, help="how much tint")

    class TintPass(PluginPass):
        name = "tint"
        Settings = TintSettings

In a project file they live under ``"passes": {"tint": {"enabled": true, "strength": 0.3}}``.
Full-screen effects draw a :class:`~passes.fullscreen.FullScreen` (:meth:`PluginPass.
load_fullscreen`) and read the frame drawn so far by declaring ``reads = ("color",)``
(:mod:`passes.postread`); multi-pass effects draw into textures of their own
(:class:`~passes.offscreen.OffscreenTarget`). See docs/plugins.md.
"""
from __future__ import annotations

import copy
import inspect
from pathlib import Path

from .base import Pass
from .frame import Frame
from .fullscreen import FULLSCREEN_STATE, FullScreen
from .glsl import GlslError, load_program
from .glsl import glsl_file as read_glsl
from .offscreen import PLUGIN_UNITS, OffscreenTarget
from .postread import COLOR_UNIT, DEPTH_UNIT
from .settings import RGB, Field, PassSettings, Range, SettingsError, settings_class
from .validate import At, InputError, child

__all__ = ["PluginPass", "PassSettings", "Field", "RGB", "Range", "validate_settings",
           "FullScreen", "FULLSCREEN_STATE", "COLOR_UNIT", "DEPTH_UNIT", "GlslError",
           "OffscreenTarget", "PLUGIN_UNITS"]


def validate_settings(cls: type[Pass], raw, *, name: str | None = None) -> PassSettings:
    """The settings of pass class ``cls`` from a project's ``raw`` dict: defaults filled in.
    Unknown keys, wrong types and what the pass's ``check_settings`` refuses raise
    :class:`~passes.settings.SettingsError` at ``$.passes.<name>.<key>``. Settings already of
    the pass's class were checked when they were made (by this function, or by an editor's
    edit through it): they are returned as they are."""
    if type(raw) is settings_class(cls):
        return raw
    base = child("$.passes", name or cls.name)
    try:
        settings = settings_class(cls).parse(At(None, base, raw))
    except InputError as e:
        raise SettingsError(e.json_path, e.reason) from None
    check = getattr(cls, "check_settings", None)
    if check is not None:
        for key, reason in check(settings).items():
            raise SettingsError(child(base, key), reason)
    return settings


class PluginPass(Pass):
    """A convenient base for plugin passes.

    :meth:`Pass.enabled` reads the project's ``enabled`` (default True). :meth:`settings_in`
    gives the settings to draw with: the frame's (so an editor's changes apply at once),
    checked once per distinct value, else ``self.settings``. Override :meth:`check_settings`
    for checks the declaration cannot express.
    """

    _checked: tuple[dict, PassSettings] | None = None

    @classmethod
    def check_settings(cls, settings: PassSettings) -> dict[str, str]:
        """{key: what is wrong} for settings that pass the declaration but make no sense."""
        return {}

    def settings_in(self, frame: Frame) -> PassSettings:
        raw = frame.passes.plugins.get(self.name)
        if raw is None:
            return self.settings
        if type(raw) is settings_class(type(self)):  # checked when it was made
            return raw
        if self._checked is None or self._checked[0] != raw:
            self._checked = (copy.deepcopy(raw), validate_settings(type(self), raw))
        return self._checked[1]

    @classmethod
    def _beside(cls, name: str | Path) -> Path:
        """The file ``name`` next to the plugin's module; GlslError when it is not there (a
        wheel built without its ``.glsl`` files: docs/plugins.md, "Packaging a plugin")."""
        path = Path(inspect.getfile(cls)).with_name(str(name))
        if not path.is_file():
            raise GlslError(f"{path}: no such GLSL file next to {cls.__qualname__}'s module "
                            f"(ship it with the plugin: package data)")
        return path

    @classmethod
    def load_program(cls, ctx, glsl_file: str | Path):
        """A program from a ``.glsl`` file next to the plugin's module (both stages in one file,
        behind VERTEX_SHADER / FRAGMENT_SHADER, as ``passes/lit.glsl``). A compile error is a
        :class:`~passes.glsl.GlslError` naming that file and its own line numbers."""
        return load_program(ctx, read_glsl(cls._beside(glsl_file)))

    @classmethod
    def load_fullscreen(cls, ctx, glsl_file: str | Path) -> FullScreen:
        """A :class:`~passes.fullscreen.FullScreen` from a ``.glsl`` file next to the plugin's
        module holding its fragment stage only (``in vec2 v_uv``: 0..1 across the view)."""
        return FullScreen(ctx, read_glsl(cls._beside(glsl_file)))
