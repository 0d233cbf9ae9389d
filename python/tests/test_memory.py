"""fly_many within memory: a call whose table cannot fit is refused up front with a
MemoryError that names the table's size (the interpreter lives on), and that size is an
upper bound close to what pyarrow measures of a real table."""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap

import numpy as np

import reentry

CAPPED = """
import resource
import numpy as np
import reentry

# An address-space cap (ulimit -v) 1 GiB above what the interpreter has mapped.
mapped = int(open("/proc/self/status").read().split("VmSize:")[1].split()[0]) * 1024
resource.setrlimit(resource.RLIMIT_AS, (mapped + 2**30, resource.RLIM_INFINITY))
try:
    reentry.fly_many({"gamma_deg": np.full(10_000_000, -6.13)}, vehicle="truncated-sphere",
                     alpha_deg=-20)
    print("flown")
except MemoryError as e:
    print("MemoryError:", e)
t = reentry.fly_many({"gamma_deg": np.full(1000, -6.13)}, vehicle="truncated-sphere",
                     alpha_deg=-20)
print("alive", t.num_rows)
"""

SIZE = re.compile(r"10,000,000 rows make a table of up to ([0-9.]+) GB \(([0-9]+) bytes a row\)")


def test_fly_many_beyond_an_address_space_cap_is_a_memory_error():
    p = subprocess.run([sys.executable, "-c", textwrap.dedent(CAPPED)], capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, (p.returncode, p.stderr[-2000:])
    assert "alive 1000" in p.stdout, p.stdout
    line = next(l for l in p.stdout.splitlines() if l.startswith("MemoryError:"))
    assert "under its address-space limit (ulimit -v)" in line, line
    m = SIZE.search(line)
    assert m, line
    table_gb, per_row = float(m.group(1)), int(m.group(2))
    assert abs(table_gb - per_row * 1e7 / 1e9) < 0.01
    # pyarrow's own count of a table of rows whose message is the longest one a case that
    # did not fail carries (84 bytes: a guided skip-out that comes back after the time
    # limit), and of rows without one: the estimate bounds the first closely from above.
    longest = reentry.fly_many({"gamma_deg": np.full(64, -5.507537688442211)},
                               vehicle="truncated-sphere", alpha_deg=-7.537688442211056,
                               guidance="predictor-corrector", target_downrange_km=3000)
    assert set(longest.column("message").to_pylist()) == {
        "climbed through the skip-out altitude on an arc that comes back after the time limit"}
    landed = reentry.fly_many({"gamma_deg": np.full(64, -6.5)}, vehicle="truncated-sphere",
                              alpha_deg=-5, guidance="predictor-corrector",
                              target_downrange_km=3000)
    assert set(landed.column("status").to_pylist()) == {"landed"}
    upper = longest.nbytes / longest.num_rows
    assert landed.nbytes / landed.num_rows < upper <= per_row < 1.05 * upper
