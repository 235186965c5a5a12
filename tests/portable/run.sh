#!/usr/bin/env bash
# The same bits on every machine: runs a fixed set of jobs with the native command line, with the
# command line built for aarch64 under qemu-user, and with the library built for WebAssembly
# under node, and checks that every data file of the native run (the resolved scenario, the CSV
# files, summary.json) equals the ARM run's byte for byte, and that the WebAssembly module's
# per-step measures equal the native ones. Installs what it needs: Debian's
# gcc-aarch64-linux-gnu (the linker) and qemu-user, and the two Rust targets.
# Usage: bash tests/portable/run.sh (from the repository root; FORAGE_BIN names the native
# binary, else it is built).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"

if ! command -v aarch64-linux-gnu-gcc >/dev/null || ! command -v qemu-aarch64 >/dev/null; then
  if [ "$(id -u)" = 0 ]; then apt_get=(apt-get); else apt_get=(sudo apt-get); fi
  DEBIAN_FRONTEND=noninteractive "${apt_get[@]}" install -y -qq gcc-aarch64-linux-gnu qemu-user >/dev/null
fi
rustup target add aarch64-unknown-linux-gnu wasm32-unknown-unknown >/dev/null

native="${FORAGE_BIN:-}"
if [ -z "$native" ]; then
  cargo build --locked --quiet -p forage-cli
  native="$root/target/debug/forage"
fi
echo "building the command line for aarch64-unknown-linux-gnu"
CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc \
  cargo build --locked --quiet -p forage-cli --target aarch64-unknown-linux-gnu
arm="$root/target/aarch64-unknown-linux-gnu/debug/forage"
echo "building the library for wasm32-unknown-unknown"
cargo build --locked --quiet -p forage-wasm --target wasm32-unknown-unknown --release
module="$root/target/wasm32-unknown-unknown/release/forage_wasm.wasm"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# name, scenario, runs, variants (for the WebAssembly comparison)
jobs=("fig3 fig3 2 3" "fig15 fig15 2 3" "three-tasks $root/tests/portable/three-tasks.toml 2 2"
      "events $root/tests/portable/events.toml 2 3")
status=0
wasm_cases=()
for job in "${jobs[@]}"; do
  read -r name scenario runs variants <<<"$job"
  "$native" run "$scenario" --runs "$runs" --out "$work/native/$name" --quiet
  qemu-aarch64 -L /usr/aarch64-linux-gnu "$arm" run "$scenario" --runs "$runs" --out "$work/arm/$name" --quiet
  for file in scenario.toml timeseries.csv robots.csv phases.csv runs.csv summary.json; do
    if cmp -s "$work/native/$name/$file" "$work/arm/$name/$file"; then
      echo "same on x86-64 and aarch64: $name/$file ($(wc -c <"$work/native/$name/$file") bytes)"
    else
      echo "DIFFERENT on x86-64 and aarch64: $name/$file" >&2
      status=1
    fi
  done
  wasm_cases+=("$name:$variants:$runs")
done
node "$root/tests/portable/wasm.mjs" "$module" "$work/native" "${wasm_cases[@]}" || status=1
exit $status
