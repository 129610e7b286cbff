# The two commands a fresh clone needs: `make figures` and `make test`.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: figures test test-all venv kernels rl bench notebooks docs clean

EXTRAS := test,notebooks,distributed,envs,docs

# uv installs the same requirements in about 20 s where pip takes about a minute (it resolves and
# links wheels in parallel); bytecode is compiled at install, as pip does, so that the test
# workers do not each compile it on their first imports.  pip is the fallback wherever uv cannot
# be had or fails.
$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip uv
	$(BIN)/python -m uv pip install --quiet --compile-bytecode --python $(BIN)/python -e ".[$(EXTRAS)]" \
	  || $(BIN)/python -m pip install --quiet -e ".[$(EXTRAS)]"
	touch $(STAMP)

venv: $(STAMP)

# One process compiles the kernels into numba's cache; the workers that follow load them.
kernels: $(STAMP)
	$(BIN)/python -m hydrotheory.commands.warm

figures: kernels
	$(BIN)/hydrotheory reproduce --out paper_figures

# The fast tier on every core (physics, symbolic, properties, goldens, command-line errors);
# test-all adds the slow tier (pipelines, docs, notebooks, interruptions), as CI runs it.
test: kernels
	$(BIN)/python -m pytest -m "not slow" -n auto

test-all: kernels rl
	$(BIN)/python -m pytest -n auto

# Stable-Baselines3 and PyTorch (several GB) for notebooks/ppo_pursuer.py; not in the venv's base
# install.  pip, not uv: pip reads the machine's own configuration (local wheels of PyTorch).
rl: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[rl]"

# Each script's .ipynb goes to notebooks/ipynb/ (its pairing, notebooks/jupytext.toml), so Jupyter lists it once.
notebooks: $(STAMP)
	$(BIN)/jupytext --quiet --to ipynb//ipynb notebooks/*.py

docs: $(STAMP)
	$(BIN)/python -m sphinx -W --keep-going -q -b html -c docs . docs/_build/html -d docs/_build/doctrees

bench: $(STAMP)
	$(BIN)/python benchmarks/throughput.py

clean:
	rm -rf $(VENV) .pytest_cache
