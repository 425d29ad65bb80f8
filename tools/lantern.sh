#!/usr/bin/env bash
# Lantern's one entry point: setup | build | test | demo | bundle.
# Two commands from the README do everything on a fresh Debian 12 machine:
#   tools/lantern.sh demo   and   tools/lantern.sh test
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${LANTERN_BUILD_DIR:-$root/build}
build_type=${LANTERN_BUILD_TYPE:-RelWithDebInfo}

# Debian packages the project needs (build, run and test). Mesa's Vulkan drivers
# come from the release's backports suite (lavapipe 25 with ray tracing). iproute2,
# nftables and jq: the network namespace tests and tools/faults.sh, tools/soak.sh.
# chromium (headless) renders the report page in ReportPageTest, in DejaVu fonts.
# libcli11-dev: the subcommands' command lines (runtime/app/Args).
packages=(
  build-essential cmake ninja-build pkg-config git
  libvulkan-dev vulkan-validationlayers glslang-tools spirv-tools
  libtinygltf-dev nlohmann-json3-dev libstb-dev libglm-dev
  libenet-dev libsdl2-dev libturbojpeg0-dev libjpeg62-turbo-dev libpng-dev libsodium-dev
  doctest-dev clang-format xvfb xauth binutils patchelf
  iproute2 nftables jq chromium fonts-dejavu-core libcli11-dev
)
backports_packages=(mesa-vulkan-drivers)
# npm fetches the glTF validator (a test tool only); a machine whose Node.js already
# brings npm keeps it, since Debian's npm package would conflict with that one.
command -v npm >/dev/null || packages+=(nodejs npm)
gltf_validator_version=2.0.0-dev.3.10

apt_updated=0
log() { printf '[lantern] %s\n' "$*" >&2; }

as_root() {
  if [ "$(id -u)" = 0 ]; then "$@"; else sudo "$@"; fi
}

# Write an apt source for <codename>-backports, copying the URIs and keyring of the
# machine's own source for the release, so no registry host is written in the repo.
ensure_backports_source() {
  local codename
  codename=$(. /etc/os-release && echo "${VERSION_CODENAME:-}")
  [ -n "$codename" ] || { log "cannot tell the Debian codename from /etc/os-release"; return 1; }
  local target=/etc/apt/sources.list.d/lantern-backports.sources
  if grep -rqsE "^[^#]*${codename}-backports" /etc/apt/sources.list /etc/apt/sources.list.d/; then
    return 0
  fi
  local uris="" signed=""
  # deb822 sources first: the stanza whose Suites name the bare codename.
  local f
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    read -r uris signed < <(awk -v cn="$codename" '
      function flush() { if (suites ~ "(^| )" cn "( |$)" && uris != "" && !done) { print uris, (signed == "" ? "-" : signed); done = 1 } uris = ""; suites = ""; signed = "" }
      /^[[:space:]]*$/ { flush(); next }
      /^URIs:/ { sub(/^URIs:[[:space:]]*/, ""); uris = $0 }
      /^Suites:/ { sub(/^Suites:[[:space:]]*/, ""); suites = $0 }
      /^Signed-By:/ { sub(/^Signed-By:[[:space:]]*/, ""); signed = $0 }
      END { flush() }' "$f" | head -n 1) || true
    [ -n "$uris" ] && break
  done
  if [ -z "$uris" ] && [ -f /etc/apt/sources.list ]; then
    uris=$(awk -v cn="$codename" '$1 == "deb" { for (i = 2; i <= NF; i++) if ($i ~ /^[a-z]+:\/\//) { if ($(i+1) == cn) { print $i; exit } } }' /etc/apt/sources.list)
  fi
  [ -n "$uris" ] || { log "no apt source for '$codename' found to derive backports from"; return 1; }
  uris=${uris%% *}
  log "adding ${codename}-backports from the machine's own apt source"
  {
    echo "Types: deb"
    echo "URIs: $uris"
    echo "Suites: ${codename}-backports"
    echo "Components: main"
    [ "$signed" = "-" ] || [ -z "$signed" ] || echo "Signed-By: $signed"
  } | as_root tee "$target" >/dev/null
  as_root apt-get update -qq
  apt_updated=1
}

missing_packages() {
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || echo "$p"
  done
}

# The Khronos glTF validator into tools/node_modules (ignored by git), pinned, from the
# registry npm is configured with; skipped when that version is already there.
ensure_gltf_validator() {
  local manifest=$root/tools/node_modules/gltf-validator/package.json
  if grep -qs "\"version\": \"$gltf_validator_version\"" "$manifest"; then return 0; fi
  log "installing gltf-validator $gltf_validator_version into tools/node_modules"
  npm install --prefix "$root/tools" --no-save --no-package-lock --no-audit --no-fund \
    --loglevel=error "gltf-validator@$gltf_validator_version" >&2
}

lavapipe_is_backports() {
  local v
  v=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || true)
  [[ "$v" == *bpo* ]]
}

cmd_setup() {
  export DEBIAN_FRONTEND=noninteractive
  ensure_backports_source
  local codename
  codename=$(. /etc/os-release && echo "$VERSION_CODENAME")
  local missing
  missing=$(missing_packages "${packages[@]}")
  # Package lists may be empty or stale on a fresh machine: refresh them once,
  # only when something has to be installed.
  if { [ -n "$missing" ] || ! lavapipe_is_backports; } && [ "$apt_updated" = 0 ]; then
    as_root apt-get update -qq
  fi
  if [ -n "$missing" ]; then
    log "installing: $(echo $missing)"
    # shellcheck disable=SC2086
    as_root apt-get install -y -qq --no-install-recommends $missing
  fi
  if ! lavapipe_is_backports; then
    log "installing Mesa's Vulkan drivers from ${codename}-backports"
    as_root apt-get install -y -qq --no-install-recommends -t "${codename}-backports" "${backports_packages[@]}"
  fi
  ensure_gltf_validator
  log "setup done (mesa-vulkan-drivers $(dpkg-query -W -f='${Version}' mesa-vulkan-drivers))"
}

cmd_build() {
  local gen=()
  command -v ninja >/dev/null && gen=(-G Ninja)
  if [ ! -f "$build_dir/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$build_dir" "${gen[@]}" -DCMAKE_BUILD_TYPE="$build_type"
  fi
  cmake --build "$build_dir" -j "$(nproc)"
  log "built $build_dir/lantern"
}

cmd_test() {
  cmd_setup
  cmd_build
  "$root/tools/check-format.sh"
  # As root the network namespace tests must run, not skip (tests/NetNamespaces.h): a
  # machine that cannot make namespaces then fails them, saying why.
  if [ "$(id -u)" = 0 ]; then export LANTERN_REQUIRE_NETNS=${LANTERN_REQUIRE_NETNS:-1}; fi
  (cd "$build_dir" && ctest --output-on-failure -j "$(nproc)" "$@")
}

cmd_demo() {
  cmd_setup
  cmd_build
  local out="$root/lantern-runs/$(date +%Y%m%d-%H%M%S)"
  mkdir -p "$out"
  "$build_dir/lantern" demo --out "$out" "$@"
}

cmd_bundle() {
  "$root/tools/bundle.sh" "$build_dir" "${1:-$build_dir/bundle}"
}

case "${1:-}" in
  setup) shift; cmd_setup "$@" ;;
  build) shift; cmd_build "$@" ;;
  test) shift; cmd_test "$@" ;;
  demo) shift; cmd_demo "$@" ;;
  bundle) shift; cmd_bundle "$@" ;;
  *) echo "usage: tools/lantern.sh setup|build|test|demo|bundle" >&2; exit 2 ;;
esac
