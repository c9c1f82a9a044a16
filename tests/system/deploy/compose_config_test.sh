#!/usr/bin/env bash
# deploy/docker without a Docker engine: `docker-compose config` accepts the
# compose file alone (single bridge, multicast) and with the unicast override
# (several hosts), every expected service is there with a health check, a
# restart policy and the right DDS configuration; Cyclone DDS itself accepts
# both XML configurations; the Dockerfile's runtime stage installs a Debian
# package for every shared library the built binaries link, and its build
# stage only packages deploy/setup.sh installs.
# Exit 77 (ctest: skipped) when docker-compose is not installed.
set -euo pipefail
src=${ROCKEX_SOURCE:?ROCKEX_SOURCE not set}
bin=${ROCKEX_BIN:?ROCKEX_BIN not set}
dir=$src/deploy/docker
py=/usr/bin/python3
if ! command -v docker-compose >/dev/null 2>&1; then
  echo "SKIP: docker-compose is not installed (deploy/setup.sh installs it)"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# Compose files, both variants. The project dir is deploy/docker, so its .env
# applies as for an operator running there.
(cd "$dir" && docker-compose -f compose.yaml config) >"$tmp/bridge.yaml" 2>"$tmp/bridge.err" ||
  { cat "$tmp/bridge.err" >&2; fail "docker-compose config (compose.yaml) failed"; }
# Several hosts are secure by default: without a PKI directory the override
# refuses to render (the one-line reason names ROCKEX_SECURITY_DIR).
if (cd "$dir" && env -u ROCKEX_SECURITY_DIR docker-compose -f compose.yaml -f compose.unicast.yaml config) \
  >/dev/null 2>"$tmp/nopki.err"; then fail "compose.unicast.yaml rendered without ROCKEX_SECURITY_DIR"; fi
grep -q "ROCKEX_SECURITY_DIR" "$tmp/nopki.err" || { cat "$tmp/nopki.err" >&2; fail "no ROCKEX_SECURITY_DIR in the refusal"; }
# A ROCKEX_SECURITY exported on the host (for its CLI) must not reach the containers.
(cd "$dir" && ROCKEX_SECURITY=/home/op/cli-pki ROCKEX_SECURITY_DIR=/srv/rockex-pki docker-compose -f compose.yaml -f compose.unicast.yaml config) \
  >"$tmp/unicast.yaml" 2>"$tmp/unicast.err" ||
  { cat "$tmp/unicast.err" >&2; fail "docker-compose config (compose.yaml + compose.unicast.yaml) failed"; }
echo "ok: docker-compose config, both variants"

"$py" - "$tmp/bridge.yaml" "$tmp/unicast.yaml" <<'EOF'
import sys, yaml
services = ["compute"] + [f"{rig}-{s}" for rig in ("rig1", "rig2") for s in
            ("rig_sim", "arm_driver", "mocap_bridge", "estimator", "optimizer", "recorder")]
errors = []
def check(path, variant):
    cfg = yaml.safe_load(open(path))
    have = cfg.get("services", {})
    missing = [s for s in services if s not in have]
    extra = [s for s in have if s not in services]
    if missing: errors.append(f"{variant}: missing services {missing}")
    if extra: errors.append(f"{variant}: unexpected services {extra}")
    for name in services:
        s = have.get(name)
        if s is None: continue
        group = name.split("-")[0]
        binary = "model_server" if name == "compute" else name.split("-", 1)[1]
        env = s.get("environment", {})
        cmd = s.get("command", "")
        cmd = cmd if isinstance(cmd, str) else " ".join(cmd)
        if not cmd.startswith(f"rockex-{binary}"): errors.append(f"{variant}/{name}: command {cmd!r}")
        if s.get("restart") not in ("always", "unless-stopped", "on-failure"):
            errors.append(f"{variant}/{name}: restart policy {s.get('restart')!r}")
        test = (s.get("healthcheck") or {}).get("test", [])
        if test[-2:] != ["rockex-healthcheck", binary]: errors.append(f"{variant}/{name}: healthcheck {test}")
        if s.get("profiles") != [group]: errors.append(f"{variant}/{name}: profiles {s.get('profiles')}")
        if group != "compute" and env.get("ROCKEX_RIG") != group:
            errors.append(f"{variant}/{name}: ROCKEX_RIG {env.get('ROCKEX_RIG')!r}")
        want_uri = f"file:///etc/rockex/cyclonedds-{variant}.xml"
        if env.get("CYCLONEDDS_URI") != want_uri:
            errors.append(f"{variant}/{name}: CYCLONEDDS_URI {env.get('CYCLONEDDS_URI')!r}, want {want_uri}")
        mode = s.get("network_mode", "")
        if variant == "unicast" and mode != "host": errors.append(f"{variant}/{name}: network_mode {mode!r}")
        if variant == "multicast" and binary != "rig_sim" and mode: errors.append(f"{variant}/{name}: network_mode {mode!r}")
        if variant == "multicast" and binary == "rig_sim" and mode != f"service:{group}-mocap_bridge":
            errors.append(f"{variant}/{name}: network_mode {mode!r}")
        vols = [v if isinstance(v, str) else f"{v.get('source')}:{v.get('target')}" for v in s.get("volumes", [])]
        if variant == "unicast":
            if env.get("ROCKEX_SECURITY") != "/etc/rockex/security":
                errors.append(f"{variant}/{name}: ROCKEX_SECURITY {env.get('ROCKEX_SECURITY')!r} (secure by default)")
            if not any(v.startswith("/srv/rockex-pki:/etc/rockex/security") for v in vols):
                errors.append(f"{variant}/{name}: no PKI volume in {vols}")
        elif "ROCKEX_SECURITY" in env:
            errors.append(f"{variant}/{name}: ROCKEX_SECURITY set on one host ({env['ROCKEX_SECURITY']!r})")
        if binary == "recorder" and not any(v.startswith(f"{group}-recordings:/recordings") for v in vols):
            errors.append(f"{variant}/{name}: no recordings volume in {vols}")
        if binary == "model_server" and not any(":/models" in v for v in vols):
            errors.append(f"{variant}/{name}: no models volume in {vols}")
        if binary == "model_server" and "/models/" not in cmd: errors.append(f"{variant}/{name}: model not from /models")
    for v in ("rig1-recordings", "rig2-recordings"):
        if v not in (cfg.get("volumes") or {}): errors.append(f"{variant}: volume {v} not declared")
    print(f"ok: {variant}: {len(have)} services")
