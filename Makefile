# periodic_flight: set-up and main jobs. Everything runs inside .venv, created on first use.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: demo test bench validate docs lint clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test,docs,dev]"
	touch $(STAMP)

demo: $(STAMP)
	MPLBACKEND=Agg $(PY) examples/mathieu_floquet.py --out out/demo
	MPLBACKEND=Agg $(PY) examples/forced_duffing_orbit.py --out out/demo
	MPLBACKEND=Agg $(VENV)/bin/periodic-flight analyze dronefly --out out/demo/dronefly
	MPLBACKEND=Agg $(VENV)/bin/periodic-flight analyze hawkmoth --out out/demo/hawkmoth
	@echo "figures in out/demo/; reports: out/demo/dronefly/report.md, out/demo/hawkmoth/report.md"

test: $(STAMP)
	OPENBLAS_NUM_THREADS=1 MPLBACKEND=Agg $(PY) -m pytest -q

bench: $(STAMP)
	OPENBLAS_NUM_THREADS=1 MPLBACKEND=Agg $(PY) benchmarks/run.py --json out/bench/rows.json

# the CFD validation cases (about 20 minutes on 2 cores); the same cases as `pytest -m slow`
validate: $(STAMP)
	MPLBACKEND=Agg $(VENV)/bin/periodic-flight cfd validate all --json out/cfd/validation.json --out out/cfd

docs: $(STAMP)
	MPLBACKEND=Agg $(VENV)/bin/sphinx-build -W --keep-going -b html docs docs/_build/html

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests

clean:
	rm -rf docs/_build out .pytest_cache
