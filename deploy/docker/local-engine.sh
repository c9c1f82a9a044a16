#!/usr/bin/env bash
# A container engine for deploy/docker on a machine without Docker: Debian's
# podman serving the Docker API, so docker-compose (and the docker CLI) run
# the unchanged Dockerfile and compose files. On a machine where `docker
# info` works it does nothing. Idempotent: each step is skipped when done.
#   deploy/docker/local-engine.sh [setup]   set up (root or sudo), then print the
#                                           environment to use (see `env`)
#   deploy/docker/local-engine.sh env       the environment only, as shell exports:
#                                             eval "$(deploy/docker/local-engine.sh env)"
#   deploy/docker/local-engine.sh status    what is set up, exit 0 when all of it
#   deploy/docker/local-engine.sh stop      stop the API service and the health timer
# Setup, in order (each timed on stderr):
#   1. Debian packages podman, runc, catatonit (compose's `init: true`),
#      netavark + aardvark-dns + iptables (bridge networks), debootstrap;
#   2. /etc/containers/containers.conf.d/50-rockex.conf: runtime runc (crun
#      fails on hybrid cgroups: "cgroups in hybrid mode not supported"),
#      default_ulimits = [] (podman's defaults exceed the hard limits of
#      some hosts: "setrlimit RLIMIT_NOFILE: Operation not permitted"),
#      cgroupfs and file events when there is no systemd;
#   3. base images debian:bookworm and debian:bookworm-slim (the
#      Dockerfile's FROM lines) when no registry provides them: `debootstrap
#      --variant=minbase` from the mirror apt uses, imported with `podman
#      import` (the slim one without docs, man pages and locales, as the
#      official slim image);
#   4. the Docker API on unix:///run/podman/podman.sock (`podman system
#      service`, detached; log in /var/log/rockex-engine/);
#   5. without systemd, podman runs no health checks by itself (it schedules
#      them as systemd timers): a small timer loop here runs `podman
#      healthcheck run` for each running container at its interval, as
#      dockerd does, so `docker-compose ps` shows health.
# Env: ROCKEX_ENGINE_RELEASE (default bookworm), ROCKEX_ENGINE_MIRROR (default
# the first deb.debian.org-style URI of apt's sources).
set -euo pipefail
release=${ROCKEX_ENGINE_RELEASE:-bookworm}
socket=/run/podman/podman.sock
state=/run/rockex-engine
logdir=/var/log/rockex-engine
conf=/etc/containers/containers.conf.d/50-rockex.conf
packages=(podman runc catatonit netavark aardvark-dns iptables debootstrap)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
self="$here/$(basename "${BASH_SOURCE[0]}")"

log() { echo "local-engine: $*" >&2; }
die() { echo "local-engine: $*" >&2; exit 1; }
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
as_root() { "${sudo_cmd[@]}" "$@"; }

# A Docker engine that already works (DOCKER_HOST as the caller set it).
docker_works() {
  [ "${ROCKEX_ENGINE_FORCE_PODMAN:-0}" = 1 ] && return 1
  command -v docker >/dev/null 2>&1 || return 1
  [ "${DOCKER_HOST:-}" != "unix://$socket" ] || return 1
  timeout 10 docker info >/dev/null 2>&1
}
api_up() {
  [ -S "$socket" ] || return 1
  as_root timeout 5 curl -fsS --unix-socket "$socket" http://d/_ping >/dev/null 2>&1
}
missing_packages() {
  local p
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
  command -v curl >/dev/null 2>&1 || echo curl
}
have_image() { as_root podman image exists "docker.io/library/$1" 2>/dev/null; }
pid_alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

print_env() {
  if docker_works; then
    echo "export ROCKEX_ENGINE=docker"
  else
    echo "export DOCKER_HOST=unix://$socket"
    echo "export ROCKEX_ENGINE=podman"
    # docker-compose 1.29 builds through the API; podman's builder reads the
    # Dockerfile itself (no BuildKit front end).
    echo "export DOCKER_BUILDKIT=0 COMPOSE_DOCKER_CLI_BUILD=0"
  fi
}

step() {  # step NAME CMD...: run CMD, log its duration
  local t0=$SECONDS name=$1; shift
  "$@"
  log "$name: $((SECONDS - t0)) s"
}

