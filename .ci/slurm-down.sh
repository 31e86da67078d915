#!/usr/bin/env bash
# Stops the daemons .ci/slurm-up.sh started, by their pids.
state=${SLURM_STATE:-/tmp/evtol-slurm}
[ -f "$state/pids" ] || exit 0
while read -r pid; do
  [ -n "$pid" ] && kill "$pid" 2>/dev/null
done < "$state/pids"
sleep 1
while read -r pid; do
  [ -n "$pid" ] && kill -9 "$pid" 2>/dev/null
done < "$state/pids"
rm -f "$state/pids"
exit 0
