# Two entry points on a fresh machine: `make demo` and `make test`; each builds .venv itself.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# the C++ core (cpp/, docs/core.md): its build directory, kept between installs, holds the C++ tests
CORE_BUILD := cpp/build/core
CORE_SOURCES := cpp/pyproject.toml cpp/CMakeLists.txt $(shell find cpp/cmake cpp/include cpp/src cpp/bindings \
  cpp/python cpp/tests cpp/benchmarks cpp/examples -type f -not -name '*.pyc' 2>/dev/null)

.PHONY: demo test quick lint typecheck docs bench clean osmesa

$(STAMP): pyproject.toml $(CORE_SOURCES)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	@# the core builds against the Pinocchio wheel of this environment: no build isolation
	$(BIN)/python -m pip install --quiet nanobind scikit-build-core cmake ninja cmeel-eigen
	$(BIN)/python -m pip install --quiet --no-build-isolation ./cpp
	touch $(STAMP)

demo: $(STAMP) osmesa
	$(BIN)/jacomp demo -o jacomp-out

test: $(STAMP) lint typecheck docs osmesa
	$(BIN)/python -m pytest -q
	$(BIN)/ctest --test-dir $(CORE_BUILD) --output-on-failure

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
	$(BIN)/ruff check src tests benchmarks examples cpp/python cpp/examples
	$(BIN)/ruff format --check src tests benchmarks examples cpp/python cpp/examples

typecheck: $(STAMP)
	$(BIN)/mypy

# The API site from the docstrings (mkdocs.yml), warnings as errors, into site/.
docs: $(STAMP)
	$(BIN)/mkdocs build --strict --quiet

bench: $(STAMP)
	@# Pink, the benchmark's baseline (the bench extra), once
	$(BIN)/python -c 'import pink, qpsolvers' 2>/dev/null || $(BIN)/python -m pip install --quiet -e '.[bench]'
	$(BIN)/python benchmarks/step.py

clean:
	rm -rf $(VENV) jacomp-out build site src/*.egg-info cpp/build
