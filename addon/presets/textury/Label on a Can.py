# A label wrapped once around a can: cylindrical, readable from outside, lids as discs.
import bpy

settings = bpy.context.scene.textury
settings.mapping = "CYLINDRICAL"
settings.axis = "Z"
settings.origin = "BOUNDS"
settings.mirror_u = True
settings.caps = True
settings.fix_seams = True
settings.fix_poles = True
settings.tiles_u = 1.0
settings.tiles_v = 1.0
settings.wrap = "REPEAT"
