#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# A Dask cluster on this machine for trying `scripts/batch.py --scheduler`: a scheduler on 127.0.0.1:PORT and
# WORKERS workers (one task at a time each, every asset still in a Blender process of its own), with the
# project's environment. Ctrl-C stops them all.
#   scripts/dask_local.sh [WORKERS] [PORT]      (make dask-local WORKERS=2 PORT=8786)
# then, in another shell:
#   .venv/bin/python scripts/batch.py samples --job samples/job.toml --out out/dask --scheduler tcp://127.0.0.1:8786
set -euo pipefail
cd "$(dirname "$0")/.."
workers="${1:-2}"; port="${2:-8786}"
dask=.venv/bin/dask
trap 'kill 0' INT TERM EXIT
"$dask" scheduler --host 127.0.0.1 --port "$port" --no-dashboard &
sleep 2
for index in $(seq 1 "$workers"); do
    "$dask" worker "tcp://127.0.0.1:$port" --nthreads 1 --nworkers 1 --no-dashboard --name "textury-$index" &
done
echo "Dask scheduler at tcp://127.0.0.1:$port with $workers workers; Ctrl-C stops them"
wait
