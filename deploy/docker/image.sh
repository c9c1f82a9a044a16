#!/usr/bin/env bash
# Builds the rockex image (deploy/docker/Dockerfile) with the engine there is:
# docker, or podman when ROCKEX_ENGINE=podman (deploy/docker/local-engine.sh
# env says which).
#   deploy/docker/image.sh [--tag T] [--jobs N]         full multi-stage build from the
#                                                        repository root (compiles everything)
#   deploy/docker/image.sh --prebuilt BIN [--tag T]     assemble the runtime image from
#                                                        binaries already built (BIN = build/bin):
#                                                        target `prebuilt`, no compile
# Default tag rockex:latest (compose.yaml's ROCKEX_IMAGE default). Prints the
# image's size when done. With --prebuilt the binaries are staged stripped,
# with the files the runtime stage copies, in a context of their own (no
# build tree is sent to the engine). Binaries built with ROCKEX_NATIVE=ON
# (the default) use this CPU's AVX2/FMA: such an image is for this machine
# and its like; the full build uses ROCKEX_NATIVE=OFF.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
tag=rockex:latest prebuilt="" jobs="" extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --tag) tag=$2; shift ;;
    --prebuilt) prebuilt=$2; shift ;;
    --jobs) jobs=$2; shift ;;
    --build-arg) extra+=(--build-arg "$2"); shift ;;
    -h|--help) sed -n 2,15p "$0"; exit 0 ;;
    *) echo "image.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done
cli=docker
[ "${ROCKEX_ENGINE:-docker}" != podman ] || cli=podman
log() { echo "image.sh: $*" >&2; }

t0=$SECONDS
if [ -n "$prebuilt" ]; then
  [ -d "$prebuilt" ] || { log "no directory $prebuilt"; exit 1; }
  # The binaries the full build compiles: the --target list of its cmake line.
  mapfile -t binaries < <(sed -n '/cmake --build .* --target/,/strip/p' "$here/Dockerfile" |
    tr ' \\' '\n\n' | grep -E '^rockex(-[a-z_]+)?$')
  [ ${#binaries[@]} -gt 0 ] || { log "no binary list in the Dockerfile"; exit 1; }
  ctx=$(mktemp -d "${TMPDIR:-/tmp}/rockex-image.XXXXXX")
  trap 'rm -rf "$ctx"' EXIT
  mkdir -p "$ctx/bin" "$ctx/deploy/docker"
  for b in "${binaries[@]}"; do
    [ -x "$prebuilt/$b" ] || { log "$prebuilt/$b is missing (build it first)"; exit 1; }
    strip --strip-unneeded -o "$ctx/bin/$b" "$prebuilt/$b"
  done
  cp "$here/healthcheck.sh" "$here/cyclonedds-multicast.xml" "$here/cyclonedds-unicast.xml" "$ctx/deploy/docker/"
  log "assembling $tag from ${#binaries[@]} binaries in $prebuilt"
  "$cli" build -q -f "$here/Dockerfile" --target prebuilt -t "$tag" "${extra[@]}" "$ctx" >/dev/null
else
  [ -z "$jobs" ] || extra+=(--build-arg "JOBS=$jobs")
  log "full build of $tag from $repo (compiles the services)"
  # --target runtime: the legacy Docker builder would otherwise build every stage.
  (cd "$repo" && "$cli" build -f deploy/docker/Dockerfile --target runtime -t "$tag" "${extra[@]}" .)
fi
size=$("$cli" image inspect --format '{{.Size}}' "$tag")
log "$tag: $((size / 1000000)) MB, built in $((SECONDS - t0)) s"
