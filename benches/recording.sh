#!/usr/bin/env bash
# Wall time, peak resident memory and file size of a `--rerun` recording of fleet-sweep's traced
# cases at 100, 400 and 1,200 cases, against the same run without a recording
# (docs/performance.md, "Recordings"). A timed release run, not a test: run it on a quiet machine.
#   EVTOL=path/to/evtol bash benches/recording.sh
set -euo pipefail
cd "$(dirname "$0")/.."
evtol="${EVTOL:-${CARGO_TARGET_DIR:-target}/release/evtol}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
measure() {
    local label=$1
    shift
    /usr/bin/time -f "$label: %e s, peak %M KB" "$evtol" run pipelines/fleet-sweep.toml --out "$work/out" --quiet "$@" \
        || [ $? -eq 3 ] # the sweep's light, fast VX4-like variants fail by design
}
measure "no recording, 1200 cases"
for shard in 1/12 1/3 1/1; do
    measure "recording, shard $shard" --shard "$shard" --rerun "$work/run.rrd" --rerun-select '*'
    echo "  file: $(stat -c %s "$work/run.rrd") bytes"
done
