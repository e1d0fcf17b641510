# SPDX-License-Identifier: GPL-3.0-or-later
"""Texture mappings into UV layers: the documented mappings, unfolding, the atlases and their packing,
distortion and overlap measures, developability and AUTO."""
