# SPDX-License-Identifier: GPL-3.0-or-later
"""The extension's preferences: defaults for output and resolution, and the kernels' threads.

They apply where the user has not chosen: a bake run from a menu (not from the panel, which passes its
own settings) takes the folder and resolution from here; every bake uses the number of threads.
"""

import bpy
from bpy.props import IntProperty, IntVectorProperty, StringProperty

from .properties import BLEND_RELATIVE

# The extension's own package: this module lives in "<package>.blender".
PACKAGE = __package__.rpartition(".")[0]
DEFAULT_FOLDER = "//textures"
DEFAULT_RESOLUTION = (1024, 1024)


class TexturyPreferences(bpy.types.AddonPreferences):
    bl_idname = PACKAGE

    output_folder: StringProperty(name="Default Output Folder", default=DEFAULT_FOLDER, subtype="DIR_PATH",
                                  options=BLEND_RELATIVE,
                                  description="Where bakes write their images when no folder is given "
                                  "(// is the .blend file's folder)")
    resolution: IntVectorProperty(name="Default Resolution", size=2, default=DEFAULT_RESOLUTION, min=1,
                                  max=16384, description="Width and height of a bake when none is given")
    threads: IntProperty(name="Threads", default=0, min=0, max=64,
                         description="Worker threads for the NumPy kernels (0: one per core, at most 8)")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "output_folder")
        layout.prop(self, "resolution")
        layout.prop(self, "threads")


def current():
    """The preferences when the extension is enabled through Blender, else the defaults (a plain object
    with the same fields, e.g. when the add-on is registered by a test or the batch pipeline)."""
    addon = bpy.context.preferences.addons.get(PACKAGE)
    if addon is not None and addon.preferences is not None:
        return addon.preferences
    return _Defaults()


class _Defaults:
    output_folder = DEFAULT_FOLDER
    resolution = DEFAULT_RESOLUTION
    threads = 0


classes = (TexturyPreferences,)
