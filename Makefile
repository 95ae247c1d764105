# housewire: `make demo` runs the main job on the built-in synthetic plans,
# `make test` runs the tests. Each installs first, into .venv, if needed.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# The exact torch pin lives here, not in pyproject.toml (users bring their own CUDA build).
TORCH_PIN := torch==2.13.0
STAMP := $(VENV)/.installed
# The installer: uv (PyPI) resolves as pip does and installs the same versions, with its downloads and
# unpacking in parallel (a fresh install: docs/testing.md). It reads no pip configuration, so the folders
# where pip finds local wheels (this machine keeps its torch build in one) are handed to it.
UV_PIN := uv==0.13.15
FIND_LINKS = $(sort $(PIP_FIND_LINKS) $(shell $(PYTHON) -m pip config get global.find-links 2>/dev/null))
# Python writes each module's bytecode when it first imports it, in every command below: a machine that sets
# PYTHONDONTWRITEBYTECODE would compile every module again in each process (the tests start hundreds).
unexport PYTHONDONTWRITEBYTECODE

.PHONY: install demo test docs bench table1 mutants clean

install: $(STAMP)

$(STAMP): pyproject.toml Makefile
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q $(UV_PIN)
	$(BIN)/uv pip install -q --python $(BIN)/python $(foreach f,$(FIND_LINKS),--find-links $(f)) \
		$(TORCH_PIN) -e '.[test]'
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
