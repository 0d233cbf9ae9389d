#!/usr/bin/env python3
"""Interop check of a campaign's `cases` table against what the Rust side expects.

Usage: python tests/python/check_cases.py DIR EXPECTED_JSON

Reads DIR/cases/*.parquet with DuckDB (read_parquet over the glob) and with pandas
(pd.read_parquet on the DIR/cases directory, through pyarrow) and compares both against
EXPECTED_JSON:

    {"rows": N,
     "per_vehicle": {name: {"cases": n, "survivable": k,
                            "min_tps_fraction_pct": x or null,
                            "sum_heat_load_j_cm2": s}},
     "status_counts": {status: n},
     "columns": [names in order],
     "sample_rows": [{"case_id": ..., "vehicle": ..., "alpha_deg": ..., "gamma_deg": ...,
                      "heat_load_j_cm2": ..., "g_max_entry": ..., "status": ...,
                      "survivable": ..., "splash_latitude_deg": x or null}, ...],
     "metadata": {key: value}          (optional: checked against the Arrow schema metadata
                                        seen by pyarrow and the Parquet key-value metadata
                                        seen by DuckDB)}

Sample rows are compared exactly (floats with ==: Parquet round-trips f64 bit for bit);
aggregates within 1e-12 relative. Prints one line per check, then `N passed, M failed`;
exits 1 if any check failed.
"""

import glob
import json
import math
import os
import sys

import duckdb
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from checks import Checks

REL_TOL = 1e-12

UINT64_COLUMNS = {"case_id", "design_index", "steps", "rhs_evals"}
CATEGORY_COLUMNS = {"vehicle", "status", "guidance_law", "guidance_status"}
# Nullable counts of guided cases: DuckDB keeps their type, pandas makes them float64 (NaN
# where null) as it does every integer column with nulls.
NULLABLE_UINT_COLUMNS = {"bank_reversals": "UINTEGER", "guidance_predictions": "UBIGINT"}
BOOL_COLUMNS = {"survivable", "heating_extrapolated"}
# Null where the vehicle states no deploy envelope: DuckDB keeps BOOLEAN, pandas holds
# True/False/None as objects (or bool when no row is null).
NULLABLE_BOOL_COLUMNS = {"drogue_in_envelope"}
STRING_COLUMNS = {"message"}
LIST_COLUMNS = {"density_perturbation"}


def sql_string(s):
    return "'" + s.replace("'", "''") + "'"


def close(a, b):
    if a is None or b is None:
        return a is None and b is None
    if a == b:
        return True
    return abs(a - b) <= REL_TOL * max(abs(a), abs(b))


def is_null(x):
    return x is None or (isinstance(x, float) and math.isnan(x)) or x is pd.NA


def expected_duckdb_type(name):
    if name in NULLABLE_UINT_COLUMNS:
        return {NULLABLE_UINT_COLUMNS[name]}
    if name in UINT64_COLUMNS:
        return {"UBIGINT"}
    if name in CATEGORY_COLUMNS or name in STRING_COLUMNS:
        return {"VARCHAR"}
    if name in BOOL_COLUMNS or name in NULLABLE_BOOL_COLUMNS:
        return {"BOOLEAN"}
    if name in LIST_COLUMNS:
        return {"FLOAT[76]", "FLOAT[]"}
    return {"DOUBLE"}


