# SPDX-License-Identifier: GPL-3.0-or-later
"""Textures and what is baked from them: noise, procedural solid textures, rasterising into texels,
baking, table sampling, bump and normal maps, environment maps, hypertextures, shader node trees and
pictures of results."""
