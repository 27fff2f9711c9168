# Two commands do all the set-up: `make run` and `make test`.
# The virtual environment is (re)built whenever pyproject.toml is newer than it.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# make run's own folder, apart from the committed reproduction in results/paper/
OUT    ?= results/run

.PHONY: venv run test test-slow test-all lint typecheck reproduce bench bench-frontend clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/asvtraj plan scenarios/paper.yaml --objective both --out $(OUT)

# The suite a newcomer waits for (minutes, both cores), then the slow tier: the 100 random
# maps, the Monte-Carlo trials and the brute-force checks. CI runs both (make test-all).
test: $(STAMP)
	$(BIN)/python -m pytest -m "not slow" -n auto

test-slow: $(STAMP)
	$(BIN)/python -m pytest -m slow -n auto

test-all: test test-slow

lint: $(STAMP)
	$(BIN)/ruff check asvtraj tests

# mypy in strict mode on the package, as configured in pyproject.toml ([tool.mypy]).
typecheck: $(STAMP)
	$(BIN)/mypy

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .mypy_cache

bench-frontend: $(STAMP)
	$(BIN)/pip install --quiet -e '.[dev,bench]'
	$(BIN)/python bench/frontend.py

# Every benchmark, each writing results/bench/<name>.md (about 110 minutes on 2 cores).
bench: bench-frontend
	$(BIN)/python bench/backend.py
	$(BIN)/python bench/endtoend.py
	$(BIN)/python bench/scaling.py
	$(BIN)/python bench/scale.py
	$(BIN)/python bench/safety.py
	$(BIN)/python bench/drag.py
	$(BIN)/python bench/traffic.py
	$(BIN)/python bench/verify.py
	$(BIN)/python bench/frontend_water.py

reproduce: $(STAMP)
	rm -rf results/paper
	$(BIN)/asvtraj compare --out results/paper
