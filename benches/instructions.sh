#!/usr/bin/env bash
# Instructions per case, held level and with the pitch solved (docs/model.md, "The cost"): each
# aircraft's main mission and reserve at fixed 0.1 s steps, summaries only, one thread, counted
# by valgrind's callgrind. A count moves by under 1 % with the machine's load (a pool thread's
# waiting), so two builds, or the two laws, compare however noisy the machine; the time they
# take does not follow the count exactly (memory, libm), so criterion's timings stay the measure
# of speed. Per case:
# a run of four cases (cruise at 67-70 m/s) less a run of one (70 m/s), over three: the start-up
# cancels.
#   EVTOL=path/to/evtol AIRCRAFT="alia-250-like vx4-like" bash benches/instructions.sh
set -euo pipefail
cd "$(dirname "$0")/.."
evtol="${EVTOL:-${CARGO_TARGET_DIR:-target}/release/evtol}"
aircraft="${AIRCRAFT:-alia-250-like s4-like vx4-like generic-tilt}"
command -v valgrind >/dev/null || { echo "needs valgrind (apt-get install valgrind)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source benches/pipeline.sh
count() { # pipeline file
    rm -rf "$work/out"
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$evtol" run "$1" --threads 1 --quiet --no-traces \
        --out "$work/out" > "$work/log" 2>&1 || { cat "$work/log" >&2; echo "a case failed: $1" >&2; exit 1; }
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$work/log"
}
printf "%-16s %14s %14s %7s\n" aircraft level solved ratio
declare -A per # instructions per case, by law
for a in $aircraft; do
    for law in level solved; do
        pipeline "$a" "$law" 70 > "$work/one.toml"
        pipeline "$a" "$law" 70,69,68,67 > "$work/four.toml"
        one=$(count "$work/one.toml")
        four=$(count "$work/four.toml")
        per[$law]=$(( (four - one) / 3 ))
    done
    awk -v a="$a" -v l="${per[level]}" -v s="${per[solved]}" \
        'BEGIN { printf "%-16s %12.2f M %12.2f M %6.2fx\n", a, l / 1e6, s / 1e6, s / l }'
done
