# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender glue: mesh I/O through the attribute API, operators, panels, properties, materials."""
