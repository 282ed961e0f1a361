# auranav: one virtual environment in .venv, rebuilt when pyproject.toml changes.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp

.PHONY: setup demo test bench lint clean

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "auranav needs Python 3.11 or newer, found " + sys.version.split()[0])'
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	@touch $(STAMP)

setup: $(STAMP)

## The main job: the Assembly Line demo, written to out/ (summary, video, log, plots, MCAP recording).
demo: $(STAMP)
	@mkdir -p out
	$(VENV)/bin/auranav run default --video out/demo.gif --log out --plots out/plots --record out/demo.mcap --json > out/summary.json
	$(PY) -c 'import json; from auranav.scenario.summary import print_table; print_table(json.load(open("out/summary.json")))'

## The whole test suite.
test: $(STAMP)
	$(PY) -m pytest

## Benchmarks (targets beside their figures, ratios against a baseline checkout measured in the
## same run; exit 1 on a missed target). BENCH_ARGS="--full --baseline PATH" for the long rows.
bench: $(STAMP)
	$(PY) bench/run_all.py $(BENCH_ARGS)

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests bench
	$(VENV)/bin/mypy src/auranav

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache
