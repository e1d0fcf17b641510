# SPDX-License-Identifier: GPL-3.0-or-later
"""Textury: exact texture mappings, solid-texture baking and unwrapping for Blender.

The package is laid out in two layers: ``core`` (pure NumPy, importable without Blender) and ``blender``
(the bpy glue).  Nothing here imports bpy at module level, so ``addon.core`` works in any Python.
"""


def register():
    from .blender import registration

    registration.register()


def unregister():
    from .blender import registration

    registration.unregister()
