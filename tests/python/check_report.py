#!/usr/bin/env python3
"""Checks `reentry report --json` against DuckDB, and decodes the figures of `reentry plot`.

Usage: python tests/python/check_report.py DIR REPORT_JSON [FIGDIR]

Everything expected is recomputed here from DIR/cases/*.parquet with DuckDB SQL, the g limit
taken from the campaign spec stored in the parts' key-value metadata (parsed with tomllib;
9 g when the spec has no [limits] g_limit):

- per vehicle: cases, counts per status, survivable (the `survivable` column), over the g
  limit (g_max_entry >= limit), the best survivable case (lowest tps_fraction_pct, ties to
  the lower case_id) with alpha, gamma, TPS, heat load, g_max_entry, peak heat rate, the
  mean and max TPS of survivable cases, and the case nearest to (alpha -3.52, gamma -6.13);
- the ranking of vehicles by best TPS; the row and part counts.

Integers and the best case's values are compared exactly (the report reads the same f64
values); the mean within 1e-12 relative (summation order differs).

With FIGDIR, every PNG in it is decoded with the standard library (zlib, PNG filters): the
image data must inflate to exactly height rows of the declared width and hold more than a
handful of distinct colours; every SVG must parse as XML with an <svg> root.

Prints one line per check, then `N passed, M failed`; exits 1 if any check failed.
"""

import glob
import json
import math
import os
import struct
import sys
import tomllib
import xml.etree.ElementTree as ET
import zlib

import duckdb

from checks import Checks

PAPER_FLOWN = (-3.52, -6.13)


class ReportChecks(Checks):
    def equal(self, name, got, want):
        return self.check(name, got == want, f"report {got!r}, DuckDB {want!r}")

    def close(self, name, got, want, rel=1e-12):
        ok = got is not None and want is not None and math.isclose(got, want, rel_tol=rel, abs_tol=0.0)
        if got is None and want is None:
            ok = True
        return self.check(name, ok, f"report {got!r}, DuckDB {want!r}")


def g_limit_of(con, parts):
    rows = con.execute(
        "SELECT value::VARCHAR FROM parquet_kv_metadata(?) WHERE key::VARCHAR = 'reentry.spec'",
        [parts[0]],
    ).fetchall()
    if not rows:
        return 9.0
    spec = tomllib.loads(rows[0][0])
    return float(spec.get("limits", {}).get("g_limit", 9.0))


def check_report(c, d, report):
    con = duckdb.connect()
    parts = sorted(p for p in glob.glob(os.path.join(d, "cases", "*.parquet")))
    src = f"read_parquet({parts!r})"
    limit = g_limit_of(con, parts)
    c.equal("g_limit from the stored spec", report["g_limit"], limit)
    c.equal("parts", report["parts"], len(parts))
    (rows,) = con.execute(f"SELECT count(*) FROM {src}").fetchone()
    c.equal("rows", report["rows"], rows)

    per_vehicle = con.execute(
        f"""
        SELECT vehicle, count(*),
               count(*) FILTER (status = 'landed'), count(*) FILTER (status = 'skip_out'),
               count(*) FILTER (status = 'time_limit'), count(*) FILTER (status = 'failed'),
               count(*) FILTER (survivable), count(*) FILTER (g_max_entry >= ?),
               avg(tps_fraction_pct) FILTER (survivable), max(tps_fraction_pct) FILTER (survivable)
        FROM {src} GROUP BY vehicle
        """,
        [limit],
    ).fetchall()
    best = {
        r[0]: r[1:]
        for r in con.execute(
            f"""
            SELECT vehicle, case_id, alpha_deg, gamma_deg, tps_fraction_pct, heat_load_j_cm2,
                   g_max_entry, peak_heat_rate_w_cm2
            FROM {src} WHERE survivable
            QUALIFY row_number() OVER (PARTITION BY vehicle ORDER BY tps_fraction_pct, case_id) = 1
            """
        ).fetchall()
    }
    nearest = {
        r[0]: r[1]
        for r in con.execute(
            f"""
            SELECT vehicle, case_id FROM {src}
            QUALIFY row_number() OVER (
                PARTITION BY vehicle
                ORDER BY sqrt((alpha_deg - ?) ^ 2 + (gamma_deg - ?) ^ 2), case_id) = 1
            """,
            list(PAPER_FLOWN),
        ).fetchall()
    }
    ours = {v["vehicle"]: v for v in report["vehicles"]}
    c.equal("vehicles", sorted(ours), sorted(r[0] for r in per_vehicle))
    for (name, cases, landed, skip, tl, failed, surv, over, mean, mx) in per_vehicle:
        v = ours.get(name)
        if v is None:
            continue
        c.equal(f"{name}: cases", v["cases"], cases)
        c.equal(
            f"{name}: status counts",
            v["status_counts"],
            {"landed": landed, "skip_out": skip, "time_limit": tl, "failed": failed},
        )
        c.equal(f"{name}: survivable", v["survivable"], surv)
        c.equal(f"{name}: over the g limit", v["over_g_limit"], over)
        c.close(f"{name}: mean survivable TPS", v["survivable_tps_mean_pct"], mean)
        c.equal(f"{name}: max survivable TPS", v["survivable_tps_max_pct"], mx)
        b = best.get(name)
        if b is None:
            c.equal(f"{name}: no best case", v["best"], None)
        else:
            got = v["best"] or {}
            keys = ["case_id", "alpha_deg", "gamma_deg", "tps_fraction_pct", "heat_load_j_cm2",
                    "g_max_entry", "peak_heat_rate_w_cm2"]
            c.equal(f"{name}: best case", [got.get(k) for k in keys], list(b))
        # Offered for the paper's study only, and only when near the flown entry.
        if v["nearest_to_paper_flown_case"] is not None:
            c.equal(
                f"{name}: nearest case to the paper's flown entry",
                v["nearest_to_paper_flown_case"]["case_id"],
                nearest.get(name),
            )

    ranking = [
        r[0]
        for r in con.execute(
            f"""SELECT vehicle FROM {src} WHERE survivable GROUP BY vehicle
                ORDER BY min(tps_fraction_pct), vehicle"""
        ).fetchall()
    ]
    c.equal("ranking", [e["vehicle"] for e in report["ranking"]], ranking)
    c.equal("ranks", [e["rank"] for e in report["ranking"]], list(range(1, len(ranking) + 1)))
    paper_order = ["truncated-sphere", "sphere-cone-60", "sphere-cone-45"]
    if report["ours"] is not None and all(v in ranking for v in paper_order):
        c.equal(
            "ranking matches the paper's",
            report["ours"]["ranking_matches_paper"],
            [v for v in ranking if v in paper_order] == paper_order,
        )


