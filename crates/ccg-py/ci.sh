#!/usr/bin/env bash
# The Python package, as a user gets it: a fresh venv, maturin, numpy,
# pytest and mypy from PyPI, the wheel built (`maturin build --release`,
# linted by clippy on the way) and pip-installed, then the pytest suite, the
# type stubs against the compiled module (mypy's stubtest) and the Fig. 3
# example, all on the installed wheel. Run from anywhere:
# `bash crates/ccg-py/ci.sh`.
#
# The crate is its own workspace (an extension module does not link under
# `cargo test`); it builds in target/py of the repository, and the venv is
# target/py-ci-venv (made anew on every run). Cold on 2 cores: see
# docs/performance.md, "Python bindings".
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
export CARGO_TARGET_DIR="$root/target/py"
venv="$root/target/py-ci-venv"
python="${PYTHON:-python3}"

cargo fmt --manifest-path "$here/Cargo.toml" -- --check

rm -rf "$venv"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet maturin numpy pytest mypy

# Clippy lints the crate while the wheel is built: cargo runs clippy-driver
# as the compiler of the crate itself (RUSTC_WORKSPACE_WRAPPER, which is how
# `cargo clippy` works) and Cargo.toml denies warnings, so a lint fails the
# build. A separate `cargo clippy` would check every dependency again:
# 2 CPU-min cold, against 3 for the wheel itself.
clippy_driver="$(command -v clippy-driver)"
rm -rf "$CARGO_TARGET_DIR/wheels"
(cd "$here" && RUSTC_WORKSPACE_WRAPPER="$clippy_driver" "$venv/bin/maturin" build --release --quiet)
"$venv/bin/python" -m pip install --quiet "$CARGO_TARGET_DIR"/wheels/ccg_coopnav-*.whl

# From outside the source tree, so that `import ccg_coopnav` is the wheel.
cd "$CARGO_TARGET_DIR"
"$venv/bin/python" -m pytest "$here/tests" -q -p no:cacheprovider
"$venv/bin/python" -m mypy.stubtest ccg_coopnav --allowlist "$here/tests/stubtest-allowlist.txt"
"$venv/bin/python" "$here/examples/fig3.py" --no-plot
