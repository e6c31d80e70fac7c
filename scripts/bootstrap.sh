#!/usr/bin/env bash
# Idempotent bootstrap used by `make demo`, `make test` and ./multiscope:
#   1. .venv with CPython 3.11 and the exact pins of requirements.lock (ROS 2 Jazzy wheels included),
#   2. the wheels' CMake include paths rewritten (scripts/fix_ros_wheel_cmake.py),
#   3. `colcon build` of src/ (settings in colcon.meta); the fallbacks src/tf2_msgs and src/control_msgs only where
#      the environment has no such package.
# Each step is skipped when the stamp of its inputs is unchanged, so a second run takes well under a second.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
VENV="$ROOT/.venv"
QUIET="${MULTISCOPE_BOOTSTRAP_QUIET:-0}"
say() { [ "$QUIET" = 1 ] || echo "bootstrap: $*" >&2; }

find_python() {
  for cand in "${PYTHON:-}" python3.11 python3; do
    [ -n "$cand" ] || continue
    if command -v "$cand" >/dev/null 2>&1 &&
       "$cand" -c 'import sys; raise SystemExit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
      echo "$cand"; return 0
    fi
  done
  echo "bootstrap: CPython 3.11 is required (set PYTHON=/path/to/python3.11)" >&2
  return 1
}

hash_of() { sha256sum "$@" | sha256sum | cut -d' ' -f1; }

# --- 1+2: the venv -----------------------------------------------------------------------------
venv_stamp="$(hash_of requirements.lock scripts/fix_ros_wheel_cmake.py)"
if [ "$(cat "$VENV/.multiscope-stamp" 2>/dev/null || true)" != "$venv_stamp" ]; then
  t0=$(date +%s)
  if [ ! -x "$VENV/bin/python3" ]; then
    py="$(find_python)"
    say "creating $VENV with $py"
    "$py" -m venv "$VENV"
  fi
  say "installing requirements.lock (first run: about a minute)"
  # --no-compile: bytecode is written at first import instead, for the modules a run imports, not every file
  "$VENV/bin/python3" -m pip install --quiet --disable-pip-version-check --no-compile -r requirements.lock
  "$VENV/bin/python3" scripts/fix_ros_wheel_cmake.py >&2
  echo "$venv_stamp" > "$VENV/.multiscope-stamp"
  rm -f "$ROOT/install/.multiscope-stamp"   # a new venv invalidates the build
  say "venv ready in $(( $(date +%s) - t0 )) s"
fi

# --- 3: colcon build ----------------------------------------------------------------------------
# The python packages are symlink-installed, so module code (src/<pkg>/<module>/**.py) and tests are live without a
# rebuild; only package metadata, interfaces, resources and config files are build inputs.
build_inputs() {
  { git ls-files -co --exclude-standard -- src colcon.meta 2>/dev/null ||
    find src colcon.meta -type f -not -path '*/__pycache__/*'; } |
    awk -F/ '!($NF ~ /\.py$/ && NF >= 4)' | LC_ALL=C sort
}
# tf2_msgs (the type of /tf) and control_msgs (FollowJointTrajectory): the PyPI wheels lack them; a system ROS install
# or a franka_ros2 workspace has them and must not be shadowed. Look in every prefix but this workspace's own install
# space (each fallback's CMakeLists.txt also builds nothing where another prefix has it: src/cmake/skip_if_provided).
provided_elsewhere() {
  local prefix
  for prefix in "$VENV" ${AMENT_PREFIX_PATH:+${AMENT_PREFIX_PATH//:/ }}; do
    case "$prefix" in "$ROOT/install"*) continue ;; esac
    [ -f "$prefix/share/$1/package.xml" ] && return 0
  done
  return 1
}
skip=()
for fallback in tf2_msgs control_msgs; do
  if provided_elsewhere "$fallback"; then
    skip+=(--packages-skip "$fallback")
    rm -rf "${ROOT:?}/install/$fallback" "${ROOT:?}/build/$fallback"
  fi
done
build_stamp="$( { echo "$venv_stamp ${skip[*]:-}"; build_inputs | while read -r f; do [ -f "$f" ] && sha256sum "$f"; done; } | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$ROOT/install/.multiscope-stamp" 2>/dev/null || true)" != "$build_stamp" ]; then
  t0=$(date +%s)
  say "colcon build"
  # shellcheck disable=SC1091
  . "$ROOT/scripts/env.sh"
  log="$ROOT/log/bootstrap-colcon.txt"
  mkdir -p "$ROOT/log"
  if ! colcon build --symlink-install ${skip[@]+"${skip[@]}"} --event-handlers console_cohesion- summary+ >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    echo "bootstrap: colcon build failed (full log: $log)" >&2
    exit 1
  fi
  echo "$build_stamp" > "$ROOT/install/.multiscope-stamp"
  say "workspace built in $(( $(date +%s) - t0 )) s"
fi
