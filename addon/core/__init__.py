# SPDX-License-Identifier: GPL-3.0-or-later
"""Pure NumPy kernels and data types; never imports bpy, bmesh, mathutils or gpu.

What every part shares lies here (:mod:`.errors`, :mod:`.meshdata`, :mod:`.colour`, :mod:`.shapes`); the
rest is grouped by domain: :mod:`.uv` (texture mappings, unfolding, atlases, packing, distortion,
developability, AUTO), :mod:`.texture` (noise, procedural textures, rasterising, baking, sampling, bump,
environment maps, hypertextures, shader nodes) and :mod:`.io` (the adapters: image files, output files,
child processes, xatlas).
"""
