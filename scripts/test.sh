#!/usr/bin/env bash
# The whole test suite, as CI runs it: the Rust workspace (unit and integration tests and the
# reduced validations), then the SDKs of the other languages against a real server
# (scripts/test-sdks.sh: Python with pytest, the C and Fortran examples).
set -euo pipefail
cd "$(dirname "$0")/.."
# PyO3 built as an extension module, as maturin builds the Python wheel: the wheel's build then
# reuses PyO3's artifacts.
export PYO3_BUILD_EXTENSION_MODULE=1
cargo test --workspace --release
scripts/test-sdks.sh
