# gaitkit: `make run` and `make test` work on a fresh machine with only python3 and make.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
GAITKIT := $(VENV)/bin/gaitkit
STAMP := $(VENV)/.installed-stamp
OUT ?= build/run

.PHONY: run test lint bench verilog clean

# One pip command for everything: the WebAssembly toolchains pin overlapping wasmtime ranges, and
# installing them separately would rebuild their caches.
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[dev]'
	@touch $(STAMP)

run: $(STAMP)
	$(GAITKIT) compare examples/gaits/*.json

lint: $(STAMP)
	$(VENV)/bin/ruff check .

test: lint
	$(PY) -m pytest

bench: $(STAMP)
	$(PY) bench/run.py

# The controller for the tripod gait on the bundled robot at 12 MHz (iCEBreaker/iCEstick), docs/hdl.md.
verilog: $(STAMP)
	$(GAITKIT) verilog examples/gaits/tripod.json --clock 12e6 -o build/gait_top.v

clean:
	rm -rf build .pytest_cache
