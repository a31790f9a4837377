# gaitkit: `make run` and `make test` work on a fresh machine with only python3 and make.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
GAITKIT := $(VENV)/bin/gaitkit
STAMP := $(VENV)/.installed-stamp
OUT ?= build/run

.PHONY: run test test-fast lint bench verilog clean bitstream-image bitstream verify-full-rate

# One pip command for everything: the WebAssembly toolchains pin overlapping wasmtime ranges, and
# installing them separately would rebuild their caches.
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[dev]'
	@touch $(STAMP)

# The whole pipeline on the bundled default robot: evolve a gait, compare and show it, compile its ROM image,
# simulate the HDL cycle-accurately against the model, verify the Verilog at the real clock in CXXRTL, build an
# iCEstick bitstream, walk it in the MuJoCo physics stand-in (and animate it), and write the HTML report, whose
# summary shows each step's result. Everything lands under $(OUT)/.
BEST = $(OUT)/evolve/best.json
run: $(STAMP)
	rm -rf $(OUT)
	$(GAITKIT) evolve --out $(OUT)/evolve
	$(GAITKIT) compare $(BEST) examples/gaits/*.json
	$(GAITKIT) show $(BEST)
	$(MAKE) --no-print-directory bitstream-image GAIT=$(BEST) IMAGE_DIR=$(OUT)/image
	$(GAITKIT) hdl-sim $(BEST) --activations 10
	$(GAITKIT) verify $(BEST) --activations 50 -o $(OUT)/verify.json
	$(GAITKIT) build $(BEST) --board icestick -o $(OUT)/bitstream-icestick
	$(GAITKIT) physics $(BEST) --animate $(OUT)/walk.gif --activations 100
	$(GAITKIT) report $(OUT)/evolve

lint: $(STAMP)
	$(VENV)/bin/ruff check .

test: lint
	$(PY) -m pytest

# A quick loop while editing: everything but the toolchain, install and killed-process tests (tests/conftest.py).
test-fast: $(STAMP)
	$(PY) -m pytest -m "not system"

# The ROM image of one gait in every format: make bitstream-image GAIT=best.json [RLE=1] [DEPTH=256]
GAIT ?= examples/gaits/tripod.json
IMAGE_DIR ?= build/image
DEPTH ?= 256
IMAGE_FLAGS = --depth $(DEPTH) $(if $(filter 1 yes true,$(RLE)),--rle)
bitstream-image: $(STAMP)
	@for format in hex bin ihex json; do \
		$(GAITKIT) compile $(GAIT) -o $(IMAGE_DIR)/gait.$$format $(IMAGE_FLAGS) || exit $$?; \
	done

# A bitstream for a real board with the YoWASP toolchain from PyPI:
#   make bitstream GAIT=best.json BOARD=icebreaker [ROBOT=robots/x.toml] [PROGRAM=1]
BOARD ?= icebreaker
BITSTREAM_DIR ?= build/bitstream-$(BOARD)
ROBOT_FLAG = $(if $(ROBOT),--robot $(ROBOT))
bitstream: $(STAMP)
	$(GAITKIT) build $(GAIT) $(ROBOT_FLAG) --board $(BOARD) -o $(BITSTREAM_DIR) $(if $(filter 1 yes true,$(PROGRAM)),--program)

# The controller's Verilog at the real 12 MHz clock in CXXRTL against the golden trace:
#   make verify-full-rate GAIT=best.json [ACTIVATIONS=300] [ROBOT=...]
ACTIVATIONS ?= 300
verify-full-rate: $(STAMP)
	$(GAITKIT) verify $(GAIT) $(ROBOT_FLAG) --full-rate --activations $(ACTIVATIONS)

bench: $(STAMP)
	$(PY) bench/run.py

# The controller for one gait on the bundled robot at 12 MHz (iCEBreaker/iCEstick): make verilog [GAIT=...]
verilog: $(STAMP)
	$(GAITKIT) verilog $(GAIT) --clock 12e6 -o build/gait_top.v

clean:
	rm -rf build .pytest_cache
