#!/usr/bin/env python3
"""What pandas does to a campaign part, and whether a repaired campaign is the clean one.

Usage:
    python tests/python/check_repair.py rewrite PART
        Rewrites PART as a pandas user would: read it, turn the `vehicle` category into plain
        strings, write it back with pandas' defaults (pyarrow, Snappy).
    python tests/python/check_repair.py compare CLEAN REPAIRED
        With DuckDB, the `cases` and `trajectories` tables of the two campaign directories hold
        the same rows: `EXCEPT ALL` is empty both ways (duplicates count), and the row counts
        agree. Prints one line per check, then `N passed, M failed`; exits 1 on any failure.
"""

import os
import sys

import duckdb
import pandas as pd
import pyarrow.parquet as pq

from checks import Checks


def rewrite(part):
    df = pd.read_parquet(part)
    df["vehicle"] = df["vehicle"].astype(str)
    df.to_parquet(part)
    meta = pq.read_metadata(part)
    print(f"rewrote {part}: {meta.num_rows} rows, created by {meta.created_by}, "
          f"codec {meta.row_group(0).column(0).compression}")


def compare(clean, repaired):
    c = Checks()
    con = duckdb.connect()
    for table in ["cases", "trajectories"]:
        a = os.path.join(clean, table, "*.parquet")
        b = os.path.join(repaired, table, "*.parquet")
        # Only the columns both tables share by definition: the whole row.
        q = "SELECT count(*) FROM (SELECT * FROM read_parquet('{}') EXCEPT ALL SELECT * FROM read_parquet('{}'))"
        a_not_b = con.execute(q.format(a, b)).fetchone()[0]
        b_not_a = con.execute(q.format(b, a)).fetchone()[0]
        na = con.execute(f"SELECT count(*) FROM read_parquet('{a}')").fetchone()[0]
        nb = con.execute(f"SELECT count(*) FROM read_parquet('{b}')").fetchone()[0]
        c.check(f"{table}: clean EXCEPT ALL repaired is empty", a_not_b == 0, f"{a_not_b} rows")
        c.check(f"{table}: repaired EXCEPT ALL clean is empty", b_not_a == 0, f"{b_not_a} rows")
        c.check(f"{table}: the same row count ({na})", na == nb and na > 0, f"{na} vs {nb}")
    return c.summary()


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "rewrite":
        rewrite(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "compare":
        sys.exit(compare(sys.argv[2], sys.argv[3]))
    else:
        sys.exit(__doc__)
