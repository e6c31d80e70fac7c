#!/usr/bin/env bash
# Everything `make test` runs: ruff, mypy (strict on the ROS-free cores), pytest over tests/ and each package's tests,
# in parallel processes (pytest-xdist, one per core; a module's tests stay in one process, so its shared fixtures
# are built once; DDS tests take their own domain ids through domain_coordinator). `--check` (`make check`): the
# same lint and types, and the packages' unit tests without the slow and DDS ones (development, about a minute).
# Expects scripts/env.sh to be sourced (the Makefile does it).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
workers="${MULTISCOPE_TEST_WORKERS:-$(nproc)}"
echo "== ruff"
ruff check .
ruff format --check .
echo "== mypy"
mypy
echo "== pytest"
if [ "${1:-}" = "--check" ]; then
  shift
  exec python3 -m pytest -n "$workers" --dist loadfile -m "not slow and not ros" -rsx \
    src/multiscope_estimator/test src/panda_sim_bridge/test src/calibration/test \
    tests/test_layers.py tests/test_docs.py tests/test_isolation.py tests/test_package_manifests.py "$@"
fi
python3 -m pytest -n "$workers" --dist loadfile --durations=15 -rsx "$@"
