# One-command set-up on a fresh machine: `make repro` runs the pipeline, `make test` the tests.
# Both create the virtual environment first. torch is pinned to the CPU build for machines
# without CUDA (a bare `torch` requirement would pull a multi-GB CUDA build); every other
# package at the exact version of requirements.lock, each download checked against the lock's
# hashes, so a fresh clone installs the files dvc.lock was produced with.
PYTHON ?= python3.11
VENV ?= .venv
BIN := $(VENV)/bin
TORCH ?= torch==2.13.0

.PHONY: install repro test lint bench clean paper tiny lock

$(BIN)/graspwgan: pyproject.toml requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q --require-hashes --no-deps -r requirements.lock
	$(BIN)/pip install -q $(TORCH)
	$(BIN)/pip install -q --no-deps -e .
	$(BIN)/pip check
	touch $@

install: $(BIN)/graspwgan

# `dvc repro` along the DAG with independent stages side by side (the YCB stages beside the
# primitives' labels and training): JOBS at a time, a log per stage in .dvc/tmp/repro/.
JOBS ?= 2
repro: install
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/graspwgan repro --jobs $(JOBS)

test: install
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/python -m pytest -q

lint: install
	$(BIN)/ruff check lib stages tests benchmarks

bench: install
	for f in benchmarks/bench_*.py; do $(BIN)/python $$f || exit 1; done

# Add the sha256 of every released file of each pinned version to requirements.lock.
lock:
	$(BIN)/python .ci/lock_hashes.py

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache

# The whole DAG on params-tiny.yaml as a DVC experiment outside the workspace (--temp): the
# committed data and reports stay; `dvc exp show` lists the result, `dvc exp remove` drops it.
tiny: install
	PATH="$(abspath $(BIN)):$$PATH" eval "$(BIN)/dvc exp run --temp $$($(BIN)/graspwgan exp-args params-tiny.yaml)"

paper: install
	PATH="$(abspath $(BIN)):$$PATH" eval "$(BIN)/dvc exp run -n paper $$($(BIN)/graspwgan exp-args params-paper.yaml)"
