#!/usr/bin/env bash
# Everything `make test` runs: ruff, mypy (strict on the ROS-free cores), pytest over tests/ and each package's tests,
# in parallel processes (pytest-xdist, one per core; idle workers steal queued tests; DDS tests take their own domain
# ids through domain_coordinator), each worker's numeric libraries on one thread. Two workers per core were faster
# on a warm tree (pytest 247 s against 392 s on this 2-core machine, at 3481671) but on a fresh clone, where every
# process first builds its caches, a node's configure then outlasted its test's 60 s (c62585f): one per core.
# `--check` (`make check`): the same lint and types, and the packages' unit tests without the slow and DDS ones
# (development, about a minute).
# Expects scripts/env.sh to be sourced (the Makefile does it).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
workers="${MULTISCOPE_TEST_WORKERS:-$(nproc)}"
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
echo "== ruff"
ruff check .
ruff format --check .
echo "== mypy"
mypy
echo "== pytest"
if [ "${1:-}" = "--check" ]; then
  shift
  exec python3 -m pytest -n "$workers" --dist worksteal -m "not slow and not ros" -rsx \
    src/multiscope_estimator/test src/panda_sim_bridge/test src/calibration/test \
    tests/test_layers.py tests/test_docs.py tests/test_isolation.py tests/test_package_manifests.py "$@"
fi
python3 -m pytest -n "$workers" --dist worksteal --durations=15 -rsx "$@"
