#!/usr/bin/env bash
# The Python package's tests: builds the wheel of python/ with maturin in the `ci` profile
# (the profile of the test build, so it reuses that build's compiled crates), installs it
# into the project's venv (scripts/python-env.sh) with maturin and pytest from PyPI, and runs
# python/tests against the `reentry` binary of the same build.
#
# Environment: REENTRY_CARGO_PROFILE (default ci), and those of scripts/python-env.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

profile="${REENTRY_CARGO_PROFILE:-ci}"
py="$(scripts/python-env.sh)"
bin_dir="$(dirname "$py")"
if ! "$py" -c 'import pytest' >/dev/null 2>&1 || [ ! -x "$bin_dir/maturin" ]; then
    echo "python-test: installing maturin and pytest" >&2
    "$py" -m pip install --quiet --disable-pip-version-check 'maturin>=1.5,<2' 'pytest>=7' >&2
fi

# The binary of the test build (`cargo test` builds it with the dev-dependencies' features; a
# plain `cargo build` would resolve other features and rebuild the crate graph): a no-op
# after scripts/test.sh's first stage.
cargo test --profile "$profile" --locked --no-run
target="${CARGO_TARGET_DIR:-$PWD/target}"
wheels="$target/wheels"
rm -rf "$wheels"
"$bin_dir/maturin" build --profile "$profile" --locked --manifest-path python/Cargo.toml \
    --out "$wheels"
"$py" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps \
    "$wheels"/reentry-*.whl

# test_install.py installs this wheel into a fresh venv, with its dependencies from PyPI.
REENTRY_WHEEL="$(ls "$wheels"/reentry-*.whl)" REENTRY_BIN="$target/$profile/reentry" \
    "$py" -m pytest -q python/tests "$@"
