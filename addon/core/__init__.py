# SPDX-License-Identifier: GPL-3.0-or-later
"""Pure NumPy kernels and data types; never imports bpy, bmesh, mathutils or gpu."""
