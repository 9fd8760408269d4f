"""Every fixed Dear PyGui tag of the editor, in one place."""

# windows and layout
MAIN_WINDOW = "main_window"
MENU_BAR = "menu_bar"
LEFT_PANEL = "left_panel"
RIGHT_PANEL = "right_panel"
VIEWPORT_WINDOW = "viewport_window"
STATUS_BAR = "status_bar"
STATUS_TEXT = "status_text"
FPS_TEXT = "fps_text"

# viewport
TEXTURE_REGISTRY = "texture_registry"
VIEWPORT_DRAWLIST = "viewport_drawlist"
VIEWPORT_IMAGE_LAYER = "viewport_image_layer"
VIEWPORT_IMAGE = "viewport_image"
VIEWPORT_OVERLAY = "viewport_overlay"

# handlers
GLOBAL_HANDLERS = "global_handlers"

# menus
MENU_RECENT = "menu_recent"
MENU_UNDO = "menu_undo"
MENU_REDO = "menu_redo"
MENU_LIGHT_HANDLES = "menu_light_handles"

# outliner
OUTLINER = "outliner"

# inspector
INSPECTOR = "inspector"
INSP_NAME = "insp_name"
INSP_TRANSLATION = "insp_translation"
INSP_ROTATION = "insp_rotation"
INSP_SCALE = "insp_scale"
INSP_COLOR = "insp_color"
INSP_ALPHA = "insp_alpha"
INSP_MIRROR = "insp_mirror"
INSP_RECEIVER = "insp_receiver"
INSP_CASTS = "insp_casts_shadow"
INSP_MIRROR_P = "insp_mirror_p"
INSP_MIRROR_V = "insp_mirror_v"
INSP_RECEIVER_N = "insp_receiver_n"
INSP_RECEIVER_D = "insp_receiver_d"
INSP_MESH_PARAM = "insp_mesh_param_"  # + parameter name (fixed per primitive table)
INSP_LIGHT_POSITION = "insp_light_position"
INSP_LIGHT_DIRECTIONAL = "insp_light_directional"
INSP_LIGHT_COLOR = "insp_light_color"
INSP_LIGHT_INTENSITY = "insp_light_intensity"
INSP_LIGHT_RADIUS = "insp_light_radius"
INSP_LIGHT_ANGLE = "insp_light_angle"
INSP_LIGHT_SAMPLES = "insp_light_samples"
INSP_CAM_EYE = "insp_cam_eye"
INSP_CAM_TARGET = "insp_cam_target"
INSP_CAM_FOV = "insp_cam_fov"
INSP_CAM_NEAR = "insp_cam_near"
INSP_CAM_FAR = "insp_cam_far"
INSP_BACKGROUND = "insp_background"
INSP_AMBIENT = "insp_ambient"

# pass chain panel
PASS_PANEL = "pass_panel"
PASS_TABLE = "pass_table"
PASS_FRAME_MS = "pass_frame_ms"
PASS_PROBLEMS = "pass_problems"
PASS_SETTINGS = "pass_settings"


def setting(pass_name: str, key: str) -> str:
    """The widget of setting ``key`` (dotted into groups) of pass ``pass_name``."""
    return f"setting:{pass_name}.{key}"


SORT_MODE = setting("transparent", "sort")
REFLECTION_STENCIL = setting("reflection", "stencil_clip")
SHADOW_STENCIL = setting("shadow", "stencil_clip")
SHADOW_COLOR = setting("shadow", "color")
SHADOW_ALPHA = setting("shadow", "alpha")
STITCH_ENABLED = setting("shadow", "stitching_offset.enabled")
STITCH_FACTOR = setting("shadow", "stitching_offset.factor")
STITCH_UNITS = setting("shadow", "stitching_offset.units")

# dialogs
OPEN_DIALOG = "open_dialog"
SAVE_AS_DIALOG = "save_as_dialog"
IMPORT_DIALOG = "import_dialog"
EXPORT_WINDOW = "export_window"
EXPORT_PATH = "export_path"
EXPORT_SIZE = "export_size"
EXPORT_SAMPLES = "export_samples"
PROMPT_WINDOW = "prompt_window"
PROMPT_TEXT = "prompt_text"
MESSAGE_WINDOW = "message_window"
MESSAGE_TEXT = "message_text"
RENAME_WINDOW = "rename_window"
RENAME_INPUT = "rename_input"
HELP_WINDOW = "help_window"
