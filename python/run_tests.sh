#!/usr/bin/env bash
# The Python package's tests: a virtual environment with the package installed as the README
# says (`pip install ./python`, which builds the Rust library with the maturin that pip fetches)
# and pytest, matplotlib and Ray, then pytest on python/tests. Extra arguments go to pytest.
#
# The environment is kept between runs: the test dependencies (Ray is large) are installed
# once per interpreter, the package again whenever its sources or the library's changed.
#
#   UAVPLAN_BIN       the uavplan binary the results are compared with (default: built here
#                     with cargo build --release)
#   UAVPLAN_VENV      the virtual environment (default: target/python-venv)
#   PYTHON            the interpreter that makes it (default: python3)
#   CARGO_TARGET_DIR  where the package's Rust part is built (default: target/python-build)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(dirname "$here")"
venv="${UAVPLAN_VENV:-$repo/target/python-venv}"
python="${PYTHON:-python3}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$repo/target/python-build}"
# what the tests need besides the package (NumPy, the package's own dependency, comes with it)
test_deps=(pytest matplotlib ray)

pip() { "$venv/bin/python" -m pip --disable-pip-version-check "$@"; }

# The package's build inputs: its own files and the library's sources and embedded data.
sources_hash() {
  (
    cd "$repo"
    find Cargo.toml Cargo.lock src scenarios assets \
      python/Cargo.toml python/Cargo.lock python/pyproject.toml python/README.md python/src \
      -type f -print0 | LC_ALL=C sort -z | xargs -0 sha256sum
  ) | sha256sum | cut -d' ' -f1
}

# a missing or broken environment (its interpreter gone) is made again
if ! "$venv/bin/python" -c "import sys" >/dev/null 2>&1; then
  rm -rf "$venv"
  "$python" -m venv "$venv"
fi
deps_key="$("$venv/bin/python" -c 'import sys; print(sys.version)') ${test_deps[*]}"
if [ "$(cat "$venv/.uavplan-test-deps" 2>/dev/null)" != "$deps_key" ]; then
  pip install --quiet "${test_deps[@]}"
  printf '%s' "$deps_key" >"$venv/.uavplan-test-deps"
fi
hash="$(sources_hash)"
if [ "$(cat "$venv/.uavplan-package" 2>/dev/null)" != "$hash" ]; then
  rm -f "$venv/.uavplan-package"
  echo "installing the package: pip install ./python (builds the Rust library)" >&2
  pip install --quiet --force-reinstall "$here"
  printf '%s' "$hash" >"$venv/.uavplan-package"
fi
# the package's declared dependencies are there (what pip check says of other packages is
# not this package's business)
if ! check="$(pip check 2>&1)" && grep -i '^uavplan ' <<<"$check" >&2; then
  exit 1
fi

if [ -z "${UAVPLAN_BIN:-}" ]; then
  (cd "$repo" && env -u CARGO_TARGET_DIR cargo build --release --quiet --bin uavplan)
  export UAVPLAN_BIN="$repo/target/release/uavplan"
fi
# Ray: no usage statistics sent anywhere
export RAY_USAGE_STATS_ENABLED=0
cd "$here"
# the pytest script, not `python -m pytest`, which would put this folder on sys.path
exec "$venv/bin/pytest" -q -p no:cacheprovider tests "$@"
