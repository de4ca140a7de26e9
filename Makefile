# geardyn: `make install` sets up a local virtual environment (.venv) with the
# package built from source; `make demo` runs the main job; `make test` runs
# every test. Each target installs what it needs.

PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.geardyn-built
SOURCES := $(shell find crates python -name '*.rs' -o -name '*.py' -o -name 'Cargo.toml') Cargo.toml pyproject.toml
DEMO_OUT ?= demo

.PHONY: install demo reproduce-full test test-rust test-python bench clean

install: $(STAMP)

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): $(PY) $(SOURCES)
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

demo: install
	$(VENV)/bin/geardyn reproduce --quick --out $(DEMO_OUT)
	@echo "report: $(DEMO_OUT)/report.html (figures fig4.png ... fig12.png, data in $(DEMO_OUT)/data)"

reproduce-full: install
	$(VENV)/bin/geardyn reproduce --out reproduction

test: test-rust test-python

test-rust:
	cargo test --workspace --exclude geardyn-py --quiet

test-python: install
	$(PY) -m pytest -q

bench: install
	$(PY) benchmarks/run.py

clean:
	rm -rf $(VENV) target $(DEMO_OUT)
