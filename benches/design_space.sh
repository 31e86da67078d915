#!/usr/bin/env bash
# The design space (docs/performance.md): pipelines/design-space.toml's 101,376 designs, each
# sized by mass closure, held level as shipped; the same with the attitude solved, over one of
# its twelve cruise speeds (8,448 designs); and a sixth of the level space (two of its twelve cruise
# speeds, where most designs close), to show the memory flat in the number of designs. Each as wall time, designs/s and
# peak resident memory. A timed release run, not a test: run it on a quiet machine.
#   EVTOL=path/to/evtol bash benches/design_space.sh
set -euo pipefail
cd "$(dirname "$0")/.."
evtol="${EVTOL:-${CARGO_TARGET_DIR:-target}/release/evtol}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ship=pipelines/design-space.toml
grep -q '^attitude = "level"' "$ship" || { echo "$ship is not held level" >&2; exit 1; }
at_home() { sed -e "s#^catalog = \"../catalog\"#catalog = \"$PWD/catalog\"#" "$@"; }
at_home "$ship" > "$work/level.toml"
at_home -e 's/^attitude = "level"/attitude = "solved"/' \
    -e 's/^"mission.cruise_speed_mps" = .*/"mission.cruise_speed_mps" = [62]/' "$ship" > "$work/solved.toml"
at_home -e 's/^"mission.cruise_speed_mps" = .*/"mission.cruise_speed_mps" = [62, 71]/' "$ship" > "$work/small.toml"
measure() {
    local label=$1 pipeline=$2
    rm -rf "$work/out"
    /usr/bin/time -o "$work/time" -f "%e %M" "$evtol" run "$pipeline" --out "$work/out" --quiet \
        || [ $? -eq 3 ] # designs that close no mass are rows that say why
    read -r wall kb < <(tail -n 1 "$work/time")
    local n
    n=$(python3 -c 'import polars as pl, sys; print(pl.scan_parquet(sys.argv[1]).select(pl.len()).collect().item())' \
        "$work/out/sizing.parquet")
    awk -v l="$label" -v w="$wall" -v kb="$kb" -v n="$n" \
        'BEGIN { printf "%-34s %7d designs %7.1f s %7.0f designs/s %5.0f MB\n", l, n, w, n / w, kb / 1024 }'
}
measure "level, the whole space" "$work/level.toml"
measure "level, two cruise speeds" "$work/small.toml"
measure "solved, one cruise speed" "$work/solved.toml"
