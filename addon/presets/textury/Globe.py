# An equirectangular world map on a sphere: spherical, readable from outside, poles repaired.
import bpy

settings = bpy.context.scene.textury
settings.mapping = "SPHERICAL"
settings.axis = "Z"
settings.origin = "BOUNDS"
settings.mirror_u = True
settings.fix_seams = True
settings.fix_poles = True
settings.tiles_u = 1.0
settings.tiles_v = 1.0
settings.wrap = "REPEAT"