install_packages() {
  local missing
  mapfile -t missing < <(missing_packages)
  [ ${#missing[@]} -gt 0 ] || return 0
  log "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  as_root apt-get update -qq >/dev/null
  as_root apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

write_conf() {
  local cgroup="" want
  [ -d /run/systemd/system ] || cgroup=$'cgroup_manager = "cgroupfs"\nevents_logger = "file"\n'
  want=$(printf '%s\n' "# rockex: deploy/docker/local-engine.sh" "[containers]" "default_ulimits = []" \
    "[engine]" 'runtime = "runc"' "${cgroup%$'\n'}")
  [ -f "$conf" ] && [ "$(cat "$conf")" = "$want" ] && return 0
  as_root mkdir -p "$(dirname "$conf")"
  printf '%s\n' "$want" | as_root tee "$conf" >/dev/null
  log "wrote $conf"
}

mirror() {
  if [ -n "${ROCKEX_ENGINE_MIRROR:-}" ]; then echo "$ROCKEX_ENGINE_MIRROR"; return; fi
  local m
  m=$(cat /etc/apt/sources.list.d/*.sources 2>/dev/null |
      awk -v r="$release" '/^URIs:/ {u=$2} /^Suites:/ && u != "" && $0 !~ /security/ && (" " $0 " ") ~ (" " r " ") {print u; exit}')
  [ -n "$m" ] || m=$(awk '$1 == "deb" && $0 !~ /security/ {print $2; exit}' /etc/apt/sources.list 2>/dev/null || true)
  echo "${m:-http://deb.debian.org/debian}"
}

# The two base images, from one debootstrap. Apt sources inside as in the
# official image (release, -updates, -security) so `apt-get install` gets the
# same package versions the host has.
base_images() {
  have_image "debian:$release" && have_image "debian:$release-slim" && return 0
  local root m
  root=$(as_root mktemp -d /var/tmp/rockex-rootfs.XXXXXX)
  m=$(mirror)
  log "debootstrap --variant=minbase $release from $m"
  if ! as_root debootstrap --variant=minbase "$release" "$root" "$m" >"$logdir/debootstrap.log" 2>&1; then
    tail -5 "$logdir/debootstrap.log" >&2
    as_root rm -rf "$root"
    die "debootstrap failed (log $logdir/debootstrap.log)"
  fi
  local sec=${m%/debian}/debian-security
  printf 'Types: deb\nURIs: %s\nSuites: %s %s-updates\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n\nTypes: deb\nURIs: %s\nSuites: %s-security\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
    "$m" "$release" "$release" "$sec" "$release" | as_root tee "$root/etc/apt/sources.list.d/debian.sources" >/dev/null
  as_root rm -f "$root/etc/apt/sources.list"
  # As the official images: no apt caches kept, no recommends pulled twice.
  printf 'DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };\nAPT::Update::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };\nDir::Cache::pkgcache "";\nDir::Cache::srcpkgcache "";\n' |
    as_root tee "$root/etc/apt/apt.conf.d/docker-clean" >/dev/null
  as_root sh -c "rm -rf '$root'/var/cache/apt/archives/*.deb '$root'/var/lib/apt/lists/* '$root'/var/log/*.log '$root'/tmp/*"
  local change=(--change 'CMD ["bash"]' --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin')
  as_root tar -C "$root" --numeric-owner -c . | as_root podman import -q "${change[@]}" - "docker.io/library/debian:$release" >/dev/null
  # slim: what the official slim variant leaves out.
  printf 'path-exclude /usr/share/doc/*\npath-include /usr/share/doc/*/copyright\npath-exclude /usr/share/man/*\npath-exclude /usr/share/info/*\npath-exclude /usr/share/locale/*\npath-include /usr/share/locale/locale.alias\n' |
    as_root tee "$root/etc/dpkg/dpkg.cfg.d/docker" >/dev/null
  as_root sh -c "cd '$root/usr/share' && find doc -mindepth 2 ! -name copyright ! -type d -delete; rm -rf man/* info/*; find locale -mindepth 1 -maxdepth 1 ! -name locale.alias -exec rm -rf {} +"
  as_root tar -C "$root" --numeric-owner -c . | as_root podman import -q "${change[@]}" - "docker.io/library/debian:$release-slim" >/dev/null
  as_root rm -rf "$root"
  log "imported debian:$release and debian:$release-slim"
}

# Detached from this shell (and from ctest's process group), so the engine
# outlives the caller as a daemon would.
daemon() {  # daemon NAME CMD...
  local name=$1; shift
  # $! is the daemon itself (the subshell execs it), which keeps none of the
  # caller's descriptors (a test's DDS domain lock, ctest's pipes).
  (
    for fd in /proc/self/fd/*; do
      fd=${fd##*/}
      [ "$fd" -gt 2 ] 2>/dev/null && eval "exec $fd>&-" 2>/dev/null
    done
    exec "${sudo_cmd[@]}" setsid nohup "$@" >>"$logdir/$name.log" 2>&1 </dev/null
  ) &
  echo $! | as_root tee "$state/$name.pid" >/dev/null
}

api_service() {
  api_up && return 0
  as_root mkdir -p "$(dirname "$socket")"
  as_root rm -f "$socket"
  daemon podman-service podman system service --time=0 "unix://$socket"
  local i
  for i in $(seq 1 100); do api_up && return 0; sleep 0.1; done
  tail -5 "$logdir/podman-service.log" >&2
  die "the podman API did not come up on $socket (log $logdir/podman-service.log)"
}

health_timer() {
  [ -d /run/systemd/system ] && return 0
  pid_alive "$state/health-timer.pid" && return 0
  daemon health-timer "$self" health-loop
  log "health-check timer started (pid $(cat "$state/health-timer.pid"))"
}

# What dockerd does for HEALTHCHECK: each running container's check every
# Interval (first one Interval after start, to 2 s), at most one at a time per
# container; podman records the result (inspect's State.Health).
health_loop() {
  declare -A next=() interval=() busy=()
  local id now key iv
  while true; do
    # Nothing runs (no conmon): look again later, cheaply.
    pgrep -x conmon >/dev/null || { sleep 5; continue; }
    now=$(date +%s)
    for key in "${!busy[@]}"; do kill -0 "${busy[$key]}" 2>/dev/null || unset "busy[$key]"; done
    while read -r id started; do
      [ -n "$id" ] || continue
      key="$id@$started"
      if [ -z "${interval[$key]+x}" ]; then
        iv=$(podman inspect --format '{{if .Config.Healthcheck}}{{.Config.Healthcheck.Interval}}{{end}}' "$id" 2>/dev/null || true)
        # Go durations in ns (podman prints 15s or 15000000000): to seconds.
        case "$iv" in
          "") interval[$key]=0 ;;
          *s) iv=${iv%s}; interval[$key]=${iv%%.*} ;;
          *) interval[$key]=$((iv / 1000000000)) ;;
        esac
        [ "${interval[$key]}" -gt 0 ] 2>/dev/null || interval[$key]=0
        [ "${interval[$key]}" -eq 0 ] || next[$key]=$((now + interval[$key]))
      fi
      [ "${interval[$key]}" -gt 0 ] || continue
      [ "$now" -ge "${next[$key]}" ] || continue
      [ -z "${busy[$key]:-}" ] || continue
      podman healthcheck run "$id" >/dev/null 2>&1 &
      busy[$key]=$!
      next[$key]=$((now + interval[$key]))
    done < <(podman ps --no-trunc --format '{{.ID}} {{.StartedAt}}' 2>/dev/null)
    sleep 2
  done
}

