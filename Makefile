# The two commands of the README. Each sets everything up first (scripts/setup.sh is idempotent).
.PHONY: experiment test setup

PY := .venv/bin/python
PYTEST_ARGS ?=

experiment: setup
	$(PY) -m artplan_ros experiment

test: setup
	$(PY) -m pytest $(PYTEST_ARGS)

setup:
	@bash scripts/setup.sh
