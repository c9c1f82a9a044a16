#!/usr/bin/env bash
# Runs setup (install + build), then every test with ctest. Non-zero on any failure.
#   deploy/test.sh [ctest args...]     e.g. deploy/test.sh -L unit
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/deploy/setup.sh"
cd "$here/build"
# Tests that start DDS participants use their own domain ids; run two at a time.
# Every test by default, the containers too (label compose; `deploy/test.sh -L compose`
# runs that one alone; it sets the container engine up on its first run).
ctest --output-on-failure --timeout 600 -j 2 "$@"
