# housewire: `make demo` runs the main job on the built-in synthetic plans,
# `make test` runs the tests. Each installs first, into .venv, if needed.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# The exact torch pin lives here, not in pyproject.toml (users bring their own CUDA build).
TORCH_PIN := torch==2.13.0
STAMP := $(VENV)/.installed

.PHONY: install demo test docs bench table1 mutants clean

install: $(STAMP)

$(STAMP): pyproject.toml Makefile
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip 'setuptools>=68' wheel
	$(BIN)/python -m pip install -q --no-compile $(TORCH_PIN)
	$(BIN)/python -m pip install -q --no-compile --no-build-isolation -e '.[test]'
	@# pip compiles each file in turn; compileall on every core writes the same bytecode in half the time
	@# (a file it cannot compile, as pip, is skipped: -qq)
	$(BIN)/python -m compileall -qq -j 0 $(VENV)/lib || true
	touch $(STAMP)

# make demo: every stage on 200 synthetic plans in minutes, ending on the shipped checkpoints' houses
# (demo/shipped.png) and bench table; a second run reuses what the first made (DEMO_* settings: scripts/demo.sh)
demo: install
	bash scripts/demo.sh

# make table1 [DATASET=demo/dataset]: train, sample and bench the three models, then the table
# (scripts/table1.sh; with the tiny presets a proof of the pipeline, not a result)
DATASET ?= demo/dataset
table1: install
	bash scripts/table1.sh $(DATASET)

# make docs: the documentation site into site/ (strict: a broken link or a missing API name fails)
docs: install
	NO_MKDOCS_2_WARNING=1 $(BIN)/python -m mkdocs build --strict -d site

test: install
	$(BIN)/python -m pytest -q

# make mutants: mutation testing (mutmut, the dev extra) of the modules whose numbers users publish, against
# their tests ([tool.mutmut] in pyproject.toml); not in CI. Prints killed / survived per module (docs/testing.md).
mutants: install
	BIN=$(BIN) bash scripts/mutants.sh

clean:
	rm -rf $(VENV) demo table1 mutants mutants.log site
