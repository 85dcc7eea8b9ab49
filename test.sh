#!/usr/bin/env bash
# Sets up what is missing, builds Anima and the packs the tests need, and runs the whole test suite.
# Exits non-zero on any failure. Extra arguments go to ctest (e.g. ./test.sh -L realdata).
set -euo pipefail
source "$(dirname "$0")/scripts/setup.sh"
anima_install_missing
anima_build
cd "$ANIMA_BUILD"
ctest --output-on-failure --parallel "$(nproc 2>/dev/null || echo 2)" "$@"
