#!/bin/bash
# Stop the daemons started by the setup script, each by its own pid file.
S=/tmp/slurm
[ -s $S/slurmctld.pid ] && [ "$(cat /proc/$(cat $S/slurmctld.pid)/comm 2>/dev/null)" = slurmctld ] && timeout 5 scancel --user=root 2>/dev/null || true
stop() { # $1 = pid file, $2 = expected command name
  [ -s "$1" ] || return 0
  local p; p=$(cat "$1")
  [ "$(cat /proc/$p/comm 2>/dev/null)" = "$2" ] || { rm -f "$1"; return 0; }  # stale pid file
  kill "$p" 2>/dev/null || return 0
  for i in $(seq 1 100); do kill -0 "$p" 2>/dev/null || return 0; sleep 0.1; done
  kill -9 "$p" 2>/dev/null || true
}
stop $S/slurmd.pid slurmd & stop $S/slurmctld.pid slurmctld & wait
stop /run/munge/munged.pid munged
