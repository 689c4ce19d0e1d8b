# Set-up and main entry points. Everything runs inside a local virtual environment (.venv).
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
OUT    ?= out/demo
PYTEST_ARGS ?=
# test processes (pytest-xdist): one per core; PYTEST_JOBS=0 runs the tests in this process
PYTEST_JOBS ?= auto

.PHONY: demo test test-quick lint bench notebooks book clean-venv

$(STAMP): pyproject.toml setup.py amoeba_bullet/_raycast.c planner/_astar.c csrc/buffers.h
	PYTHON=$(PYTHON) bash scripts/system-deps.sh
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/amoeba-bullet demo --out $(OUT)

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -n $(PYTEST_JOBS) $(PYTEST_ARGS)

test-quick: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -n $(PYTEST_JOBS) -m "not slow" $(PYTEST_ARGS)

lint: $(STAMP)
	$(BIN)/ruff check .

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

# write every notebooks/NN_*.ipynb from its .py, execute it and store its outputs
notebooks: $(STAMP)
	$(BIN)/python notebooks/book.py execute

# the book: READMEs + executed notebooks as a static site in out/book/site (mkdocs)
book: $(STAMP)
	$(BIN)/python notebooks/book.py build --out out/book

clean-venv:
	rm -rf $(VENV)
