# SPDX-License-Identifier: GPL-3.0-or-later
"""The project's own exception types; every message is written for the person who will read it."""

__all__ = ["TexturyError", "MeshError", "OptionError", "DependencyError"]


class TexturyError(Exception):
    """Base class of every error Textury raises on purpose; its message is fit to show a user."""


class MeshError(TexturyError):
    """The mesh cannot be processed as asked (no faces, NaN coordinates, degenerate geometry)."""


class OptionError(TexturyError):
    """An option or parameter is out of its valid range."""


class DependencyError(TexturyError):
    """A native dependency (xatlas, OpenImageIO) is missing or failed."""
