# SPDX-License-Identifier: GPL-3.0-or-later
"""Noise nodes of the same points share their octaves within one evaluation: the values are bit for bit
those of each node evaluated alone, and the shared octaves are computed once. (Cycles is the reference for
the values themselves in tests/blender/test_bake_material.py.)"""

import numpy as np

from addon.core.texture import cyclesnoise, shadernodes
from addon.core.texture.shadernodes import Link, Node, Samples


def _noise(name, detail, scale=5.0, lacunarity=2.0, distortion=0.0):
    inputs = {"Vector": ("VECTOR", Link("coords", "Object", "VECTOR")), "W": ("VALUE", 0.0),
              "Scale": ("VALUE", scale), "Detail": ("VALUE", detail), "Roughness": ("VALUE", 0.5),
              "Lacunarity": ("VALUE", lacunarity), "Offset": ("VALUE", 0.0), "Gain": ("VALUE", 1.0),
              "Distortion": ("VALUE", distortion)}
    return Node(name, "ShaderNodeTexNoise", {"noise_type": "FBM", "normalize": True, "dimensions": "3D"}, inputs)


def _tree():
    nodes = [Node("coords", "ShaderNodeTexCoord"), _noise("five", 5.0), _noise("two", 2.0),
             _noise("scaled", 2.0, scale=6.0), _noise("wider", 2.0, lacunarity=3.0),
             _noise("distorted", 2.0, distortion=0.5), _noise("blend", 2.5)]
    return {node.name: node for node in nodes}


def _samples():
    points = np.random.default_rng(4).uniform(-1, 1, size=(3000, 3))
    return Samples(generated=points * 0.5 + 0.5, object=points, normal=points)


def test_noise_nodes_of_the_same_points_share_octaves_and_keep_their_values(monkeypatch):
    nodes, samples = _tree(), _samples()
    alone = {name: shadernodes.Evaluator(nodes, samples).output(Link(name, "Fac", "VALUE"))
             for name in nodes if name != "coords"}
    calls = []
    real = cyclesnoise.snoise
    monkeypatch.setattr(cyclesnoise, "snoise", lambda p: calls.append(len(p)) or real(p))
    together = shadernodes.Evaluator(nodes, samples)
    for name, value in alone.items():
        assert np.array_equal(together.output(Link(name, "Fac", "VALUE")), value), name
    # five: 6 octaves; two and blend (2.5: its blend octave is five's fourth) share them; scaled: 3 of
    # its own; wider: its first octave (scale 1) is shared, 2 more; distorted: 3 distortion noises, 3 octaves.
    assert len(calls) == 6 + 0 + 0 + 3 + 2 + 6
