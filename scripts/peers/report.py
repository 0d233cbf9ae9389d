"""Print the side-by-side table of scripts/bench-peers.sh from its JSON-lines results.

Usage: report.py RESULTS.jsonl MACHINE.json
Prints a plain-text table, then the same as Markdown between marker lines.
"""

import json
import sys

# shared/reference/README.md: AMAT 2.3.0, planar, to h = 10 km.
REFERENCE = {
    "tool": "AMAT (shared/reference)",
    "method": "published reference values",
    "stop": "h = 10 km",
    "heat_load_j_cm2": 10653.17,
    "peak_g": 9.57959,
    "peak_heat_rate_w_cm2": 144.463,
    "time_to_stop_s": 331.012,
}


def fmt_time(s):
    if s is None:
        return "–"
    if s < 1e-3:
        return f"{s * 1e6:.1f} µs"
    if s < 1.0:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.3f} s"


def fmt_ratio(x):
    if abs(x - 1.0) < 1e-12:
        return "1×"
    return f"{x:,.0f}×" if x >= 10 else f"{x:.1f}×"


def main():
    results = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
    machine = json.load(open(sys.argv[2]))
    base = next(r for r in results if r.get("baseline"))
    rows = []
    for r in results + [REFERENCE]:
        t = r.get("median_time_s")
        ratio = "–" if t is None else fmt_ratio(t / base["median_time_s"])
        c = r.get("median_cpu_s", r.get("mean_cpu_s"))
        cpu_ratio = "–" if c is None else fmt_ratio(c / base["mean_cpu_s"])
        rows.append(
            [
                r["tool"],
                r["method"],
                r.get("stop", "h = 10 km"),
                fmt_time(t),
                ratio,
                fmt_time(c),
                cpu_ratio,
                f"{r['heat_load_j_cm2']:.2f}",
                f"{r['peak_g']:.5f}",
                f"{r['peak_heat_rate_w_cm2']:.3f}",
                str(r.get("rhs_evals", "–")),
                str(r.get("repeats", "–")),
            ]
        )
    head = [
        "tool",
        "method, tolerance",
        "flown to",
        "wall / trajectory",
        "× reentry",
        "CPU / trajectory",
        "× reentry (CPU)",
        "heat load J/cm²",
        "peak g",
        "peak q̇ W/cm²",
        "RHS evals",
        "runs",
    ]
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(head)]
    line = lambda cells: "  ".join(c.ljust(w) for c, w in zip(cells, widths)).rstrip()
    print(line(head))
    print(line(["-" * w for w in widths]))
    for row in rows:
        print(line(row))
    print()
    print(f"machine: {machine['summary']}")
    print(f"versions: {machine['versions']}")
    print()
    print("<!-- bench-peers table: begin -->")
    print("| " + " | ".join(head) + " |")
    print("|" + "|".join("---" for _ in head) + "|")
    for row in rows:
        print("| " + " | ".join(row) + " |")
    print()
    print(f"Machine: {machine['summary']}. Versions: {machine['versions']}.")
    print("<!-- bench-peers table: end -->")


if __name__ == "__main__":
    main()
