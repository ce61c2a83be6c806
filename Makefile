# plev — see README.md.  Everything runs from a local virtual environment.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin

.PHONY: install demo test bench dist fuzz clean

install: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

demo: install
	$(BIN)/plev evaluate --problem door --metric parallel

test: install
	$(BIN)/python -m pytest

# a wheel and an sdist in dist/ (the data folders travel as package data: pyproject.toml)
dist: install
	rm -rf dist build
	$(BIN)/python -m pip wheel --quiet --no-deps -w dist .
	$(BIN)/python -c "from setuptools import build_meta; build_meta.build_sdist('dist')"
	rm -rf build

bench: install
	$(BIN)/python bench/bench_planner.py
	$(BIN)/python bench/bench_sim.py
	$(BIN)/python bench/bench_bnb.py
	$(BIN)/python bench/bench_optimise.py
	$(BIN)/python bench/bench_learn.py

fuzz: install  # the long fuzz run, 10,000 cases by default (docs/fuzz.md); e.g. make fuzz FUZZ_ARGS='--cases 50000 --jobs 2'
	PYTHONPATH=tests $(BIN)/python -m fuzz.run $(FUZZ_ARGS)

clean:
	rm -rf $(VENV) build dist *.egg-info
