# SPDX-License-Identifier: GPL-3.0-or-later
"""Headless Blender fixtures: the add-on registered once per session, a fresh empty scene per test."""

import bpy
import pytest

import addon


@pytest.fixture(scope="session", autouse=True)
def registered():
    addon.register()
    yield
    addon.unregister()


@pytest.fixture
def scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    return bpy.context.scene
