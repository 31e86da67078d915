"""docs/figures/rotor_validation.png: the blade-element rotor (rotor study outputs) against the
measured rotors of catalog/validation/measured/.

    for p in apce-10x5 apce-10x7 knight-hefner-1937 landgrebe-1971; do
        evtol run pipelines/validation/$p.toml --out outputs/validation/$p --quiet
    done
    python3 docs/validation_figure.py outputs/validation docs/figures/rotor_validation.png
"""
import csv, pathlib, sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import polars as pl

runs, out = pathlib.Path(sys.argv[1]), sys.argv[2]
measured = pathlib.Path("catalog/validation/measured")


def rows(name):
    lines = [l for l in open(measured / name) if not l.startswith("#") and l.strip()]
    return list(csv.DictReader(lines))


fig, ax = plt.subplots(2, 3, figsize=(16, 9))
colors = {4000: "tab:red", 5000: "tab:green", 6000: "tab:blue"}
for col, prop in enumerate(["apce_10x5", "apce_10x7"]):
    model = pl.read_parquet(runs / prop.replace("_", "-") / "rotor.parquet")
    for rpm, c in colors.items():
        m = model.filter(pl.col("rpm") == rpm).sort("advance_ratio")
        ax[0, col].plot(m["advance_ratio"], m["ct"], color=c, label=f"model {rpm} rpm")
        ax[0, col].plot(m["advance_ratio"], m["cp"], color=c, ls="--")
    for f in sorted(measured.glob(f"{prop}_perf_*.csv")):
        rpm = int(f.stem.rsplit("_", 1)[1])
        c = colors[min(colors, key=lambda r: abs(r - rpm))]
        d = rows(f.name)
        j = [float(r["j"]) for r in d]
        ax[0, col].plot(j, [float(r["ct"]) for r in d], "o", color=c, ms=3)
        ax[0, col].plot(j, [float(r["cp"]) for r in d], "s", color=c, ms=3, mfc="none")
    s = rows(f"{prop}_static.csv")
    ax[0, col].plot([0] * len(s), [float(r["ct"]) for r in s], "k^", ms=3, label="measured static")
    ax[0, col].plot([0] * len(s), [float(r["cp"]) for r in s], "k^", ms=3, mfc="none")
    ax[0, col].set(title=f"{prop} (UIUC): C_T (o, -) and C_P (s, --)", xlabel="J = V / (n D)", ylim=(-0.02, 0.13))
    ax[0, col].axhline(0, color="grey", lw=0.5)
    ax[0, col].legend(fontsize=8)

kh = pl.read_parquet(runs / "knight-hefner-1937" / "rotor.parquet")
data = rows("knight_hefner_1937_hover.csv")
for blades, c in zip([2, 3, 4, 5], ["tab:red", "tab:green", "tab:blue", "tab:purple"]):
    m = kh.filter(pl.col("group") == f"blades_{blades}").sort("collective_deg")
    d = [r for r in data if int(r["n_blades"]) == blades]
    ax[0, 2].plot(m["collective_deg"], m["ct_sigma"], color=c, label=f"{blades} blades")
    ax[0, 2].plot([float(r["collective_deg"]) for r in d], [float(r["CT_over_sigma"]) for r in d], "o", color=c, ms=4)
    ax[1, 0].plot(m["ct_sigma"], m["cp_sigma"], color=c, label=f"{blades} blades")
    ax[1, 0].plot([float(r["CT_over_sigma"]) for r in d], [float(r["CP_over_sigma"]) for r in d], "o", color=c, ms=4)
ax[0, 2].set(title="Knight & Hefner (NACA TN-626) hover: C_T/sigma", xlabel="collective, deg")
ax[1, 0].set(title="Knight & Hefner: C_P/sigma against C_T/sigma", xlabel="C_T/sigma")
ax[0, 2].legend(fontsize=8)
ax[1, 0].legend(fontsize=8)

lg = pl.read_parquet(runs / "landgrebe-1971" / "rotor.parquet")
data = rows("landgrebe_1971_hover.csv")
for blades, c in zip([2, 4, 6, 8], ["tab:red", "tab:green", "tab:blue", "tab:purple"]):
    m = lg.filter((pl.col("group") == f"blades_{blades}") & (pl.col("rpm") == 2999)).sort("collective_deg")
    d = [r for r in data if int(r["n_blades"]) == blades and float(r["tip_speed_fps"]) == 700.0]
    ax[1, 1].plot(m["collective_deg"], m["ct_sigma"], color=c, label=f"{blades} blades")
    stall = [r for r in d if "STALL" in r["note"]]
    calm = [r for r in d if "STALL" not in r["note"]]
    ax[1, 1].plot([float(r["collective_deg"]) for r in calm], [float(r["CT"]) / float(r["solidity"]) for r in calm], "o", color=c, ms=4)
    ax[1, 1].plot([float(r["collective_deg"]) for r in stall], [float(r["CT"]) / float(r["solidity"]) for r in stall], "x", color=c, ms=7)
    ax[1, 1].plot(m["collective_deg"], m["stalled_fraction"] * 0.2, color=c, ls=":", lw=1)
ax[1, 1].set(title="Landgrebe (TR-71-24) hover, 700 ft/s: C_T/sigma (x: flagged stall;\n dotted: model's stalled share x 0.2)", xlabel="collective, deg")
ax[1, 1].legend(fontsize=8)
ax[1, 2].axis("off")
ax[1, 2].text(0, 0.5, "Lines: the blade-element model (study = \"rotor\").\nMarkers: measurements, catalog/validation/measured/.\n"
              "Propeller runs are drawn in the colour of the\nnearest modelled rotor speed.", fontsize=11)
fig.tight_layout()
fig.savefig(out, dpi=90)