def decode_png(path):
    """Returns (width, height, distinct colours in a sample of rows) of an 8-bit PNG."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "signature"
    at, idat, ihdr = 8, b"", None
    while at < len(data):
        (n,) = struct.unpack(">I", data[at:at + 4])
        kind, body = data[at + 4:at + 8], data[at + 8:at + 8 + n]
        (crc,) = struct.unpack(">I", data[at + 8 + n:at + 12 + n])
        assert zlib.crc32(kind + body) == crc, f"CRC of {kind!r}"
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        at += 12 + n
    w, h, depth, colour_type, _, _, interlace = ihdr
    assert depth == 8 and interlace == 0, f"depth {depth}, interlace {interlace}"
    bpp = {2: 3, 6: 4, 0: 1, 4: 2}[colour_type]
    raw = zlib.decompress(idat)
    stride = w * bpp
    assert len(raw) == h * (stride + 1), f"{len(raw)} bytes for {w}x{h}x{bpp}"
    # Undo the filters (PNG spec, section 9) row by row.
    prev = bytearray(stride)
    colours = set()
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            cc = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - cc
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - cc)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else cc)
                line[i] = (line[i] + pr) & 255
            else:
                assert f == 0, f"filter {f}"
        if y % 17 == 0:
            colours.update(bytes(line[i:i + bpp]) for i in range(0, stride, bpp))
        prev = line
    return w, h, len(colours)


def check_figures(c, figdir):
    pngs = sorted(glob.glob(os.path.join(figdir, "*.png")))
    svgs = sorted(glob.glob(os.path.join(figdir, "*.svg")))
    c.check("figures present", pngs or svgs, figdir)
    for p in pngs:
        try:
            w, h, n = decode_png(p)
            c.check(f"{os.path.basename(p)}: decodes ({w}x{h}, {n} colours sampled)",
                    w >= 1000 and h >= 800 and n > 20)
        except Exception as e:  # noqa: BLE001
            c.check(f"{os.path.basename(p)}: decodes", False, repr(e))
    for p in svgs:
        try:
            root = ET.parse(p).getroot()
            c.check(f"{os.path.basename(p)}: SVG parses", root.tag.endswith("svg"))
        except ET.ParseError as e:
            c.check(f"{os.path.basename(p)}: SVG parses", False, repr(e))


def main():
    if len(sys.argv) not in (3, 4):
        print(__doc__)
        sys.exit(2)
    d, report_path = sys.argv[1], sys.argv[2]
    report = json.load(open(report_path))
    c = ReportChecks()
    check_report(c, d, report)
    if len(sys.argv) == 4:
        check_figures(c, sys.argv[3])
    sys.exit(c.summary())


if __name__ == "__main__":
    main()
