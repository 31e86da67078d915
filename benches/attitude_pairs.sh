#!/usr/bin/env bash
# The solved attitude's time against the level one's, in pairs (docs/model.md, "The cost"): each
# aircraft's main mission and reserve at fixed 0.1 s steps, summaries only, one thread, 101 cases
# (cruise at 60-70 m/s) flown held level and then solved, PAIRS times (default 7). A pair's
# ratio is of the CPU times of its two runs, less each law's start-up (a run of one case), so
# the machine's load, which moves a time by a third from minute to minute on a VM, moves both
# runs of a pair alike; the median of the pairs is the figure. A timed release run, not a test.
#   EVTOL=path/to/evtol AIRCRAFT="alia-250-like vx4-like" PAIRS=7 bash benches/attitude_pairs.sh
set -euo pipefail
cd "$(dirname "$0")/.."
evtol="${EVTOL:-${CARGO_TARGET_DIR:-target}/release/evtol}"
aircraft="${AIRCRAFT:-alia-250-like vx4-like}"
pairs="${PAIRS:-7}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source benches/pipeline.sh
cpu() { # pipeline file: user + system seconds
    rm -rf "$work/out"
    /usr/bin/time -o "$work/time" -f "%U %S" "$evtol" run "$1" --threads 1 --quiet --no-traces --out "$work/out" \
        > "$work/log" 2>&1 || { cat "$work/log" >&2; echo "a case failed: $1" >&2; exit 1; }
    awk '{ print $1 + $2 }' "$work/time"
}
speeds=$(seq -s, 60 0.1 70)
printf "%-16s %s\n" aircraft "solved / level, per pair (start-up taken out), median"
for a in $aircraft; do
    for law in level solved; do
        pipeline "$a" "$law" "$speeds" > "$work/$law.toml"
        pipeline "$a" "$law" 70 > "$work/$law-one.toml"
    done
    ratios=()
    for _ in $(seq "$pairs"); do
        l=$(cpu "$work/level.toml")
        s=$(cpu "$work/solved.toml")
        l1=$(cpu "$work/level-one.toml")
        s1=$(cpu "$work/solved-one.toml")
        ratios+=("$(awk -v l="$l" -v s="$s" -v l1="$l1" -v s1="$s1" 'BEGIN { printf "%.2f", (s - s1) / (l - l1) }')")
    done
    median=$(printf "%s\n" "${ratios[@]}" | sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }')
    printf "%-16s %s  median %s\n" "$a" "${ratios[*]}" "$median"
done
