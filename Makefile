# Two entry points for a fresh machine: `make results` and `make test`.
PY      ?= python3
VENV    ?= .venv
BIN     := $(VENV)/bin
CORES   ?= 2
STAMP   := $(VENV)/.installed

.PHONY: venv results test lint bench clean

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

test: $(STAMP)
	ruff check .
	snakemake --lint
	python -m pytest -q

bench: $(STAMP)
	for b in benchmarks/*.py; do python $$b || exit 1; done

clean:
	rm -rf results .snakemake
