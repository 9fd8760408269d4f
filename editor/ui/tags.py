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
VIEWPORT_TOP_BAR = "viewport_top_bar"  # spacers that centre a letterboxed picture
VIEWPORT_SIDE_BAR = "viewport_side_bar"

# handlers
GLOBAL_HANDLERS = "global_handlers"

# menus
MENU_FILE = "menu_file"
MENU_EDIT = "menu_edit"
MENU_ADD = "menu_add"
MENU_VIEW = "menu_view"
MENU_HELP = "menu_help"
MENU_RECENT = "menu_recent"
MENU_IMPORT_SCENE = "menu_import_scene"
MENU_UNDO = "menu_undo"
MENU_REDO = "menu_redo"
MENU_ALLOW_OUTSIDE = "menu_allow_outside_meshes"


def menu_overlay(which: str) -> str:
    """The View menu's switch of overlay ``which`` (:data:`editor.actions.OVERLAYS`)."""
    return f"menu_overlay:{which}"


MENU_LIGHT_HANDLES = menu_overlay("light_handles")


def menu_gizmo(mode: str) -> str:
    """The View menu's item choosing gizmo mode ``mode``."""
    return f"menu_gizmo:{mode}"


# outliner
OUTLINER = "outliner"
OUTLINER_ADD_POPUP = "outliner_add_popup"
OUTLINER_IMPORT = "outliner_import"
ADD_POPUP = "add_popup"  # Shift+A at the mouse
MENU_CAMERA_VIEW = "menu_camera_view"
MENU_ORTHO = "menu_ortho"

# inspector: one tag per field of ui.fields.INSPECTOR


def field(key: str) -> str:
    """The inspector widget of field ``key`` (a key of :data:`editor.ui.fields.INSPECTOR`)."""
    return f"insp:{key}"


def field_error(tag: str) -> str:
    """The red line under a field's widget saying why its last value was refused."""
    return f"{tag}:error"


INSPECTOR = "inspector"
FIELD_HANDLERS = "field_handlers"
INSP_NAME = field("name")
INSP_TRANSLATION = field("translation")
INSP_ROTATION = field("rotation_deg")
INSP_SCALE = field("scale")
INSP_COLOR = field("color")
INSP_ALPHA = field("alpha")
INSP_MIRROR = field("mirror")
INSP_RECEIVER = field("shadow_receiver")
INSP_CASTS = field("casts_shadow")
INSP_MIRROR_P = field("mirror.point")
INSP_MIRROR_V = field("mirror.normal")
INSP_RECEIVER_N = field("receiver.normal")
INSP_RECEIVER_D = field("receiver.d")
INSP_MESH_PARAM = field("mesh.")  # + parameter name (fixed per primitive table)
INSP_LIGHT_POSITION = field("light.position")
INSP_LIGHT_DIRECTIONAL = field("light.type")
INSP_LIGHT_COLOR = field("light.color")
INSP_LIGHT_INTENSITY = field("light.intensity")
INSP_LIGHT_RADIUS = field("light.radius")
INSP_LIGHT_ANGLE = field("light.angle_deg")
INSP_LIGHT_SAMPLES = field("light.samples")
INSP_CAM_EYE = field("camera.eye")
INSP_CAM_TARGET = field("camera.target")
INSP_CAM_FOV = field("camera.fov_y_deg")
INSP_CAM_NEAR = field("camera.near")
INSP_CAM_FAR = field("camera.far")
INSP_BACKGROUND = field("background")
INSP_AMBIENT = field("ambient")

# pass chain panel
PASS_PANEL = "pass_panel"
PASS_TABLE = "pass_table"
PASS_FRAME_MS = "pass_frame_ms"
PASS_PROBLEMS = "pass_problems"
PASS_SETTINGS = "pass_settings"
PASS_PLOT = "pass_plot"
PASS_PLOT_X = "pass_plot_x"
PASS_PLOT_Y = "pass_plot_y"


def plot_series(pass_name: str) -> str:
    """The frame-time line of pass ``pass_name`` in the pass panel's plot."""
    return f"plot:{pass_name}"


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
FILE_DIALOG = "file_dialog"
FILE_FOLDER = "file_folder"
FILE_LIST = "file_list"
FILE_PATH = "file_path"
FILE_ERROR = "file_error"
FILE_OK = "file_ok"
FILE_ALL = "file_all"
EXPORT_WINDOW = "export_window"
EXPORT_PATH = "export_path"
EXPORT_SIZE = "export_size"
EXPORT_SAMPLES = "export_samples"
PROMPT_WINDOW = "prompt_window"
PROMPT_TEXT = "prompt_text"
MESSAGE_WINDOW = "message_window"
MESSAGE_TEXT = "message_text"
HELP_WINDOW = "help_window"

# the Benchmark Results window (View > Benchmark Results...)
MENU_BENCH = "menu_bench"
BENCH_WINDOW = "bench_window"
BENCH_PATH = "bench_path"
BENCH_ERROR = "bench_error"
BENCH_SUMMARY = "bench_summary"
BENCH_PROJECT = "bench_project"
BENCH_COLUMN = "bench_column"
BENCH_CLOCK = "bench_clock"
BENCH_PLOT = "bench_plot"
BENCH_PLOT_X = "bench_plot_x"
BENCH_PLOT_Y = "bench_plot_y"
BENCH_BARS = "bench_bars"
BENCH_FRONT = "bench_front"
BENCH_ON = "bench_on"
BENCH_TIE = "bench_tie"
BENCH_OFF = "bench_off"
BENCH_PICKED = "bench_picked"
BENCH_TIP = "bench_tip"
BENCH_TIP_TEXT = "bench_tip_text"
BENCH_HANDLERS = "bench_handlers"
BENCH_TABLE = "bench_table"


def bench_row(index: int) -> str:
    """The selectable spanning row ``index`` (into the results' rows) of the bench table."""
    return f"bench_row:{index}"
