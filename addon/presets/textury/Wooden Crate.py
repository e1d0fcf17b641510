# A box of planks: cube mapping in six cells, wood grain baked through it.
import bpy

settings = bpy.context.scene.textury
settings.mapping = "CUBE"
settings.cube_atlas = True
settings.texture = "WOOD"
settings.params.wood.scale = 1.5
settings.params.wood.rings = 8.0
settings.resolution = (1024, 1024)
settings.supersample = 1
settings.channels = {"COLOR"}
settings.image_format = "PNG8"
