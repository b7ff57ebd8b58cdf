# The two set-up commands (see README): `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# The browser the page tests drive (through Playwright): Debian's Chromium, as a prebuilt download
# cannot be fetched here.
CHROMIUM := /usr/bin/chromium

.PHONY: demo test lint types unit example clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev,ray]'
	touch $(STAMP)

## Install everything and run the main job on the bundled example (no API key needed).
demo: $(STAMP)
	$(BIN)/roboasm run examples/skateboard_truck --task "Assemble the skateboard truck"

## Install everything and run the whole test suite: lint, format, types, tests.
test: $(STAMP) $(CHROMIUM) lint types unit

$(CHROMIUM):
	apt-get install -y --no-install-recommends chromium \
	  || (apt-get update && apt-get install -y --no-install-recommends chromium)

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/ruff format --check src tests benchmarks examples

types: $(STAMP)
	$(BIN)/mypy

unit: $(STAMP) $(CHROMIUM)
	$(BIN)/pytest -n 2 -q

## Regenerate the bundled designs, truck and pulley block (STEP, assembly.json, meshes, collision pieces).
example: $(STAMP)
	$(BIN)/python examples/skateboard_truck/make_truck.py
	$(BIN)/roboasm extract examples/skateboard_truck
	$(BIN)/python examples/pulley_block/make_pulley.py
	$(BIN)/roboasm extract examples/pulley_block

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
