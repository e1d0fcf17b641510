# SPDX-License-Identifier: GPL-3.0-or-later
"""The adapters between the kernels and the world: image files (OpenImageIO), output folders and atomic
writes, supervised child processes, and xatlas."""
