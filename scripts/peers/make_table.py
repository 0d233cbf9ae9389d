"""Write the 100 m US 1976 density table (from `fluids`) that the Python peers read.

Usage: make_table.py PATH
"""

import sys

import common

if __name__ == "__main__":
    rows = common.write_table(sys.argv[1])
    print(f"table: {len(rows)} rows, 0-{common.TABLE_TOP_M / 1e3:.0f} km every {common.TABLE_STEP_M:.0f} m -> {sys.argv[1]}", file=sys.stderr)
