# Only python3 is assumed: every target creates .venv when missing and installs simba into it.
# `make demo` installs the runtime dependencies only; `make test` adds the test extra, the oracles the
# tests cross-check against (Spot, OMPL) and the Dask extra whose scale-out path the tests exercise.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
RUNTIME := $(VENV)/.installed-runtime
TESTING := $(VENV)/.installed-test

.PHONY: demo test test-portable test-all lint schema clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(RUNTIME): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e .
	touch $(RUNTIME)

$(TESTING): $(RUNTIME) pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test,oracles,dask]"
	touch $(TESTING)

demo: $(RUNTIME)
	$(BIN)/simba validate problems/*.yaml problems/suite/*.yaml
	$(BIN)/simba plan problems/underwater.yaml --formula phi2 --seed 0 -o out/plan.json --tree out/tree.json
	$(BIN)/simba check problems/underwater.yaml out/plan.json --monte-carlo 2000
	$(BIN)/simba plot problems/underwater.yaml out/plan.json --tree out/tree.json -o out/plan.png

NUMERICS := $(BIN)/python -c "from simba_cli.bench.machine import machine_info, numerics_line; \
	print('numerics:', numerics_line(machine_info()))"

test: $(TESTING)
	$(NUMERICS)
	$(BIN)/python -m pytest -q

# The default suite again with numpy's dispatched SIMD targets disabled and an older OpenBLAS core
# (tests/reduced_kernels.py), so that a test whose floats only match on this CPU fails here first.
test-portable: $(TESTING)
	eval "$$($(BIN)/python tests/reduced_kernels.py)" && $(NUMERICS) && $(BIN)/python -m pytest -q

test-all: $(TESTING)
	$(BIN)/python -m pytest -q -m ""

lint: $(TESTING)
	$(BIN)/ruff check simba_cli tests benchmarks
	$(BIN)/ruff format --check simba_cli tests benchmarks
	$(BIN)/mypy

schema: $(RUNTIME)
	$(BIN)/simba schema -o schemas/problem.schema.json

clean:
	rm -rf $(VENV) out build dist *.egg-info .pytest_cache .hypothesis
