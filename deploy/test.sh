#!/usr/bin/env bash
# Runs setup (install + build), then every test with ctest. Non-zero on any failure.
#   deploy/test.sh [ctest args...]     e.g. deploy/test.sh -L unit
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/deploy/setup.sh"
cd "$here/build"
# Tests that start DDS participants use their own domain ids; run two at a time.
# The compose system test (label compose) runs on its own, `deploy/test.sh -L compose`:
# its restart phase can miss a rig whose campaign ended first (issue 18).
if [ $# -eq 0 ]; then set -- -LE compose; fi
ctest --output-on-failure --timeout 600 -j 2 "$@"
