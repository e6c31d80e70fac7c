#!/usr/bin/env bash
# Everything `make test` runs: ruff, mypy (strict on the ROS-free cores), pytest over tests/ and each package's tests.
# Expects scripts/env.sh to be sourced (the Makefile does it).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
echo "== ruff"
ruff check .
ruff format --check .
echo "== mypy"
mypy
echo "== pytest"
python3 -m pytest --durations=15 -rsx "$@"
