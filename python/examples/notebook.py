"""The worked example of docs/python.md, cell by cell (run from the repository's top)."""

# --- 1. One case: the fields of `reentry case --json`
import reentry

r = reentry.fly("truncated-sphere", alpha_deg=-5, gamma_deg=-6.5)
print(r["status"], round(r["g_max_entry"], 3), "g,", round(r["heat_load_j_cm2"], 1), "J/cm2,",
      round(r["tps_fraction_pct"], 3), "% TPS,", round(r["downrange_km"], 1), "km")

# --- 2. A gamma scan with fly_many: one row per case, the cases table's columns
import numpy as np

scan = reentry.fly_many({"gamma_deg": np.linspace(-7.5, -5.0, 11)},
                        vehicle="truncated-sphere", alpha_deg=-5)
df = scan.to_pandas()
print(df[["gamma_deg", "status", "g_max_entry", "heat_load_j_cm2", "tps_fraction_pct"]]
      .round(3).to_string(index=False))

# --- 3. The 9 g boundary: the entry angle at which G_max reaches the limit
from scipy.optimize import brentq

def excess_g(gamma_deg: float) -> float:
    return reentry.fly("truncated-sphere", -5, gamma_deg)["g_max_entry"] - 9.0

gamma_9g = brentq(excess_g, -7.5, -6.25, xtol=1e-6)
print(f"G_max = 9 g at gamma = {gamma_9g:.4f} deg")

# --- 4. A campaign, run with its checkpoints, then queried with DuckDB
import duckdb

out = reentry.run("campaigns/paper-figs-8-10.toml", output="outputs/paper-figs-8-10",
                  progress=False)
cases = reentry.read(out)   # verified: an incomplete or damaged campaign is refused
print(duckdb.sql("""
    SELECT vehicle, count(*) AS cases, count(*) FILTER (survivable) AS survivable,
           round(min(tps_fraction_pct) FILTER (survivable), 3) AS best_tps_pct
    FROM cases GROUP BY vehicle ORDER BY vehicle
"""))
summary = reentry.report(out)   # `reentry report --json`
print([r["vehicle"] for r in summary["ranking"]], summary["ours"]["ranking_matches_paper"])
