# emuscl -- two targets need only Python >= 3.11 and make:
#   make main   create .venv, install emuscl, run the paper's explosion example (Section 6.3)
#   make test   create .venv, install emuscl with the test and sweep extras, run pytest
# Both are idempotent: the venv is created once and reinstalled when pyproject.toml changes.

PYTHON ?= $(shell command -v python3.11 2>/dev/null || command -v python3 2>/dev/null)
VENV   ?= .venv
BIN    := $(VENV)/bin

.PHONY: main test clean-out

main: $(VENV)/.installed-main
	mkdir -p out
	$(BIN)/emuscl run examples/explosion_steel_water_gas.toml -o out/explosion.nc --plots out/explosion_plots

# The suite runs on TEST_WORKERS processes (pytest-xdist), each test file on one of them.
TEST_WORKERS ?= 2

test: $(VENV)/.installed-test
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile

$(BIN)/python:
	@test -n "$(PYTHON)" || { echo "emuscl needs python3.11 (or python3 >= 3.11) on PATH" >&2; exit 1; }
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "emuscl needs Python >= 3.11, found " + sys.version.split()[0] + ": run make PYTHON=/path/to/python3.11")'
	$(PYTHON) -m venv $(VENV)

$(VENV)/.installed-main: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -e ".[test,sweep]"
	touch $@

clean-out:
	rm -rf out
