#!/usr/bin/env python3
"""Geocentric Moon from JPL DE421 (the third-party reference for the lunar ephemeris tests).

    de421_moon.py OUT.csv [--start JD_TDB] [--days N] [--step-hours H] [--velocity]
    de421_moon.py --horizons OUT.txt --start JD_TDB --days N --step-hours H

Reads DE421 from the PyPI package `de421` (the kernel file) with `jplephem`, and writes the
Moon's position relative to the Earth's centre, ICRF axes, in km (and km/s with --velocity):

    jd_tdb,x_km,y_km,z_km[,vx_km_s,vy_km_s,vz_km_s]

Default: the year 2026 (JD TDB 2461041.5 = 2026-01-01 00:00 TDB) every 6 hours.

With --horizons the same states are written as a JPL Horizons VECTORS text export (header,
$$SOE, one record of three lines per epoch, $$EOE), for the parser's test fixture in tests/data.

The `de421` package ships the ephemeris as the JPL DE series' Chebyshev coefficients (numpy
files), read with jplephem's `Ephemeris` class; in the DE series the Moon's series is already
geocentric (ICRF axes, km; velocity in km/day, converted here to km/s).
"""
import argparse
import sys

import de421
from jplephem.ephem import Ephemeris

MONTHS = ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"]


def calendar(jd):
    """Gregorian calendar date of a Julian day (Meeus, Astronomical Algorithms, ch. 7)."""
    z = int(jd + 0.5)
    f = jd + 0.5 - z
    alpha = int((z - 1867216.25) / 36524.25)
    a = z + 1 + alpha - alpha // 4
    b = a + 1524
    c = int((b - 122.1) / 365.25)
    d = int(365.25 * c)
    e = int((b - d) / 30.6001)
    day = b - d - int(30.6001 * e) + f
    month = e - 1 if e < 14 else e - 13
    year = c - 4716 if month > 2 else c - 4715
    whole = int(day)
    secs = round((day - whole) * 86400.0, 4)
    hh = int(secs // 3600)
    mm = int((secs - 3600 * hh) // 60)
    ss = secs - 3600 * hh - 60 * mm
    return f"A.D. {year:04d}-{MONTHS[month - 1]}-{whole:02d} {hh:02d}:{mm:02d}:{ss:07.4f}"


def main():
    p = argparse.ArgumentParser()
    p.add_argument("out")
    p.add_argument("--start", type=float, default=2461041.5)
    p.add_argument("--days", type=float, default=365.0)
    p.add_argument("--step-hours", type=float, default=6.0)
    p.add_argument("--velocity", action="store_true")
    p.add_argument("--horizons", action="store_true")
    a = p.parse_args()

    eph = Ephemeris(de421)
    n = int(round(a.days * 24.0 / a.step_hours)) + 1
    rows = []
    for i in range(n):
        jd = a.start + i * a.step_hours / 24.0
        p, v = eph.position_and_velocity("moon", jd)
        pos = [float(p[k][0]) for k in range(3)]
        vel = [float(v[k][0]) / 86400.0 for k in range(3)]
        rows.append((jd, pos, vel))

    with open(a.out, "w") as out:
        if a.horizons:
            out.write(
                "*******************************************************************************\n"
                "Generated from JPL DE421 with jplephem (tests/python/de421_moon.py --horizons),\n"
                "formatted like a JPL Horizons VECTORS text export: not Horizons output.\n"
                "*******************************************************************************\n"
                "Target body name: Moon (301)\n"
                "Center body name: Earth (399)\n"
                "Center-site name: BODY CENTER\n"
                "*******************************************************************************\n"
                f"Start time      : {calendar(rows[0][0])} TDB\n"
                f"Stop  time      : {calendar(rows[-1][0])} TDB\n"
                f"Step-size       : {int(round(a.step_hours * 60))} minutes\n"
                "*******************************************************************************\n"
                "Reference frame : ICRF\n"
                "Reference plane : Earth mean equator and equinox of reference epoch\n"
                "Output units    : KM-S\n"
                "Vector table    : 2 (position, velocity)\n"
                "*******************************************************************************\n"
                "            JDTDB,            Calendar Date (TDB),\n"
                "*******************************************************************************\n"
                "$$SOE\n"
            )
            for jd, pos, vel in rows:
                out.write(f"{jd:.9f} = {calendar(jd)} TDB \n")
                out.write(" X ={: .15E} Y ={: .15E} Z ={: .15E}\n".format(*pos))
                out.write(" VX={: .15E} VY={: .15E} VZ={: .15E}\n".format(*vel))
            out.write("$$EOE\n")
            out.write("*******************************************************************************\n")
        else:
            cols = "jd_tdb,x_km,y_km,z_km"
            if a.velocity:
                cols += ",vx_km_s,vy_km_s,vz_km_s"
            out.write(cols + "\n")
            for jd, pos, vel in rows:
                vals = [f"{jd:.9f}"] + [f"{x:.6f}" for x in pos]
                if a.velocity:
                    vals += [f"{x:.9f}" for x in vel]
                out.write(",".join(vals) + "\n")
    print(f"de421_moon: {n} epochs written to {a.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
