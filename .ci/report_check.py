"""Opens a run's report.html in headless Chromium, as a person would in a browser: the page
renders (a screenshot that is not blank), the fleet table is there with a row per fleet row, the
comparison section is there when asked for, and the browser logs no console error."""
import subprocess
import sys
import tempfile
from pathlib import Path

import polars as pl
from PIL import Image

run, shot = Path(sys.argv[1]), Path(sys.argv[2])
want_comparison = len(sys.argv) > 3 and sys.argv[3] == "--compared"
page = (run / "report.html").resolve()
base = ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"]
with tempfile.TemporaryDirectory() as profile:
    flags = base + [f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0"]
    dom = subprocess.run(flags + ["--dump-dom", page.as_uri()], capture_output=True, text=True, timeout=120)
    png = subprocess.run(
        flags + ["--window-size=1400,1800", f"--screenshot={shot}", page.as_uri()],
        capture_output=True, text=True, timeout=120,
    )
for r in (dom, png):
    assert r.returncode == 0, r.stderr[-2000:]
    console = [l for l in r.stderr.splitlines() if "CONSOLE" in l or "Uncaught" in l]
    assert not console, console
html = dom.stdout
fleet = pl.read_parquet(run / "fleet.parquet")
assert 'id="fleet"' in html, "no fleet table"
rows = html.count("<tr")  # the header and one per fleet row
assert rows == fleet.height + 1, (rows, fleet.height)
for a in fleet["aircraft"].unique():
    assert a in html, a
if want_comparison:
    assert 'id="comparison"' in html, "no comparison section"
img = Image.open(shot).convert("L")
lo, hi = img.getextrema()
colours = len(img.getcolors(maxcolors=1 << 16) or [])
assert hi - lo > 100 and colours > 20, f"blank screenshot: {lo}..{hi}, {colours} grey levels"
print(f"report: {fleet.height} fleet rows, screenshot {img.size[0]}x{img.size[1]} with {colours} grey levels, no console errors")
