#!/usr/bin/env bash
# The Python package's tests: makes a virtual environment, installs the package from this
# folder (`pip install ./python`, which builds the Rust library) with pytest, NumPy, Ray and
# matplotlib, and runs pytest on python/tests. Extra arguments go to pytest.
#
#   UAVPLAN_BIN   the uavplan binary the results are compared with (default: built here with
#                 cargo build --release)
#   UAVPLAN_VENV  the virtual environment (default: target/python-venv in the repository)
#   PYTHON        the interpreter that makes it (default: python3)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(dirname "$here")"
venv="${UAVPLAN_VENV:-$repo/target/python-venv}"
python="${PYTHON:-python3}"

if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check pytest numpy ray matplotlib
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$here"

if [ -z "${UAVPLAN_BIN:-}" ]; then
  (cd "$repo" && cargo build --release --quiet --bin uavplan)
  export UAVPLAN_BIN="$repo/target/release/uavplan"
fi
# Ray: no usage statistics sent anywhere
export RAY_USAGE_STATS_ENABLED=0
cd "$here"
exec "$venv/bin/pytest" -q -p no:cacheprovider tests "$@"
