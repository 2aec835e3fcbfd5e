# `make study` and `make test` work from a fresh clone: they create .venv first.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
# tiny until the calibrated quartz-schist study lands: with Table 3 as published a
# quick run takes about 30 min on 2 cores
RESOLUTION ?= tiny
STAMP := $(VENV)/.installed

.PHONY: study test test-slow bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

study: $(STAMP)
	$(PY) -m pipeline run studies/quartz_schist.py --resolution $(RESOLUTION)

test: $(STAMP)
	$(PY) -m pytest -q

test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow

bench: $(STAMP)
	$(PY) benchmarks/throughput.py

clean:
	rm -rf $(VENV) .pytest_cache
