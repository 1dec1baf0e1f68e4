# Two entry points: `make run` (the paper's case) and `make test`; each builds .venv by itself.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin

.PHONY: run test lint docs bench bench-quick clean browser

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.core: pyproject.toml setup.py src/serialdyn/_onestate.c | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.test: pyproject.toml setup.py src/serialdyn/_onestate.c | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[test,jit]'
	touch $(VENV)/.core $@

run: $(VENV)/.core
	$(BIN)/serialdyn ttr

lint: $(VENV)/.test
	$(BIN)/ruff check .

# The report's tests drive Debian's chromium (Playwright never downloads a browser here).
CHROMIUM := /usr/bin/chromium

browser:
	@if [ ! -x $(CHROMIUM) ]; then \
		echo "$(CHROMIUM) is missing: installing Debian's chromium for the browser tests"; \
		if [ "$$(id -u)" = 0 ]; then apt-get update && apt-get install -y chromium; \
		else echo "run as root: apt-get update && apt-get install -y chromium" >&2; exit 1; fi; \
	fi

test: lint browser
	$(BIN)/python -m pytest

docs: $(VENV)/.test
	$(BIN)/python -m sphinx -W --keep-going -q -b html docs build/docs

bench: $(VENV)/.test
	$(BIN)/python -m benchmarks.run

bench-quick: $(VENV)/.test
	$(BIN)/python -m benchmarks.run --quick

clean:
	rm -rf $(VENV) out build src/*.egg-info src/serialdyn/*.so
