"""Every edit the editor can make, as a function over :class:`~editor.state.AppState`, by
domain: :mod:`.edits` (checking, undo, selection), :mod:`.objects`, :mod:`.imports`,
:mod:`.transforms` (gizmo drags), :mod:`.pick` (viewport clicks), :mod:`.planes`,
:mod:`.lights`, :mod:`.camera`, :mod:`.view` (the viewport's camera, hiding), :mod:`.passes`, :mod:`.files` and :mod:`.bench` (the
Benchmark Results window).

Each edit checks its input as the project file would, records an undo snapshot, changes the
project and bumps ``state.version``; an edit that changes nothing records nothing. GUI
callbacks are one line calling one of these; tests call them directly, with no window.
"""
from .camera import (camera_to_view, frame_scene, frame_selected, orbit, pan, set_ambient,
                     set_background, set_camera, set_scene, zoom)
from .edits import (begin_gesture, cancel_gesture, edit_field, redo, seal, select, tidy,
                    tidy_vec, to_precision, undo, unique_name)
from .bench import (bench_clock, bench_column, bench_project, bench_rows, bench_select,
                    bench_sort, browse_bench, close_bench, load_bench_file, open_bench)
from .browse import browse, choose_file, list_folder, pick_file, show_all_files
from .files import (EXTENSIONS, OVERLAYS, TITLES, allow_outside_meshes, answer_prompt,
                    close_file_dialog,
                    dismiss_message, export_png, guarded, new_project, open_file_dialog,
                    open_project, request_dialog, save, save_as, set_gizmo_mode, set_overlay,
                    show_light_handles, start_folder, starter_project, typed_path)
from .lights import (add_light, set_light, set_light_color, set_light_directional,
                     set_light_intensity, set_light_position, set_light_size)
from .imports import fit_to_scene, import_mesh, localise_meshes
from .objects import (add_primitive, delete, delete_selected, duplicate, duplicate_selected,
                      rename, set_alpha, set_color, set_flag, set_material, set_mesh_param,
                      set_rotation, set_scale, set_transform, set_translation)
from .passes import (frame_plugins, pass_enabled, pass_settings, plugin_registry,
                     render_frame, set_pass_enabled, set_setting, settings_class_of)
from .pick import box_select, click_select, pick, pixel_ray
from .planes import (euler_xyz_deg, mirror_plane, object_plane, receiver_plane,
                     rotation_between, rotation_of, set_mirror_plane, set_receiver_plane)
from .transforms import apply_transform, selection_centre, starting_transforms
from .view import (hide_selected, letterbox, look_through_camera, set_view, toggle_ortho,
                   unhide_all, view_spec, viewport_camera, viewport_frame)

__all__ = [
    "camera_to_view", "frame_scene", "frame_selected", "orbit", "pan", "set_ambient",
    "set_background", "set_camera", "set_scene", "zoom",
    "begin_gesture", "cancel_gesture", "edit_field", "redo", "seal", "select", "tidy",
    "tidy_vec", "to_precision", "undo", "unique_name",
    "bench_clock", "bench_column", "bench_project", "bench_rows", "bench_select", "bench_sort",
    "browse_bench", "close_bench", "load_bench_file", "open_bench",
    "browse", "choose_file", "list_folder", "pick_file", "show_all_files", "typed_path",
    "EXTENSIONS", "OVERLAYS", "TITLES", "allow_outside_meshes", "answer_prompt",
    "close_file_dialog",
    "dismiss_message", "export_png", "guarded", "new_project", "open_file_dialog",
    "open_project", "request_dialog", "save", "save_as", "set_gizmo_mode", "set_overlay",
    "show_light_handles", "start_folder", "starter_project",
    "add_light", "set_light", "set_light_color", "set_light_directional", "set_light_intensity",
    "set_light_position", "set_light_size",
    "fit_to_scene", "import_mesh", "localise_meshes",
    "add_primitive", "delete", "delete_selected", "duplicate", "duplicate_selected", "rename",
    "set_alpha", "set_color", "set_flag", "set_material", "set_mesh_param", "set_rotation",
    "set_scale", "set_transform", "set_translation",
    "frame_plugins", "pass_enabled", "pass_settings", "plugin_registry", "render_frame",
    "set_pass_enabled", "set_setting", "settings_class_of",
    "box_select", "click_select", "pick", "pixel_ray",
    "apply_transform", "selection_centre", "starting_transforms",
    "hide_selected", "letterbox", "look_through_camera", "set_view", "toggle_ortho",
    "unhide_all", "view_spec", "viewport_camera", "viewport_frame",
    "euler_xyz_deg", "mirror_plane", "object_plane", "receiver_plane", "rotation_between",
    "rotation_of",
    "set_mirror_plane", "set_receiver_plane",
]
