#!/usr/bin/env bash
# End-to-end tests of the replay page (`forage view`) and of the live lab (`forage lab`) in
# headless Chromium with playwright-core.
# Installs what it needs itself: Debian's chromium if /usr/bin/chromium is missing, and the
# pinned playwright-core from package-lock.json (never a browser download). Then it builds
# forage (or takes the binary in $FORAGE_BIN), makes a replay of fig3, one of a 3-task scenario (three-tasks.toml) and one of
# a scenario with robot events (events.toml) with the CLI in a temporary folder, and runs the node test. The screenshots are left in $ARTEFACT_DIR (default target/browser/).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"

if [ ! -x /usr/bin/chromium ]; then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y chromium
fi
(cd "$here" && npm ci --no-audit --no-fund)

cd "$root"
forage="${FORAGE_BIN:-}"
if [ -z "$forage" ]; then
  cargo build --locked --quiet
  forage="$root/target/debug/forage"
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$forage" run fig3 --runs 1 --record History1:0 --view --out "$tmp/fig3" --quiet
"$forage" run "$here/three-tasks.toml" --record deficit:0 --view --out "$tmp/three-tasks" --quiet
export REPLAY_DIR="$tmp/fig3"
"$forage" run "$here/events.toml" --record --view --out "$tmp/events" --quiet
export REPLAY_N_DIR="$tmp/three-tasks"
export REPLAY_EVENTS_DIR="$tmp/events"
export ARTEFACT_DIR="${ARTEFACT_DIR:-$root/target/browser}"
node --test --test-reporter=spec "$here/replay.test.mjs"
# The live lab: fig3's page, written as a user would (`forage lab`).
"$forage" lab --out "$tmp/lab/lab.html"
LAB_HTML="$tmp/lab/lab.html" FORAGE_BIN="$forage" node --test --test-reporter=spec "$here/lab.test.mjs"
