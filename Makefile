# plev — see README.md.  Everything runs from a local virtual environment.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin

.PHONY: install demo lint test bench bench-ipc bench-compare dist fuzz constraints clean

install: $(VENV)/.installed

# the exact versions of constraints.txt (make constraints regenerates it); every extra, for the tests
$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -c constraints.txt -e '.[test,sim,plots]'
	mkdir -p $(VENV)/mypy-path && ln -sfn "$(CURDIR)/sim" $(VENV)/mypy-path/plev_sim  # mypy sees sim/ as plev_sim
	touch $@

demo: install
	$(BIN)/plev evaluate --problem door --metric parallel

# ruff and mypy with 0 errors (their settings: pyproject.toml), then the suite on every core
lint: install
	$(BIN)/ruff check
	$(BIN)/mypy

# with bytecode caching on, whatever the environment says (PYTHONDONTWRITEBYTECODE=1 on this machine and
# CI's): else every plev process a test starts compiles plev_cli anew, 0.5 s of CPU each
test: lint
	env -u PYTHONDONTWRITEBYTECODE $(BIN)/python -m pytest -n auto

# a wheel and an sdist in dist/ (the data folders travel as package data: pyproject.toml)
dist: install
	rm -rf dist build
	$(BIN)/python -m pip wheel --quiet --no-deps -w dist .
	$(BIN)/python -c "from setuptools import build_meta; build_meta.build_sdist('dist')"
	rm -rf build

bench: install
	$(BIN)/python bench/bench_startup.py
	$(BIN)/python bench/bench_planner.py
	$(BIN)/python bench/bench_sim.py
	$(BIN)/python bench/bench_bnb.py
	$(BIN)/python bench/bench_optimise.py
	$(BIN)/python bench/bench_learn.py
	$(BIN)/python bench/bench_tidyup.py
	$(BIN)/python bench/bench_import.py

# the IPC 2020 HTN total-order set beside HyperTensioN (HYPERTENSION=DIR: a git copy of it); the whole set
# at the 60 s cap takes hours, so it is not part of `make bench`: SAMPLE=K runs K problems per domain
bench-ipc: install
	$(BIN)/python bench/bench_ipc.py $(if $(SAMPLE),--sample $(SAMPLE)) $(if $(CAP),--cap $(CAP))

# the planner of this tree beside BASE's (a commit or a tree), interleaved in one run: make bench-compare BASE=main
BASE ?= main
bench-compare: install
	$(BIN)/python bench/compare.py $(BASE) $(COMPARE_ARGS)

fuzz: install  # the long fuzz run, 10,000 cases by default (docs/fuzz.md); e.g. make fuzz FUZZ_ARGS='--cases 50000 --jobs 2'; generated domains as plev processes: FUZZ_ARGS='--generated --stop-by 1800', forked from one import: FUZZ_ARGS='--generated --fork --json fuzz.json'
	PYTHONPATH=tests $(BIN)/python -m fuzz.run $(FUZZ_ARGS)

# constraints.txt afresh from pyproject.toml's ranges, for every Python named (tools/constraints.py)
CONSTRAINT_PYTHONS ?= python3.10 python3.11 python3.12 python3.13
constraints: install
	$(BIN)/python tools/constraints.py $(CONSTRAINT_PYTHONS)

clean:
	rm -rf $(VENV) build dist *.egg-info
