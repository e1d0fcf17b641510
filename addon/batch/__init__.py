# SPDX-License-Identifier: GPL-3.0-or-later
"""The batch pipeline's side that needs no Blender: the settings of an asset declared once (command-line
flags and job-file keys come from that declaration), job files, the inputs and their ids, the runner of
per-asset Blender processes (local or on Dask) and the job's reports. Nothing here imports bpy: a job is
checked whole before any Blender process starts."""
