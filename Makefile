# Quick start: `make run` runs the default mission headless, `make test` runs the test suite.
# Both create .venv when it is missing (torch's CPU build first, then the package).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test lint bench guard guard-record clean

$(STAMP): pyproject.toml
	test -d $(VENV) || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet torch==2.13.0
	$(BIN)/pip install --quiet -e '.[dev,ray]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/executive run missions/machine_shop.yaml

test: $(STAMP)
	$(BIN)/ruff check executive tests guard
	$(BIN)/lint-imports
	$(BIN)/pytest

bench: $(STAMP)
	$(BIN)/executive world imprecision --trials 49 --workers 2
	$(BIN)/executive world noise
	$(BIN)/executive world speed
	$(BIN)/executive bench declutter missions/machine_shop.yaml --seeds 1-5 --workers 2
	$(BIN)/executive bench grasp --policies dexnet_mm,dexnet4,pca --attempts 5 --workers 2
	$(BIN)/executive grasp agreement --heaps 16 --grasps 8 --workers 2

# The behaviour guard (guard/run.py): structural changes leave every case's outputs as recorded.
# About 45 minutes on 2 cores.
guard: $(STAMP)
	$(BIN)/python guard/run.py

guard-record: $(STAMP)
	$(BIN)/python guard/run.py --record

clean:
	rm -rf $(VENV) build *.egg-info
