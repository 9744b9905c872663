#!/usr/bin/env bash
# The whole test suite, as CI runs it: the Rust workspace (unit and integration tests and the
# reduced validations), then the SDKs of the other languages against a real server
# (scripts/test-sdks.sh: Python with pytest, the C and Fortran examples).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --release
scripts/test-sdks.sh
