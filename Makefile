# The two commands a fresh clone needs: `make figures` and `make test`.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: figures test venv bench notebooks docs clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,notebooks,distributed,envs,docs]"
	touch $(STAMP)

venv: $(STAMP)

figures: $(STAMP)
	$(BIN)/hydrotheory reproduce --out paper_figures

test: $(STAMP)
	$(BIN)/python -m pytest

notebooks: $(STAMP)
	$(BIN)/jupytext --quiet --to ipynb notebooks/*.py

docs: $(STAMP)
	$(BIN)/python -m sphinx -W --keep-going -q -b html -c docs . docs/_build/html -d docs/_build/doctrees

bench: $(STAMP)
	$(BIN)/python benchmarks/throughput.py

clean:
	rm -rf $(VENV) .pytest_cache
