#!/usr/bin/env bash
# Throughput of fleet-sweep's 1,200 cases (docs/performance.md): with full traces on 2 threads
# and on 1 (every step at 0.1 s), without traces (steps sized by the file's `tolerance = 1e-4`),
# and without traces at the fixed 0.1 s step (the tolerance taken out); each timed
# RUNS times (default 3), as wall time, cases/s and peak resident memory. A timed release run,
# not a test: the figures depend on the machine's load, so run it on a quiet machine and
# compare builds alternately in the same hour.
#   EVTOL=path/to/evtol RUNS=5 bash benches/throughput.sh
set -euo pipefail
cd "$(dirname "$0")/.."
evtol="${EVTOL:-${CARGO_TARGET_DIR:-target}/release/evtol}"
runs="${RUNS:-3}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The fixed-step variant: the shipped sweep without its tolerance.
sed -e "s#^catalog = \"../catalog\"#catalog = \"$PWD/catalog\"#" -e '/^tolerance = /d' \
    pipelines/fleet-sweep.toml > "$work/fleet-sweep-fixed.toml"
grep -q '^tolerance = 1e-4' pipelines/fleet-sweep.toml || { echo "fleet-sweep.toml has no tolerance = 1e-4" >&2; exit 1; }
measure() {
    local label=$1 pipeline=$2
    shift 2
    for _ in $(seq "$runs"); do
        rm -rf "$work/out" # outside the timing: replacing a traced run's 330 MB would be counted
        /usr/bin/time -o "$work/time" -f "%e %M" "$evtol" run "$pipeline" --out "$work/out" --force --quiet "$@" \
            || [ $? -eq 3 ] # the sweep's light, fast VX4-like variants fail by design
        read -r wall kb < <(tail -n 1 "$work/time")
        awk -v l="$label" -v w="$wall" -v kb="$kb" 'BEGIN { printf "%-32s %6.2f s  %6.0f cases/s  %4.0f MB\n", l, w, 1200 / w, kb / 1024 }'
    done
}
measure "traces, 2 threads" pipelines/fleet-sweep.toml --threads 2
measure "traces, 1 thread" pipelines/fleet-sweep.toml --threads 1
measure "no traces (1e-4), 2 threads" pipelines/fleet-sweep.toml --no-traces --threads 2
measure "no traces, 0.1 s, 2 threads" "$work/fleet-sweep-fixed.toml" --no-traces --threads 2
