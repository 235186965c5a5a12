#!/usr/bin/env bash
# Builds the live lab's WebAssembly module (the `lab` profile of Cargo.toml) and writes it to
# crates/forage-cli/assets/lab/forage_lab.wasm, which `forage lab` inlines into its page; with
# --check, builds it and compares it byte for byte with the committed file instead. The paths
# of the checkout, of Cargo's home and of rustup are remapped, so the bytes do not depend on
# where the repository lies. Installs the target itself.
# Usage: bash crates/forage-wasm/build.sh [--check]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
committed="crates/forage-cli/assets/lab/forage_lab.wasm"
rustup target add wasm32-unknown-unknown >/dev/null 2>&1
cargo_home="${CARGO_HOME:-$HOME/.cargo}"
rustup_home="${RUSTUP_HOME:-$HOME/.rustup}"
# A target folder of its own: these flags would otherwise rebuild the other wasm builds.
target_dir="${LAB_TARGET_DIR:-$root/target/lab}"
RUSTFLAGS="--remap-path-prefix=$root=/forage --remap-path-prefix=$cargo_home=/cargo --remap-path-prefix=$rustup_home=/rustup" \
  cargo build --locked --quiet -p forage-wasm --target wasm32-unknown-unknown --profile lab --target-dir "$target_dir"
built="$target_dir/wasm32-unknown-unknown/lab/forage_wasm.wasm"
if [ "${1:-}" = "--check" ]; then
  if ! cmp -s "$built" "$committed"; then
    echo "the committed lab module is stale: run bash crates/forage-wasm/build.sh and commit $committed" >&2
    exit 1
  fi
  echo "the committed lab module is up to date ($(wc -c <"$committed") bytes)"
else
  cp "$built" "$committed"
  echo "wrote $committed ($(wc -c <"$committed") bytes)"
fi