check(sys.argv[1], "multicast")
check(sys.argv[2], "unicast")
if errors:
    print("\n".join("FAIL: " + e for e in errors), file=sys.stderr)
    sys.exit(1)
EOF

# Cyclone DDS parses both configurations (an unknown element or interface is
# an error at participant creation).
for f in multicast unicast; do
  ROCKEX_DDS_INTERFACE=lo CYCLONEDDS_URI="file://$dir/cyclonedds-$f.xml" \
    "$bin/rockex" --domain 231 --log-level error topics --wait 0 >/dev/null 2>"$tmp/dds.err" ||
    { cat "$tmp/dds.err" >&2; fail "Cyclone DDS rejects cyclonedds-$f.xml"; }
done
echo "ok: Cyclone DDS accepts cyclonedds-multicast.xml and cyclonedds-unicast.xml"
sh -n "$dir/healthcheck.sh" || fail "healthcheck.sh has a syntax error"

# Dockerfile: package lists between the `# rockex-*-packages` marker and the
# end of that RUN.
packages() {  # packages MARKER
  awk -v m="# $1" '$0 ~ m {on=1; next} on && /install -y/ {grab=1} grab {print} grab && !/\\$/ {exit}' "$dir/Dockerfile" |
    tr ' \\' '\n\n' | grep -E '^[a-z0-9][a-z0-9.+-]+$' | grep -v -E '^(apt-get|install|rm|and)$' | sort -u
}
runtime=$(packages rockex-runtime-packages)
build=$(packages rockex-build-packages)
[ -n "$runtime" ] && [ -n "$build" ] || fail "package lists not found in the Dockerfile"
# Every build package is one deploy/setup.sh installs.
setup_pkgs=$(sed -n '/^packages=(/,/^)/p' "$src/deploy/setup.sh" | tr ' ' '\n' | grep -E '^[a-z0-9][a-z0-9.+-]+$' | sort -u)
for p in $build; do
  grep -qx "$p" <<<"$setup_pkgs" || fail "Dockerfile build package $p is not in deploy/setup.sh"
done
# Every shared library the binaries need directly comes from a runtime package
# (libc6 and libgcc-s1 are in every Debian image).
libs=$(for b in "$bin"/rockex "$bin"/rockex-*; do
         [ -x "$b" ] && readelf -d "$b" | sed -n 's/.*Shared library: \[\(.*\)\]/\1/p'
       done | sort -u)
[ -n "$libs" ] || fail "no binaries with shared libraries in $bin"
ldcache=$(ldconfig -p)
n=0
for lib in $libs; do
  path=$(awk -v l="$lib" '$1 == l && /x86-64/ {print $NF}' <<<"$ldcache" | sed -n 1p)
  [ -n "$path" ] || fail "$lib not found by ldconfig"
  owner=$(dpkg -S "$(readlink -f "$path")" 2>/dev/null || dpkg -S "$path" 2>/dev/null || true)
  pkg=$(sed -n '1s/:.*//p' <<<"$owner")
  [ -n "$pkg" ] || fail "$lib ($path) belongs to no Debian package"
  case "$pkg" in libc6|libgcc-s1) continue ;; esac
  grep -qx "$pkg" <<<"$runtime" || fail "the binaries link $lib from $pkg, which the runtime stage does not install"
  n=$((n + 1))
done
echo "ok: the runtime stage installs the package of each of the $n linked libraries; build stage is a subset of setup.sh"
