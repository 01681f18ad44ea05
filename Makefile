# Only python3 is assumed: every target creates .venv when missing and installs simba into it.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-all lint bench-smoke schema clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/simba validate problems/*.yaml
	$(BIN)/simba plan problems/underwater.yaml --formula phi2 --seed 0 -o out/plan.json --tree out/tree.json
	$(BIN)/simba check problems/underwater.yaml out/plan.json
	$(BIN)/simba plot problems/underwater.yaml out/plan.json --tree out/tree.json -o out/plan.png

test: $(STAMP)
	$(BIN)/python -m pytest -q

test-all: $(STAMP)
	$(BIN)/python -m pytest -q -m ""

lint: $(STAMP)
	$(BIN)/ruff check simba_cli tests benchmarks

schema: $(STAMP)
	$(BIN)/simba schema -o schemas/problem.schema.json

clean:
	rm -rf $(VENV) out build *.egg-info .pytest_cache .hypothesis
