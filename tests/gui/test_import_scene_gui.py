"""File > Import Scene… in a real window: the gallery's glTF, chosen in the file dialog by
typing its path, becomes a project beside it that the editor opens, with the summary shown."""
from __future__ import annotations

import shutil

import numpy as np

from conftest import ROOT
from planefx.editor import actions
from planefx.editor.ui import tags


def test_import_scene_from_the_file_menu(live_editor):
    drv, st = live_editor, live_editor.app.state
    scene = drv.work / "gallery.glb"
    shutil.copy(ROOT / "projects" / "gallery.glb", scene)
    _, before = drv.shot("60_before_import_scene")
    drv.xdo("mousemove", *map(str, drv.item_xy(tags.MENU_FILE)), "click", "1")
    drv.until(drv.app.events.menu_open, what="the File menu")
    drv.shot("61_file_menu")
    drv.click(tags.MENU_IMPORT_SCENE)  # the menu item's callback, as other menu tests do
    drv.xdo("key", "Escape")
    drv.until(lambda: st.file_dialog is not None and st.file_dialog.kind == "import_scene",
              what="the Import Scene dialog")
    drv.settle()
    drv.type_into(tags.FILE_PATH, str(scene))
    drv.xdo("key", "Return")
    drv.until(lambda: st.file_dialog is None, what="the import")
    drv.until(lambda: st.project.path == drv.work / "gallery.json", what="the project opened")
    drv.settle()
    assert (drv.work / "meshes").is_dir() and (drv.work / "textures").is_dir()
    assert {o.name for o in st.project.objects} == {"floor", "box", "glass"}
    assert st.project.object("box").material.texture == "textures/gallery_1.png"
    assert st.messages and "3 objects, 2 lights" in st.messages[-1]
    _, after = drv.shot("62_imported_scene")
    assert np.abs(after.astype(int) - before.astype(int)).max(axis=2).mean() > 4
    st.messages.clear()
    actions.select(st, None)
    drv.settle()