status() {
  local ok=0
  if docker_works; then echo "docker: works (nothing to set up)"; return 0; fi
  local m; m=$(missing_packages | tr '\n' ' ')
  [ -z "$m" ] && echo "packages: installed" || { echo "packages: missing $m"; ok=1; }
  [ -f "$conf" ] && echo "config: $conf" || { echo "config: missing"; ok=1; }
  if command -v podman >/dev/null 2>&1 && have_image "debian:$release" && have_image "debian:$release-slim"; then
    echo "base images: debian:$release, debian:$release-slim"
  else echo "base images: missing"; ok=1; fi
  api_up && echo "api: unix://$socket" || { echo "api: down"; ok=1; }
  if [ -d /run/systemd/system ] || pid_alive "$state/health-timer.pid"; then echo "health timer: running"
  else echo "health timer: not running"; ok=1; fi
  return $ok
}

stop() {
  local n
  for n in health-timer podman-service; do
    if pid_alive "$state/$n.pid"; then as_root kill -TERM "$(cat "$state/$n.pid")"; log "stopped $n"; fi
    as_root rm -f "$state/$n.pid"
  done
}

setup() {
  if docker_works; then
    log "docker works here; nothing to set up"
    print_env
    return 0
  fi
  [ "$(uname -s)" = Linux ] && [ -f /etc/debian_version ] || die "no working docker, and not Debian: install Docker or podman yourself"
  local t0=$SECONDS
  as_root mkdir -p "$state" "$logdir"
  # The logs are written by this shell's redirections (debootstrap, the daemons).
  [ "$(id -u)" -eq 0 ] || as_root chown "$(id -u):$(id -g)" "$logdir"
  step packages install_packages
  step config write_conf
  step "base images" base_images
  step "api service" api_service
  step "health timer" health_timer
  log "engine ready in $((SECONDS - t0)) s: podman $(podman --version | awk '{print $3}'), runtime $(as_root podman info --format '{{.Host.OCIRuntime.Name}}')"
  print_env
}

case "${1:-setup}" in
  setup) setup ;;
  env) print_env ;;
  status) status ;;
  stop) stop ;;
  health-loop) health_loop ;;
  -h|--help) sed -n 2,30p "$0" ;;
  *) die "unknown command '$1' (setup | env | status | stop)" ;;
esac
