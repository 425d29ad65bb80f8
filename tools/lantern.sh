#!/usr/bin/env bash
# Lantern's one entry point: setup | build | test | fuzz | sanitize | demo | bundle.
# Two commands from the README do everything on a fresh Debian 12 machine:
#   tools/lantern.sh demo   and   tools/lantern.sh test
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${LANTERN_BUILD_DIR:-$root/build}
build_type=${LANTERN_BUILD_TYPE:-RelWithDebInfo}
# The fuzz and sanitizer builds have their own dirs, so the main build is untouched.
fuzz_dir=${LANTERN_FUZZ_BUILD_DIR:-$root/build-fuzz}
asan_dir=${LANTERN_ASAN_BUILD_DIR:-$root/build-asan}

# Debian packages the project needs (build, run and test). Mesa's Vulkan drivers
# come from the release's backports suite (lavapipe 25 with ray tracing). iproute2,
# nftables and jq: the network namespace tests and tools/faults.sh, tools/soak.sh.
# chromium (headless) renders the report page in ReportPageTest, in DejaVu fonts.
# libcli11-dev: the subcommands' command lines (runtime/app/Args).
# clang and libclang-rt-14-dev (libclang_rt.fuzzer, libFuzzer's runtime): `fuzz`.
packages=(
  build-essential cmake ninja-build pkg-config git
  libvulkan-dev vulkan-validationlayers glslang-tools spirv-tools
  libtinygltf-dev nlohmann-json3-dev libstb-dev libglm-dev
  libenet-dev libsdl2-dev libturbojpeg0-dev libjpeg62-turbo-dev libpng-dev libsodium-dev
  doctest-dev clang-format xvfb xauth binutils patchelf
  iproute2 nftables jq chromium fonts-dejavu-core libcli11-dev
  clang libclang-rt-14-dev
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
  cmd_fuzz "${LANTERN_FUZZ_SECONDS:-300}"
  cmd_sanitize
}

# The last "cov:" line libFuzzer printed, as "cov N ft N corpus N (size)".
fuzz_figures() {
  local execs
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$1" | tail -n 1)
  awk -v execs="${execs:-?}" '/cov: [0-9]+ ft: [0-9]+ corp: / { line = $0 }
    END { n = split(line, f, " "); for (i = 1; i < n; i++) {
            if (f[i] == "cov:") cov = f[i + 1]; if (f[i] == "ft:") ft = f[i + 1];
            if (f[i] == "corp:") corp = f[i + 1] }
          split(corp, c, "/");
          printf "%s execs, cov %s, ft %s, corpus %s (%s)", execs, cov, ft, c[1], c[2] }' "$1"
}

# libFuzzer targets (tests/fuzz/README.md) in build-fuzz with clang, ASan and UBSan: each
# runs for its share of SECONDS (default 300) on a corpus in build-fuzz/corpus/ seeded
# from tests/fuzz/<target>/ (read only). Any crash, leak, UB report, timeout or broken
# check fails the command; the input that did it is in build-fuzz/artifacts/.
cmd_fuzz() {
  local total=${1:-300}
  local gen=()
  command -v ninja >/dev/null && gen=(-G Ninja)
  if [ ! -f "$fuzz_dir/CMakeCache.txt" ]; then
    CC=clang CXX=clang++ cmake -S "$root" -B "$fuzz_dir" "${gen[@]}" -DLANTERN_FUZZ=ON \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo
  fi
  cmake --build "$fuzz_dir" -j "$(nproc)"
  local targets
  read -r -a targets <<<"$(tr ';' ' ' <"$fuzz_dir/fuzz-targets.txt")"
  local share=$((total / ${#targets[@]}))
  [ "$share" -ge 1 ] || share=1
  log "fuzzing ${#targets[@]} targets, ${share} s each"
  mkdir -p "$fuzz_dir/artifacts"
  local t failed=()
  for t in "${targets[@]}"; do
    local corpus=$fuzz_dir/corpus/$t out=$fuzz_dir/fuzz-$t.log
    mkdir -p "$corpus"
    # -timeout: one input over 25 s is a hang; -rss_limit_mb: an input that makes the
    # parser allocate over 2 GiB is a finding too (every parser bounds its memory).
    if ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} \
      UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1} \
      "$fuzz_dir/tests/fuzz/lantern_fuzz_$t" -max_total_time="$share" -timeout=25 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$fuzz_dir/artifacts/$t-" \
      "$corpus" "$root/tests/fuzz/$t" >"$out" 2>&1; then
      log "fuzz $t: $(fuzz_figures "$out")"
    else
      log "fuzz $t: FAILED ($(fuzz_figures "$out")); the end of $out:"
      tail -n 40 "$out" >&2
      failed+=("$t")
    fi
  done
  if [ "${#failed[@]}" -gt 0 ]; then
    log "fuzz: ${failed[*]} failed; inputs in $fuzz_dir/artifacts/"
    return 1
  fi
  log "fuzz: no crash, leak or undefined behaviour in ${#targets[@]} targets"
}

# What `sanitize` runs under ASan + UBSan (ctest -R): the game, net and unit tests, one
# lavapipe render and one loopback stream session. The multi-process fault, netns and
# election tests stay out: they time real processes, which ASan slows several-fold.
# The glTF loader's cases have no common prefix: they are named one by one.
sanitize_tests='^(Game|net |Result|PNG |Comparing|A single changed|Size mismatch|BitmapFont|JpegSlice|decode worker|EncoderPool|Telemetry|telemetry drop log|InputRouter|tier policy|host score|split layout|test names|gltf limits|error: |missing |without NORMAL|generated tangents|GLB |strips and fans|interleaved|sparse accessors|node hierarchy|no scenes|materials: )'
sanitize_smoke='^(N views in one frame equal N single-view renders|stream session: two thin peers each see their own view)'
sanitize_skip='^net faults'

# The whole tree in build-asan with -fsanitize=address,undefined (gcc), halt on the first
# report; leaks of the Vulkan loader and lavapipe are suppressed (tools/lsan.supp, each
# entry says why), none of ours.
cmd_sanitize() {
  local gen=()
  command -v ninja >/dev/null && gen=(-G Ninja)
  if [ ! -f "$asan_dir/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$asan_dir" "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DLANTERN_SANITIZE=ON
  fi
  cmake --build "$asan_dir" -j "$(nproc)"
  export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:abort_on_error=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
  export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/tools/lsan.supp:print_suppressions=0}
  (cd "$asan_dir" && ctest --output-on-failure -j "$(nproc)" \
    -R "$sanitize_tests|$sanitize_smoke" -E "$sanitize_skip")
  log "sanitize: no ASan/UBSan report in the selected tests"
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
  fuzz) shift; cmd_fuzz "$@" ;;
  sanitize) shift; cmd_sanitize "$@" ;;
  *) echo "usage: tools/lantern.sh setup|build|test|fuzz [SECONDS]|sanitize|demo|bundle" >&2; exit 2 ;;
esac
