"""Loads a recording with the Python rerun-sdk of the crate's version (0.36.3), through a local
server, and checks it against what the Rust run printed: `recording: FILE (N entities, M rows)`.

    python3 .ci/rerun_check.py FILE.rrd PRINTED_OUTPUT
"""
import re
import sys
import warnings

import rerun as rr
from rerun.experimental import RrdReader

path, printed = sys.argv[1], open(sys.argv[2]).read()
m = re.search(r"recording: .* \((\d+) entities, (\d+) rows\)", printed)
if not m:
    sys.exit(f"no recording line in {sys.argv[2]}")
entities, rows = int(m.group(1)), int(m.group(2))
passed = failed = 0
with rr.server.Server(host="127.0.0.1", datasets={"run": [path]}) as server:
    dataset = server.client().get_dataset("run")
    schema = dataset.schema()
    paths = sorted(p for p in schema.entity_paths() if not p.startswith("/__"))
    ok = len(paths) == entities
    passed, failed = passed + ok, failed + (not ok)
    print(f"entities: {len(paths)} in the file, {entities} printed")
    index = [c.name for c in schema.index_columns()]
    ok = "mission_time" in index
    passed, failed = passed + ok, failed + (not ok)
    print(f"timelines: {index}")
    n = dataset.reader(index="mission_time").count()
    ok = 0 < n <= rows
    passed, failed = passed + ok, failed + (not ok)
    print(f"rows on the mission_time timeline: {n} (of {rows} logged)")
# The footer (its manifest): no warning on opening, and the lazy store reads it.
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    store = RrdReader(path).store()
ok = not caught
passed, failed = passed + ok, failed + (not ok)
print(f"RrdReader.store(): {store}, {len(caught)} warnings{''.join(' / ' + str(w.message) for w in caught)}")
print(f"rerun: {passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
