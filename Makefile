# gaitkit: `make run` and `make test` work on a fresh machine with only python3 and make.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
GAITKIT := $(VENV)/bin/gaitkit
STAMP := $(VENV)/.installed-stamp
OUT ?= build/run

.PHONY: run test lint bench clean

# One pip command for everything: the WebAssembly toolchains pin overlapping wasmtime ranges, and
# installing them separately would rebuild their caches.
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[dev]'
	@touch $(STAMP)

# Evolve a gait on the default robot, then show it next to the bundled example gaits.
run: $(STAMP)
	rm -rf $(OUT)/evolve
	$(GAITKIT) evolve --out $(OUT)/evolve
	$(GAITKIT) compare $(OUT)/evolve/best.json examples/gaits/*.json

lint: $(STAMP)
	$(VENV)/bin/ruff check .

test: lint
	$(PY) -m pytest

bench: $(STAMP)
	$(PY) bench/run.py

clean:
	rm -rf build .pytest_cache
