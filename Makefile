# `make study` and `make test` work from a fresh clone: they create .venv first.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
# each resolution has its own calibration on the 0 deg lab data, saved in
# results/quartz_schist/ and reused (paper's warm-starts from quick's when redone),
# then the 105-test sweep
RESOLUTION ?= quick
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
