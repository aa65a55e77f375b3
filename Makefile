# Two entry points for a fresh machine: `make results` and `make test` (the quick tier);
# `make test-all` runs every test (what CI runs).
PY      ?= python3
VENV    ?= .venv
BIN     := $(VENV)/bin
CORES   ?= 2
STAMP   := $(VENV)/.installed

.PHONY: venv results report test test-all lint bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[test]"
	touch $(STAMP)

venv: $(STAMP)

# Rules call `python -m ...`: put the environment first on PATH so they find our packages.
export PATH := $(abspath $(BIN)):$(PATH)

results: $(STAMP)
	snakemake --cores $(CORES) --workflow-profile workflow/profiles/default

# One HTML file with every figure, table and caption of the default run.
report: $(STAMP)
	snakemake --report results/report.html

# pytest-xdist: one worker per core; a shared set-up is made once for all (tests/conftest.py)
PYTEST  := python -m pytest -q -n $(CORES) --dist load

test: $(STAMP)
	ruff check .
	snakemake --lint
	$(PYTEST) -m "not slow"

test-all: $(STAMP)
	ruff check .
	snakemake --lint
	$(PYTEST)

bench: $(STAMP)
	for b in benchmarks/*.py; do python $$b || exit 1; done

clean:
	rm -rf results results-* .snakemake
