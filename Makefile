# Quick start: `make run` runs the default mission headless, `make test` runs the test suite.
# Both create .venv when it is missing (torch's CPU build first, then the package).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test lint bench bench-diagnosis bench-check guard guard-record fuzz soak clean

$(STAMP): pyproject.toml
	test -d $(VENV) || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet torch==2.13.0
	$(BIN)/pip install --quiet -e '.[dev,ray]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/executive run missions/machine_shop.yaml

# Two test processes (pytest-xdist), each test file whole in one of them (module fixtures are
# built once): about 8 minutes on 2 cores, against 14 in one process.
TEST_WORKERS ?= 2
test: $(STAMP)
	$(BIN)/ruff check executive tests guard
	$(BIN)/lint-imports
	$(BIN)/pytest -n $(TEST_WORKERS) --dist loadfile

bench: $(STAMP)
	$(BIN)/executive world imprecision --trials 49 --workers 2
	$(BIN)/executive world noise
	$(BIN)/executive world speed
	$(BIN)/executive bench declutter missions/machine_shop.yaml --seeds 1-5 --workers 2
	$(BIN)/executive bench grasp --policies dexnet_mm,dexnet4,pca --attempts 5 --workers 2
	$(BIN)/executive grasp agreement --heaps 16 --grasps 8 --workers 2
	$(MAKE) bench-diagnosis
	$(MAKE) bench-check

# The diagnosis's worked example (docs/diagnosis.md): three kinds of "real" data against one
# simulation of the hsr reality and one bank of every built-in candidate, both kept in
# DIAG_CACHE (keyed by the code version) and reused by the later diagnoses and bench-check.
# The bank takes about an hour on 2 cores the first time; the rest about 15 minutes.
DIAG_OUT := out/diagnosis
DIAG_CACHE := out/diagnosis-cache
DIAG_MISSION := examples/missions/three_objects.yaml
bench-diagnosis: $(STAMP)
	rm -rf $(DIAG_OUT)
	$(BIN)/executive collect $(DIAG_MISSION) --reality hsr \
		--reality examples/realities/head_tilt.yaml --trials 10 --out $(DIAG_OUT)/real_tilt --workers 2
	$(BIN)/executive collect $(DIAG_MISSION) --reality hsr \
		--reality examples/realities/worn_pads.yaml --trials 10 --out $(DIAG_OUT)/real_pads --workers 2
	$(BIN)/executive collect $(DIAG_MISSION) --reality hsr --trials 10 --seed 101 \
		--out $(DIAG_OUT)/real_null --workers 2
	for case in tilt pads null; do \
		EXECUTIVE_CACHE=$(DIAG_CACHE) $(BIN)/executive diagnose --real $(DIAG_OUT)/real_$$case \
			--mission $(DIAG_MISSION) --workers 2 --out $(DIAG_OUT)/report_$$case \
			|| exit 1; \
	done

# The diagnosis scored blind on data whose effect is withheld (docs/diagnosis.md), on the
# same bank as bench-diagnosis.
bench-check: $(STAMP)
	mkdir -p $(DIAG_OUT)
	EXECUTIVE_CACHE=$(DIAG_CACHE) $(BIN)/executive diagnose check --suite default --workers 2 \
		--out $(DIAG_OUT)/check.json

# The behaviour guard (guard/run.py): structural changes leave every case's outputs as recorded.
# About 45 minutes on 2 cores.
guard: $(STAMP)
	$(BIN)/python guard/run.py

guard-record: $(STAMP)
	$(BIN)/python guard/run.py --record

# Bad input, generated (tests/fuzz.py): damaged missions and reality files, bad flags for every
# command, bad depth and colour frames, run in-process; 0 tracebacks, each input under 5 s.
FUZZ_INPUTS ?= 10000
fuzz: $(STAMP)
	$(BIN)/python tests/fuzz.py --inputs $(FUZZ_INPUTS)

# Missions one after another in one process (tests/soak.py): RSS slope, temporary files and
# file descriptors left. About 15 minutes for 60 on 2 cores; not part of make test.
SOAK_MISSIONS ?= 60
soak: $(STAMP)
	$(BIN)/python tests/soak.py --missions $(SOAK_MISSIONS)

clean:
	rm -rf $(VENV) build *.egg-info
