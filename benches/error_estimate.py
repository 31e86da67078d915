#!/usr/bin/env python3
"""How well `energy_error_kwh` estimates a segment's error: fleet-sweep's 1,200 cases flown
summaries only with steps sized by `tolerance = 1e-4` (as shipped), and at the fixed 0.1 s
step, each against a 0.01 s reference; over every transient segment of the rows that fly, the
share whose error against the reference passes the reported estimate, and by how much at most.
A release run (a minute or two on 2 cores), not a test: docs/model.md quotes its output.

    python3 benches/error_estimate.py [EVTOL]

Needs pyarrow."""

import re
import subprocess
import sys
import tempfile
from pathlib import Path

import pyarrow.parquet as pq

ROOT = Path(__file__).resolve().parent.parent
KEYS = ("aircraft", "case", "mission", "landing", "segment")


def variant(work, name, dt, tolerance):
    """fleet-sweep.toml with its own catalog path, step and tolerance (None: fixed steps)."""
    text = (ROOT / "pipelines" / "fleet-sweep.toml").read_text()
    text = text.replace('catalog = "../catalog"', f'catalog = "{ROOT / "catalog"}"')
    text = re.sub(r"(?m)^dt_s = .*$", f"dt_s = {dt}", text)
    text = re.sub(r"(?m)^tolerance = .*$", f"tolerance = {tolerance}" if tolerance else "", text)
    p = Path(work) / f"{name}.toml"
    p.write_text(text)
    return p


def segments(evtol, pipeline, out):
    code = subprocess.run([evtol, "run", str(pipeline), "--out", str(out), "--no-traces", "--quiet"]).returncode
    if code not in (0, 3):  # 3: the sweep's light, fast VX4-like variants fail by design
        sys.exit(f"{pipeline}: exit {code}")
    t = pq.read_table(out / "segments.parquet").to_pylist()
    status = {(r["aircraft"], r["case"], r["mission"], r["landing"]): r["status"]
              for r in pq.read_table(out / "summary.parquet").to_pylist()}
    return {tuple(r[k] for k in KEYS): r for r in t
            if r["segment"] != "cruise" and status[tuple(r[k] for k in KEYS[:4])] == "ok"}


def report(label, flown, reference):
    rows = [(flown[k], reference[k]) for k in flown if k in reference]
    for which, keep in [("transient segments", lambda s: True),
                        ("transition segments", lambda s: s.startswith("transition"))]:
        sel = [(a, b) for a, b in rows if keep(a["segment"])]
        # Past the estimate by more than rounding (1e-9 of the segment's energy).
        over = [(abs(a["energy_kwh"] - b["energy_kwh"]), a["energy_error_kwh"], a) for a, b in sel
                if abs(a["energy_kwh"] - b["energy_kwh"]) > a["energy_error_kwh"] + 1e-9 * abs(b["energy_kwh"])]
        worst = max(over, key=lambda o: o[0] / max(o[1], 1e-300), default=None)
        worst_rel = max((abs(a["energy_kwh"] - b["energy_kwh"]) / abs(b["energy_kwh"]) for a, b in sel), default=0)
        line = f"{label}: {which}: error at most {worst_rel:.1e} of the energy; {len(over)} of {len(sel)} past the estimate"
        if worst:
            e, est, a = worst
            line += (f", at most {e / max(est, 1e-300):.2f}x ({a['aircraft']} {a['mission']} {a['segment']}: "
                     f"{e:.2e} kWh against {est:.2e})")
        print(line)


def main():
    evtol = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "release" / "evtol")
    with tempfile.TemporaryDirectory() as work:
        w = Path(work)
        reference = segments(evtol, variant(w, "reference", 0.01, None), w / "reference")
        report("tolerance 1e-4", segments(evtol, variant(w, "tolerance", 0.1, "1e-4"), w / "tolerance"), reference)
        report("fixed 0.1 s", segments(evtol, variant(w, "fixed", 0.1, None), w / "fixed"), reference)


if __name__ == "__main__":
    main()
