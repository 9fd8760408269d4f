"""Every edit the editor can make, as a function over :class:`~editor.state.AppState`, by
domain: :mod:`.edits` (checking, undo, selection), :mod:`.objects`, :mod:`.planes`,
:mod:`.lights`, :mod:`.camera`, :mod:`.passes` and :mod:`.files`.

Each edit checks its input as the project file would, records an undo snapshot, changes the
project and bumps ``state.version``; an edit that changes nothing records nothing. GUI
callbacks are one line calling one of these; tests call them directly, with no window.
"""
from .camera import frame_scene, orbit, pan, set_ambient, set_background, set_camera, zoom
from .edits import redo, seal, select, undo, unique_name
from .files import (answer_prompt, dismiss_message, export_png, guarded, new_project,
                    open_project, request_dialog, save, save_as, show_light_handles,
                    starter_project)
from .lights import (add_light, set_light_color, set_light_directional, set_light_intensity,
                     set_light_position, set_light_size)
from .objects import (add_primitive, delete, delete_selected, duplicate, duplicate_selected,
                      import_mesh, rename, set_alpha, set_color, set_flag, set_mesh_param,
                      set_rotation, set_scale, set_translation)
from .passes import (frame_plugins, pass_enabled, pass_settings, plugin_registry,
                     render_frame, set_pass_enabled, set_setting, settings_class_of)
from .planes import (euler_xyz_deg, mirror_plane, object_plane, receiver_plane,
                     rotation_between, set_mirror_plane, set_receiver_plane)

__all__ = [
    "frame_scene", "orbit", "pan", "set_ambient", "set_background", "set_camera", "zoom",
    "redo", "seal", "select", "undo", "unique_name",
    "answer_prompt", "dismiss_message", "export_png", "guarded", "new_project", "open_project",
    "request_dialog", "save", "save_as", "show_light_handles", "starter_project",
    "add_light", "set_light_color", "set_light_directional", "set_light_intensity",
    "set_light_position", "set_light_size",
    "add_primitive", "delete", "delete_selected", "duplicate", "duplicate_selected",
    "import_mesh", "rename", "set_alpha", "set_color", "set_flag", "set_mesh_param",
    "set_rotation", "set_scale", "set_translation",
    "frame_plugins", "pass_enabled", "pass_settings", "plugin_registry", "render_frame",
    "set_pass_enabled", "set_setting", "settings_class_of",
    "euler_xyz_deg", "mirror_plane", "object_plane", "receiver_plane", "rotation_between",
    "set_mirror_plane", "set_receiver_plane",
]
