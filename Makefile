# The two commands of README.md. Both bootstrap whatever is missing (venv, pinned wheels, colcon build).
SHELL := /bin/bash
.DEFAULT_GOAL := help
ENV := source scripts/env.sh

.PHONY: help bootstrap demo test check colcon-test clean

help:
	@echo "make demo   run the main job on the simulated default"
	@echo "make test   run every test (ruff, mypy, pytest)"
	@echo "make check  for development: lint, types and the unit tests (no DDS, nothing slow), about a minute"

bootstrap:
	@scripts/bootstrap.sh

demo: bootstrap
	@./multiscope demo

test: bootstrap
	@$(ENV) && scripts/test.sh

check: bootstrap
	@$(ENV) && scripts/test.sh --check

colcon-test: bootstrap
	@$(ENV) && colcon test --event-handlers console_cohesion+ && colcon test-result --verbose

clean:
	rm -rf build install log
