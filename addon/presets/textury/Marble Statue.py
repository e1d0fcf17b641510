# A carved figure: the best mapping Auto finds, then white marble baked through it.
import bpy

settings = bpy.context.scene.textury
settings.mapping = "AUTO"
settings.respect_seams = True
settings.texture = "MARBLE"
settings.params.marble.scale = 2.0
settings.params.marble.octaves = 5
settings.params.marble.strength = 5.0
settings.resolution = (2048, 2048)
settings.supersample = 2
settings.channels = {"COLOR", "SPECULAR"}
settings.image_format = "PNG16"
