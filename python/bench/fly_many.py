"""Throughput of `reentry.fly_many` against the command-line campaign runner on the same
cases, and the per-call overhead of `reentry.fly` (docs/performance.md, "Python").

    scripts/python-test.sh -k nothing     # builds and installs the package (or pip install ./python)
    .venv/bin/python python/bench/fly_many.py [--cases 100000] [--repeat 3] [--bin target/release/reentry]

Both sides fly the same grid of (alpha, gamma) on one vehicle, on every core: the command
line writes its Parquet parts and journal as a campaign does; fly_many converts its input,
flies, and builds the pyarrow table. Medians of --repeat runs.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import reentry

REPO = Path(__file__).resolve().parents[2]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--bin", default=str(REPO / "target" / "release" / "reentry"))
    a = ap.parse_args()

    n_alpha = 100
    n_gamma = max(1, math.ceil(a.cases / n_alpha))
    cases = n_alpha * n_gamma
    work = Path(tempfile.mkdtemp(prefix="reentry-bench-"))
    spec = work / "bench.toml"
    spec.write_text(
        f"""
name = "bench-fly-many"
seed = 1
vehicles = ["truncated-sphere"]
[design]
kind = "grid"
[factors]
alpha_deg = {{ start = -25.0, stop = -5.0, count = {n_alpha} }}
gamma_deg = {{ start = -7.5, stop = -5.5, count = {n_gamma} }}
[output]
batch_size = 10000
"""
    )

    def cli_run() -> float:
        t0 = time.perf_counter()
        subprocess.run(
            [a.bin, "run", str(spec), "--output", str(work / "cli"), "--fresh", "--quiet"],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        return time.perf_counter() - t0

    cli_run()  # warm the page cache and the binary
    table = reentry.read(work / "cli")
    design = {k: table.column(k).to_numpy() for k in ("alpha_deg", "gamma_deg")}
    reentry.fly_many({k: v[:100] for k, v in design.items()}, vehicle="truncated-sphere")

    # Interleaved, so that a drift of the machine's speed falls on both alike.
    cli_times, py_times = [], []
    for _ in range(a.repeat):
        cli_times.append(cli_run())
        t0 = time.perf_counter()
        flown = reentry.fly_many(design, vehicle="truncated-sphere")
        py_times.append(time.perf_counter() - t0)
    assert flown.column("g_max_entry").equals(table.column("g_max_entry"))

    calls = 2000
    t0 = time.perf_counter()
    for i in range(calls):
        reentry.fly("truncated-sphere", -20.0, -6.13)
    per_call = (time.perf_counter() - t0) / calls
    kernel = reentry.fly("truncated-sphere", -20.0, -6.13, repeat=201)[
        "median_time_per_trajectory_us"
    ]

    cli_rate = cases / statistics.median(cli_times)
    py_rate = cases / statistics.median(py_times)
    print(
        json.dumps(
            {
                "cases": cases,
                "cores": os.cpu_count(),
                "cli_run_median_s": statistics.median(cli_times),
                "cli_cases_per_s": cli_rate,
                "fly_many_median_s": statistics.median(py_times),
                "fly_many_cases_per_s": py_rate,
                "fly_many_vs_cli": py_rate / cli_rate,
                "fly_many_vs_cli_pairs_median": statistics.median(
                    c / p for c, p in zip(cli_times, py_times)
                ),
                "fly_call_us": per_call * 1e6,
                "fly_kernel_us": kernel,
                "fly_overhead_us": per_call * 1e6 - kernel,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
