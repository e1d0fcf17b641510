# SPDX-License-Identifier: GPL-3.0-or-later
"""Register every class in order and undo every side effect in reverse."""

import bpy

from . import operators, panels, preferences, properties

CLASSES = (*preferences.classes, *properties.CLASSES, *operators.classes, *panels.classes)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    properties.register()
    for menu, draw in panels.MENUS:
        menu.append(draw)


def unregister():
    for menu, draw in reversed(panels.MENUS):
        menu.remove(draw)
    properties.unregister()
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
