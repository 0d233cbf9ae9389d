"""The planar reference case in reentry, through `reentry case --repeat N --json`.

reentry flies entry interface to splashdown (drogues at Mach 1, mains at Mach 0.5, quasi-steady
descent under the mains) in its own atmosphere (US 1976 below 75 km, 1962 from 80 km), so
its heat load is "to the ground"; the kernel's own median wall time per trajectory is used.

Usage: reentry_case.py BINARY RTOL REPEATS [baseline]   (prints one JSON line)
"""

import json
import re
import resource
import subprocess
import sys

import common

CASE = [
    "case", "--vehicle", "custom",
    "--cd", "1.818", "--cl", "0.1012626", "--area-m2", "17.7952", "--nose-radius-m", "5.745",
    "--alpha-deg", "0", "--gamma-deg", "-6.13", "--no-rotation", "--heating-k", "1.7415e-4",
]


def main():
    binary, rtol, repeats = sys.argv[1], sys.argv[2], int(sys.argv[3])
    args = [binary, *CASE, "--rtol", rtol, "--repeat", str(repeats)]
    # CPU time of the flights: a run with N timed flights (and one warm-up) less a run with
    # one flight, over N (the mean, not the median; process start and setup cancel out).
    def run(cmd):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        text = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        return text, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)

    one = [binary, *CASE, "--rtol", rtol, "--repeat", "1", "--json"]
    cpu_one = min(run(one)[1] for _ in range(3))
    text, cpu_all = run(args + ["--json"])
    out = json.loads(text)
    cpu_s = max(cpu_all - cpu_one, 0.0) / repeats
    us = out.get("median_time_per_trajectory_us")
    if us is None:
        # Older builds print the median only in the table form.
        text = subprocess.run(args, check=True, capture_output=True, text=True).stdout
        m = re.search(r"^time\s+([0-9.]+) us per trajectory", text, re.M)
        if not m:
            raise RuntimeError("reentry case printed no time per trajectory")
        us = float(m.group(1))
    version = subprocess.run([binary, "--version"], capture_output=True, text=True).stdout.strip()
    common.emit(
        {
            "tool": "reentry",
            "method": f"Dormand–Prince 5(4), rtol {float(rtol):g}",
            "stop": "splashdown",
            "median_time_s": us * 1e-6,
            "mean_cpu_s": cpu_s,
            "repeats": repeats,
            "heat_load_j_cm2": out["heat_load_j_cm2"],
            "peak_g": out["g_max_entry"],
            "peak_heat_rate_w_cm2": out["peak_heat_rate_w_cm2"],
            "steps": out["steps"],
            "rhs_evals": out["rhs_evals"],
            "status": out["status"],
            "baseline": len(sys.argv) > 4 and sys.argv[4] == "baseline",
            "versions": {"reentry": version},
        }
    )


if __name__ == "__main__":
    main()
