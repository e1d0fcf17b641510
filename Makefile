# SPDX-License-Identifier: GPL-3.0-or-later
# From a fresh clone: `make demo` and `make test` set everything up themselves.

VENV := .venv
VENV_OLDEST := .venv-oldest
PYTHON := $(VENV)/bin/python
PYTHON_OLDEST := $(VENV_OLDEST)/bin/python
PYTEST_ARGS ?=

.PHONY: all venv venv-oldest test test-core test-oldest demo samples bench build lint clean dask-local

all: test

venv:
	@scripts/make_venv.sh 3.13 $(VENV) requirements/lock-py313.txt

venv-oldest:
	@scripts/make_venv.sh 3.11 $(VENV_OLDEST) requirements/lock-py311.txt

## The whole suite under headless Blender 5.3 (bpy 5.3.0).
test: venv
	$(PYTHON) -m pytest $(PYTEST_ARGS)

## Only the NumPy tier, for quick iterations.
test-core: venv
	$(PYTHON) -m pytest tests/core $(PYTEST_ARGS)

## The same suite on the oldest supported Blender, 4.2 LTS (Python 3.11, NumPy 1.26).
test-oldest: venv-oldest
	$(PYTHON_OLDEST) -m pytest $(PYTEST_ARGS)

## The main job (samples/job.toml) on the bundled samples; prints where the outputs and the report are.
demo: venv
	$(PYTHON) scripts/demo.py --out out/demo

## A local Dask cluster for `scripts/batch.py --scheduler tcp://127.0.0.1:$(PORT)`: `make dask-local WORKERS=2`.
WORKERS ?= 2
PORT ?= 8786
dask-local: venv
	scripts/dask_local.sh $(WORKERS) $(PORT)

## Regenerate samples/ deterministically.
samples: venv
	$(PYTHON) scripts/make_samples.py --out samples

## Benchmarks side by side with Blender's own tools: `make bench SUITE=meshio`.
SUITE ?= all
bench: venv
	$(PYTHON) -m pip install --quiet -r requirements/bench.txt
	$(PYTHON) scripts/bench.py $(SUITE)

## dist/textury-<version>.zip, built and validated with Blender's own extension builder.
build: venv
	$(PYTHON) scripts/build_extension.py

lint: venv
	$(PYTHON) -m ruff check addon scripts tests

clean:
	rm -rf build dist out .pytest_cache
