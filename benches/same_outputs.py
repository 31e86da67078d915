#!/usr/bin/env python3
"""Whether two builds write the same outputs: runs each shipped study pipeline with both
binaries and compares every Parquet file they write, value for value (nulls and NaN included),
with its key-value metadata (the crate version aside), and the set of files. For a change that
should not change any result (a refactoring); exits 1 on the first difference it lists. Columns
the new build adds are listed, not counted: the old columns must still be equal.

    python3 benches/same_outputs.py OLD_EVTOL NEW_EVTOL [PIPELINE ...]

Needs pyarrow. With PIPELINES_CHANGED=1 the pipeline files' hash is not compared (for a change
that edits them without changing what they fly; the old binary may then be a wrapper that runs
in a tree of the old pipelines). Default pipelines: fleet, fleet-sweep (traced and --no-traces), feasibility,
oei, optimal-transition, tilt-study, transition-study, hot-and-high, wat, takeoff."""

import subprocess
import sys
import tempfile
from pathlib import Path

import os

import pyarrow.parquet as pq

# Metadata that may differ between two builds.
SKIP = {b"evtol.version"} | ({b"evtol.pipeline_sha256"} if os.environ.get("PIPELINES_CHANGED") == "1" else set())

RUNS = {
    "fleet": ["pipelines/fleet.toml"],
    "fleet-sweep": ["pipelines/fleet-sweep.toml"],
    "fleet-sweep-no-traces": ["pipelines/fleet-sweep.toml", "--no-traces"],
    "feasibility": ["pipelines/feasibility.toml"],
    "oei": ["pipelines/oei.toml"],
    "optimal-transition": ["pipelines/optimal-transition.toml"],
    "optimal-in-volume": ["pipelines/optimal-in-volume.toml"],
    "tilt-study": ["pipelines/tilt-study.toml"],
    "transition-study": ["pipelines/transition-study.toml"],
    "hot-and-high": ["pipelines/hot-and-high.toml"],
    "wat": ["pipelines/wat.toml"],
    "takeoff": ["pipelines/takeoff.toml"],
}


def run(evtol, args, out):
    code = subprocess.run([evtol, "run", *args, "--out", str(out), "--quiet"]).returncode
    if code not in (0, 3):  # 3: some cases fail by design (fleet-sweep's light, fast VX4 variants)
        sys.exit(f"{evtol} {' '.join(args)}: exit {code}")
    return code


def parquet_files(d):
    return sorted(p.relative_to(d) for p in d.rglob("*.parquet") if not p.name.startswith("."))


# Columns the new build adds, and where (printed once per run).
ADDED = {}


def differences(a, b):
    fa, fb = parquet_files(a), parquet_files(b)
    if fa != fb:
        yield f"files differ: only old {sorted(set(fa) - set(fb))}, only new {sorted(set(fb) - set(fa))}"
        return
    for rel in fa:
        ta, tb = pq.read_table(a / rel), pq.read_table(b / rel)
        added = [c for c in tb.column_names if c not in ta.column_names]
        if added and all(c in tb.column_names for c in ta.column_names):
            ADDED.setdefault(tuple(added), set()).add(rel.parts[0])
            tb = tb.select(ta.column_names).replace_schema_metadata(tb.schema.metadata)
            ma = {k: v for k, v in (ta.schema.metadata or {}).items() if k not in SKIP}
            mb = {k: v for k, v in (tb.schema.metadata or {}).items() if k not in SKIP}
            if ma != mb:
                keys = sorted(k.decode() for k in set(ma) | set(mb) if ma.get(k) != mb.get(k))
                ADDED.setdefault(tuple(added), set()).add(f"{rel.parts[0]} (metadata {keys})")
                tb = tb.replace_schema_metadata(ta.schema.metadata)
        if ta.schema.remove_metadata() != tb.schema.remove_metadata():
            yield f"{rel}: schema {ta.schema} != {tb.schema}"
            continue
        if not ta.equals(tb):
            cols = [c for c in ta.column_names if not ta[c].equals(tb[c])]
            yield f"{rel}: values differ in {cols}"
        ma = {k: v for k, v in (ta.schema.metadata or {}).items() if k not in SKIP}
        mb = {k: v for k, v in (tb.schema.metadata or {}).items() if k not in SKIP}
        if ma != mb:
            keys = sorted(k.decode() for k in set(ma) | set(mb) if ma.get(k) != mb.get(k))
            yield f"{rel}: metadata differs in {keys}"


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    old, new, names = sys.argv[1], sys.argv[2], sys.argv[3:] or list(RUNS)
    bad = 0
    with tempfile.TemporaryDirectory() as work:
        for name in names:
            a, b = Path(work) / f"{name}-old", Path(work) / f"{name}-new"
            codes = run(old, RUNS[name], a), run(new, RUNS[name], b)
            ADDED.clear()
            found = list(differences(a, b))
            if codes[0] != codes[1]:
                found.insert(0, f"exit codes differ: {codes}")
            files = len(parquet_files(a))
            print(f"{name}: {files} Parquet files, " + ("identical" if not found else f"{len(found)} differences"))
            for cols, where in ADDED.items():
                print(f"  adds {list(cols)} in {sorted(where)}")
            for f in found[:20]:
                print(f"  {f}")
            bad += bool(found)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
