"""The planar reference case shared by the peer scripts (shared/reference/README.md).

Everything here is plain data and small helpers: the case's constants, the 100 m US 1976
density table built from `fluids`, and one interpolation of it that every Python peer uses.
"""

import json
import math
import os
import platform
import statistics
import sys
import time

# Planet: spherical, non-rotating, no J2, g = mu / r^2.
MU = 3.986004418e14  # m^3/s^2
R_EARTH = 6378137.0  # m
G0 = 9.80665  # m/s^2, for load factors in g

# Vehicle (custom): C_L = L/D * C_D.
MASS_KG = 9229.57
AREA_M2 = 17.7952
C_D = 1.818
L_OVER_D = 0.0557
C_L = L_OVER_D * C_D
NOSE_RADIUS_M = 5.745
BETA_KG_M2 = MASS_KG / (C_D * AREA_M2)

# Entry interface and stop.
H0_M = 120_000.0
V0_M_S = 11_000.0
GAMMA0_DEG = -6.13
H_STOP_M = 10_000.0

# Sutton-Graves, SI: q = K sqrt(rho / r_n) V^3 in W/m^2.
HEATING_K = 1.7415e-4

# The density table: US 1976 from `fluids`, every 100 m from 0 to 120 km.
TABLE_STEP_M = 100.0
TABLE_TOP_M = 120_000.0


def build_table():
    """Rows (h [m], T [K], p [Pa], rho [kg/m^3]) of fluids' ATMOSPHERE_1976 every 100 m."""
    from fluids.atmosphere import ATMOSPHERE_1976

    n = int(round(TABLE_TOP_M / TABLE_STEP_M))
    rows = []
    for i in range(n + 1):
        h = i * TABLE_STEP_M
        a = ATMOSPHERE_1976(h)
        rows.append((h, a.T, a.P, a.rho))
    return rows


def write_table(path):
    """Write the table as whitespace-separated columns h T p rho (numpy.loadtxt reads it)."""
    rows = build_table()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        f.write("# US Standard Atmosphere 1976 (fluids ATMOSPHERE_1976), 100 m steps\n")
        f.write("# h_m T_K p_Pa rho_kg_m3\n")
        for h, t, p, rho in rows:
            f.write(f"{h:.1f} {t!r} {p!r} {rho!r}\n")
    return rows


def load_table(path):
    import numpy as np

    return np.loadtxt(path)


class DensitySpline:
    """The not-a-knot cubic spline through (h, rho) of the table: the same interpolant as
    AMAT's default (`scipy.interpolate.interp1d(kind="cubic")`), evaluated with plain floats
    so that a right-hand side calling it once per evaluation does not pay numpy's per-call
    overhead. Zero above the table's top, as in AMAT."""

    def __init__(self, heights, densities):
        from scipy.interpolate import CubicSpline

        s = CubicSpline(heights, densities)  # bc_type="not-a-knot", like interp1d cubic
        self.h0 = float(heights[0])
        self.step = float(heights[1] - heights[0])
        self.top = float(heights[-1])
        self.last = len(heights) - 2
        # Per interval i: rho = ((c0 d + c1) d + c2) d + c3 with d = h - h_i.
        self.coef = [tuple(float(c) for c in s.c[:, i]) for i in range(s.c.shape[1])]
        self.knots = [float(x) for x in heights]

    def __call__(self, h):
        if h > self.top:
            return 0.0
        i = int((h - self.h0) / self.step)
        if i < 0:
            i = 0
        elif i > self.last:
            i = self.last
        d = h - self.knots[i]
        c0, c1, c2, c3 = self.coef[i]
        return ((c0 * d + c1) * d + c2) * d + c3


def time_runs(fn, repeats, warmup=1):
    """Time fn() over `repeats` runs after `warmup` unmeasured ones. Returns (median wall
    seconds by time.perf_counter, all wall seconds, median CPU seconds of this process by
    time.process_time, last result). CPU time is what a loaded machine distorts least."""
    result = None
    for _ in range(warmup):
        result = fn()
    times, cpu = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(times), times, statistics.median(cpu), result


def emit(record):
    """Print one result record as a single JSON line on stdout."""
    record.setdefault("python", platform.python_version())
    json.dump(record, sys.stdout)
    sys.stdout.write("\n")
    sys.stdout.flush()


def refine_max(f, a, b, iters=60):
    """Golden-section search for the maximum of a unimodal f on [a, b]; returns (x, f(x))."""
    inv = (math.sqrt(5.0) - 1.0) / 2.0
    c = b - inv * (b - a)
    d = a + inv * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(iters):
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - inv * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + inv * (b - a)
            fd = f(d)
        if b - a < 1e-9 * max(1.0, abs(b)):
            break
    x = 0.5 * (a + b)
    return x, f(x)