def pandas_dtype_ok(name, dtype):
    if name in NULLABLE_UINT_COLUMNS:
        return str(dtype) in ("float64", "object", "UInt32", "UInt64", "uint32", "uint64")
    if name in UINT64_COLUMNS:
        return str(dtype) == "uint64"
    if name in CATEGORY_COLUMNS:
        return isinstance(dtype, pd.CategoricalDtype)
    if name in BOOL_COLUMNS:
        return str(dtype) == "bool"
    if name in NULLABLE_BOOL_COLUMNS:
        return str(dtype) in ("object", "bool", "boolean")
    if name in STRING_COLUMNS:
        return str(dtype) in ("object", "str", "string")
    if name in LIST_COLUMNS:
        return str(dtype) == "object"
    return str(dtype) == "float64"


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    root, expected_path = argv[1], argv[2]
    with open(expected_path, encoding="utf-8") as f:
        expected = json.load(f)

    cases_dir = os.path.join(root, "cases")
    pattern = os.path.join(cases_dir, "*.parquet")
    parts = sorted(glob.glob(pattern))
    source = f"read_parquet({sql_string(pattern)})"
    c = Checks()
    print(f"duckdb {duckdb.__version__}, pandas {pd.__version__}, "
          f"pyarrow {pa.__version__}; {len(parts)} part(s) in {cases_dir}")
    c.check("parts found", len(parts) > 0, f"no file matches {pattern}")

    con = duckdb.connect()
    df = None
    try:
        df = pd.read_parquet(cases_dir)
    except Exception as e:  # noqa: BLE001
        c.check("pandas reads the table", False, f"{type(e).__name__}: {e}")

    want_rows = expected["rows"]
    want_cols = expected["columns"]

    # --- row counts -------------------------------------------------------------------
    c.run("duckdb row count", lambda: (
        (n := con.execute(f"SELECT count(*) FROM {source}").fetchone()[0]) == want_rows,
        f"{n} rows, expected {want_rows}"))
    if df is not None:
        c.check("pandas row count", len(df) == want_rows, f"{len(df)} rows, expected {want_rows}")

    # --- columns and types ------------------------------------------------------------
    described = []
    try:
        described = con.execute(f"DESCRIBE SELECT * FROM {source}").fetchall()
    except Exception as e:  # noqa: BLE001
        c.check("duckdb describe", False, f"{type(e).__name__}: {e}")
    duck_cols = [r[0] for r in described]
    c.check("duckdb column list and order", duck_cols == want_cols,
            column_difference(duck_cols, want_cols))
    bad = [(r[0], r[1]) for r in described if r[1] not in expected_duckdb_type(r[0])]
    c.check("duckdb column types", described and not bad, f"unexpected: {bad}")
    if df is not None:
        c.check("pandas column list and order", list(df.columns) == want_cols,
                column_difference(list(df.columns), want_cols))
        bad = [(n, str(t)) for n, t in df.dtypes.items() if not pandas_dtype_ok(n, t)]
        c.check("pandas dtypes", not bad, f"unexpected: {bad}")

    # --- keys -------------------------------------------------------------------------
    c.run("duckdb: no duplicate case_id", lambda: (
        (r := con.execute(
            f"SELECT count(*), count(DISTINCT case_id) FROM {source}").fetchone())[0] == r[1],
        f"{r[0]} rows, {r[1]} distinct case ids"))
    if df is not None:
        c.check("pandas: no duplicate case_id", bool(df["case_id"].is_unique),
                f"{int(df['case_id'].duplicated().sum())} duplicates")

    # --- per-vehicle aggregates ---------------------------------------------------------
    per_vehicle = expected["per_vehicle"]
    want_min = {v: e["min_tps_fraction_pct"] for v, e in per_vehicle.items()
                if e["min_tps_fraction_pct"] is not None}

    def readme_query():
        # The query of the README, as pasted.
        q = (f"SELECT vehicle, min(tps_fraction_pct) FROM {sql_string(pattern)} "
             f"WHERE survivable GROUP BY vehicle")
        got = dict(con.execute(q).fetchall())
        ok = set(got) == set(want_min) and all(close(got[v], want_min[v]) for v in got)
        return ok, f"got {got}, expected {want_min}"

    c.run("duckdb README query: min tps_fraction_pct of survivable cases per vehicle",
          readme_query)

    def duck_aggregates():
        rows = con.execute(
            f"SELECT vehicle, count(*), count(*) FILTER (WHERE survivable), "
            f"sum(heat_load_j_cm2) FROM {source} GROUP BY vehicle").fetchall()
        got = {v: (n, k, s) for v, n, k, s in rows}
        return compare_aggregates(got, per_vehicle)

    c.run("duckdb per-vehicle cases, survivable, sum heat_load_j_cm2", duck_aggregates)

    if df is not None:
        def pandas_min():
            s = df[df["survivable"]].groupby("vehicle", observed=True)["tps_fraction_pct"].min()
            got = {str(k): float(v) for k, v in s.items()}
            ok = set(got) == set(want_min) and all(close(got[v], want_min[v]) for v in got)
            return ok, f"got {got}, expected {want_min}"

        c.run("pandas min tps_fraction_pct of survivable cases per vehicle", pandas_min)

        def pandas_aggregates():
            g = df.groupby("vehicle", observed=True)
            got = {str(v): (int(len(sub)), int(sub["survivable"].sum()),
                            float(sub["heat_load_j_cm2"].sum())) for v, sub in g}
            return compare_aggregates(got, per_vehicle)

        c.run("pandas per-vehicle cases, survivable, sum heat_load_j_cm2", pandas_aggregates)

    # --- status counts ----------------------------------------------------------------
    want_status = {k: v for k, v in expected["status_counts"].items() if v}

    def duck_status():
        got = dict(con.execute(
            f"SELECT status, count(*) FROM {source} GROUP BY status").fetchall())
        return got == want_status, f"got {got}, expected {want_status}"

    c.run("duckdb status counts", duck_status)
    if df is not None:
        def pandas_status():
            got = {str(k): int(v) for k, v in df["status"].value_counts().items() if v}
            return got == want_status, f"got {got}, expected {want_status}"

        c.run("pandas status counts", pandas_status)

    # --- sample rows, exactly ---------------------------------------------------------
    samples = expected["sample_rows"]
    if samples:
        fields = list(samples[0].keys())
        ids = [s["case_id"] for s in samples]

        def duck_samples():
            cols = ", ".join(f'"{f}"' for f in fields)
            id_list = ", ".join(str(int(i)) for i in ids)
            rows = con.execute(
                f"SELECT {cols} FROM {source} WHERE case_id IN ({id_list})").fetchall()
            got = {r[fields.index("case_id")]: dict(zip(fields, r)) for r in rows}
            return compare_samples(got, samples, fields)

        c.run(f"duckdb sample rows ({len(samples)}) exact, nulls where expected", duck_samples)
        if df is not None:
            def pandas_samples():
                sub = df[df["case_id"].isin(ids)]
                got = {int(r["case_id"]): {f: r[f] for f in fields}
                       for _, r in sub.iterrows()}
                return compare_samples(got, samples, fields)

            c.run(f"pandas sample rows ({len(samples)}) exact, nulls where expected",
                  pandas_samples)

    # --- metadata (optional) ----------------------------------------------------------
    want_meta = expected.get("metadata")
    if want_meta:
        def arrow_meta():
            bad = []
            for part in parts:
                meta = pq.read_schema(part).metadata or {}
                got = {k.decode(): v.decode() for k, v in meta.items()
                       if k != b"ARROW:schema"}
                if got != want_meta:
                    bad.append((os.path.basename(part), metadata_difference(got, want_meta)))
            return not bad, f"differs in {bad}"

        c.run("pyarrow schema metadata of every part", arrow_meta)

        def duck_meta():
            rows = con.execute(
                f"SELECT file_name, decode(key), decode(value) "
                f"FROM parquet_kv_metadata({sql_string(pattern)})").fetchall()
            by_file = {}
            for fname, k, v in rows:
                if k != "ARROW:schema":
                    by_file.setdefault(fname, {})[k] = v
            bad = [(os.path.basename(f), metadata_difference(by_file.get(f, {}), want_meta))
                   for f in parts if by_file.get(f) != want_meta]
            return not bad, f"differs in {bad}"

        c.run("duckdb parquet key-value metadata of every part", duck_meta)

    return c.summary()


