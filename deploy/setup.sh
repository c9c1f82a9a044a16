#!/usr/bin/env bash
# One-command setup: installs the Debian packages rockex needs (only those
# missing), then configures and builds into build/, showing its progress.
# Idempotent.
#   deploy/setup.sh [--no-build] [--build-type T] [--sanitize] [--bench]
# --bench also installs what the benchmark baselines need (scikit-learn).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_type=RelWithDebInfo
sanitize=OFF
do_build=1
bench=0
while [ $# -gt 0 ]; do
  case "$1" in
    --no-build) do_build=0 ;;
    --build-type) build_type=$2; shift ;;
    --sanitize) sanitize=ON ;;
    --bench) bench=1 ;;
    -h|--help) sed -n 2,7p "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done

# Build and runtime dependencies, and what tests, benchmarks and plots need.
packages=(
  build-essential cmake pkg-config git
  cyclonedds-dev cyclonedds-tools
  libeigen3-dev libnlopt-cxx-dev
  libprotobuf-dev protobuf-compiler
  libspdlog-dev libbox2d-dev
  libcli11-dev nlohmann-json3-dev
  libboost-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libpng-dev zlib1g-dev
  libssl-dev openssl
  python3 python3-numpy python3-matplotlib
  iproute2 procps psmisc
  nodejs npm
  docker-compose
)

[ "$bench" -eq 1 ] && packages+=(python3-sklearn)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    # A tool already on PATH from elsewhere (node, npm on this image) is fine.
    case "$p" in
      nodejs) command -v node >/dev/null 2>&1 && continue ;;
      npm) command -v npm >/dev/null 2>&1 && continue ;;
    esac
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq >/dev/null
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# npm packages for the tests that check rockex against reference JavaScript
# libraries (MCAP readers, the Foxglove WebSocket client), into tests/js.
# Again when the lock file changed since the last install.
js="$here/tests/js"
if [ -f "$js/package.json" ] && { [ ! -f "$js/node_modules/.package-lock.json" ] ||
   [ "$js/package-lock.json" -nt "$js/node_modules/.package-lock.json" ]; }; then
  echo "setup: installing npm packages for tests/js"
  (cd "$here/tests/js" && npm ci --silent --no-audit --no-fund >/dev/null 2>&1 || npm install --silent --no-audit --no-fund >/dev/null)
fi

[ "$do_build" -eq 1 ] || exit 0

build_dir="$here/build"
jobs=$(nproc)
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" -DROCKEX_SANITIZE="$sanitize" >"$build_dir.configure.log" 2>&1 \
    || { cat "$build_dir.configure.log" >&2; exit 1; }
  rm -f "$build_dir.configure.log"
fi
# Progress while it builds (a fresh 2-core machine takes minutes): the
# percentage and elapsed time on one updating line on a terminal, a line per
# 10% otherwise (CI logs); the full log on failure.
log=$(mktemp)
progress() {
  local start=$SECONDS last=-10 pct line
  while IFS= read -r line; do
    printf '%s\n' "$line" >>"$log"
    [[ $line =~ ^\[\ *([0-9]+)%\] ]] || continue
    pct=${BASH_REMATCH[1]}
    if [ -t 1 ]; then
      printf '\rsetup: building %3d%% (%d s)' "$pct" $((SECONDS - start))
    elif [ $((pct / 10)) -gt $((last / 10)) ]; then
      printf 'setup: building %3d%% (%d s)\n' "$pct" $((SECONDS - start))
      last=$pct
    fi
  done
  [ -t 1 ] && printf '\n'
  return 0
}
echo "setup: building rockex in $build_dir with $jobs jobs"
if ! cmake --build "$build_dir" -j "$jobs" 2>&1 | progress; then
  grep -E "error|Error" -A3 "$log" | head -80 >&2
  echo "setup: build failed; full log: $log" >&2
  exit 1
fi
rm -f "$log"
echo "setup: build done"
