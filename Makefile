# Two entry points on a fresh machine: `make demo` and `make test`; each builds .venv itself.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test quick lint typecheck docs bench clean osmesa

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP) osmesa
	$(BIN)/jacomp demo -o jacomp-out

test: $(STAMP) lint typecheck docs osmesa
	$(BIN)/python -m pytest -q

# Fast feedback while developing: everything but the tests marked slow (simulations, gaits, CLI runs).
quick: $(STAMP)
	$(BIN)/python -m pytest -q -x -m "not slow"

# Offscreen rendering without a GPU (animations): Debian's OSMesa. Skipped where it cannot be
# installed; the commands that render then say so and go on.
osmesa:
	@if ! ldconfig -p 2>/dev/null | grep -q libOSMesa; then \
	  if command -v apt-get >/dev/null 2>&1 && [ "$$(id -u)" = 0 ]; then \
	    echo "installing libosmesa6 for offscreen rendering"; \
	    export DEBIAN_FRONTEND=noninteractive; \
	    apt-get install -y -qq libosmesa6 >/dev/null 2>&1 || \
	      { apt-get update -qq >/dev/null 2>&1 && apt-get install -y -qq libosmesa6 >/dev/null 2>&1; } || \
	      echo "could not install libosmesa6: animations will be skipped"; \
	  else echo "libosmesa6 is missing and cannot be installed here: animations will be skipped"; fi; \
	fi

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/ruff format --check src tests benchmarks examples

typecheck: $(STAMP)
	$(BIN)/mypy

# The API site from the docstrings (mkdocs.yml), warnings as errors, into site/.
docs: $(STAMP)
	$(BIN)/mkdocs build --strict --quiet

bench: $(STAMP)
	$(BIN)/python benchmarks/step.py

clean:
	rm -rf $(VENV) jacomp-out build site src/*.egg-info
