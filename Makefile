# Every target runs inside .venv, which `make setup` creates once (and again only when
# pyproject.toml changes).
PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
LAYOUT ?= paper

.PHONY: setup demo test net net-edit bench clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	@touch $(STAMP)

demo: $(STAMP)
	$(PY) -m agents.demo

test: $(STAMP)
	$(PY) -m pytest -n 2 -q

net: $(STAMP)
	$(PY) -m networks.build --all

net-edit: $(STAMP)
	$(PY) -m networks.edit $(LAYOUT)

bench: $(STAMP)
	$(PY) -m sumo_env.bench --robots 4 20 160

clean:
	rm -rf networks/built reports/demo .pytest_cache