def column_difference(got, want):
    for i, (g, w) in enumerate(zip(got, want)):
        if g != w:
            return f"column {i} is {g!r}, expected {w!r} ({len(got)} vs {len(want)} columns)"
    return f"{len(got)} columns, expected {len(want)}: extra {got[len(want):] or want[len(got):]}"


def metadata_difference(got, want):
    keys = sorted(k for k in set(got) | set(want) if got.get(k) != want.get(k))
    return [k + (" missing" if k not in got else " unexpected" if k not in want else " differs")
            for k in keys]


def compare_aggregates(got, per_vehicle):
    """got: {vehicle: (cases, survivable, sum_heat)} against the expected per_vehicle."""
    problems = []
    want_names = {v for v, e in per_vehicle.items() if e["cases"]}
    if set(got) != want_names:
        problems.append(f"vehicles {sorted(got)} != {sorted(want_names)}")
    for v, (n, k, s) in got.items():
        e = per_vehicle.get(v)
        if e is None:
            continue
        if n != e["cases"] or k != e["survivable"] or not close(s, e["sum_heat_load_j_cm2"]):
            problems.append(f"{v}: got ({n}, {k}, {s!r}), expected "
                            f"({e['cases']}, {e['survivable']}, {e['sum_heat_load_j_cm2']!r})")
    return not problems, "; ".join(problems)


def compare_samples(got, samples, fields):
    problems = []
    for want in samples:
        row = got.get(want["case_id"])
        if row is None:
            problems.append(f"case {want['case_id']} missing")
            continue
        for f in fields:
            if not value_equal(row[f], want[f]):
                problems.append(f"case {want['case_id']} {f}: got {row[f]!r}, want {want[f]!r}")
    if len(got) != len(samples):
        problems.append(f"{len(got)} rows matched {len(samples)} ids")
    return not problems, "; ".join(problems[:10])


def value_equal(got, want):
    """Exact, type-aware equality; null (None, or NaN from pandas) matches only null."""
    if want is None:
        return is_null(got)
    if is_null(got):
        return False
    if isinstance(want, bool):
        return type(got).__name__ in ("bool", "bool_") and bool(got) == want
    if isinstance(want, float):
        return float(got) == want
    if isinstance(want, int):
        return int(got) == want
    return str(got) == want


if __name__ == "__main__":
    sys.exit(main(sys.argv))
