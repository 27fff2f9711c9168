# Two commands do all the set-up: `make run` and `make test`.
# The virtual environment is (re)built whenever pyproject.toml is newer than it.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# make run's own folder, apart from the committed reproduction in results/paper/
OUT    ?= results/run

.PHONY: venv run test lint reproduce bench bench-frontend clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/asvtraj plan scenarios/paper.yaml --objective both --out $(OUT)

test: $(STAMP)
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check asvtraj tests

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache

bench-frontend: $(STAMP)
	$(BIN)/pip install --quiet -e '.[dev,bench]'
	$(BIN)/python bench/frontend.py

# Every benchmark, each writing results/bench/<name>.md (about 20 minutes on 2 cores).
bench: bench-frontend
	$(BIN)/python bench/backend.py
	$(BIN)/python bench/endtoend.py
	$(BIN)/python bench/scaling.py
	$(BIN)/python bench/scale.py
	$(BIN)/python bench/safety.py

reproduce: $(STAMP)
	rm -rf results/paper
	$(BIN)/asvtraj compare --out results/paper
