"""The planar reference case in scipy's solve_ivp (RK45 and DOP853).

Planar, non-rotating, spherical Earth, g = mu / r^2; state (V, gamma, h, theta, Q):

    dV/dt     = -D/m - g sin(gamma)
    dgamma/dt = L/(m V) + (V/r - g/V) cos(gamma)
    dh/dt     = V sin(gamma)
    dtheta/dt = V cos(gamma) / r           (downrange angle)
    dQ/dt     = K sqrt(rho/r_n) V^3 / 1e4  (J/cm^2)

with D, L = rho V^2 A (C_D, C_L) / 2, r = R + h and rho from the 100 m fluids table through the
same not-a-knot cubic spline that AMAT uses (common.DensitySpline). Integrated from 120 km to
the terminal event h = 10 km. Peaks of load factor sqrt(L^2 + D^2)/(m g0) and heat rate are
taken over the accepted steps and refined by golden-section search on the dense output.

Usage: scipy_case.py TABLE METHOD RTOL REPEATS   (prints one JSON line)
"""

import math
import statistics
import sys
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp

import common

# Absolute tolerance per component, as a multiple of rtol: 1 m/s, 1 mrad, 1 m, 1 urad,
# 0.01 J/cm^2 (floors far below what matters; the relative part dominates everywhere).
ATOL_SCALE = np.array([1.0, 1e-3, 1.0, 1e-6, 1e-2])
T_MAX_S = 2000.0


def make_problem(rho):
    mu, re, m = common.MU, common.R_EARTH, common.MASS_KG
    cda = 0.5 * common.C_D * common.AREA_M2 / m
    cla = 0.5 * common.C_L * common.AREA_M2 / m
    kq = common.HEATING_K / math.sqrt(common.NOSE_RADIUS_M) / 1e4
    sin, cos, sqrt = math.sin, math.cos, math.sqrt

    def rhs(t, y):
        v, gam, h, _, _ = y.tolist()  # plain floats: numpy scalars are slower in scalar code
        r = re + h
        g = mu / (r * r)
        d = rho(h)
        qv2 = d * v * v
        sg, cg = sin(gam), cos(gam)
        return [
            -cda * qv2 - g * sg,
            cla * qv2 / v + (v / r - g / v) * cg,
            v * sg,
            v * cg / r,
            kq * sqrt(d) * v * v * v,
        ]

    def hit_stop(t, y):
        return y[2] - common.H_STOP_M

    hit_stop.terminal = True
    hit_stop.direction = -1

    nload = 0.5 * common.AREA_M2 * math.hypot(common.C_D, common.C_L) / (m * common.G0)

    def load_g(y):
        return nload * rho(y[2]) * y[0] * y[0]

    def heat_rate(y):
        return kq * sqrt(rho(y[2])) * y[0] ** 3

    return rhs, hit_stop, load_g, heat_rate


def fly(rhs, hit_stop, load_g, heat_rate, method, rtol):
    y0 = [common.V0_M_S, math.radians(common.GAMMA0_DEG), common.H0_M, 0.0, 0.0]
    t0 = time.perf_counter()
    sol = solve_ivp(
        rhs,
        (0.0, T_MAX_S),
        y0,
        method=method,
        rtol=rtol,
        atol=rtol * ATOL_SCALE,
        events=hit_stop,
        dense_output=True,
    )
    solve_s = time.perf_counter() - t0
    if sol.status != 1 or len(sol.t_events[0]) != 1:
        raise RuntimeError(f"{method}: no 10 km event ({sol.message})")
    t_stop = float(sol.t_events[0][0])
    y_stop = sol.y_events[0][0]

    def peak(f):
        vals = [f(sol.y[:, i]) for i in range(sol.y.shape[1])]
        i = int(np.argmax(vals))
        a = sol.t[max(i - 1, 0)]
        b = sol.t[min(i + 1, len(sol.t) - 1)]
        return common.refine_max(lambda t: f(sol.sol(t)), a, b)[1]

    return {
        "time_to_stop_s": t_stop,
        "heat_load_j_cm2": float(y_stop[4]),
        "peak_g": peak(load_g),
        "peak_heat_rate_w_cm2": peak(heat_rate),
        "steps": len(sol.t) - 1,
        "rhs_evals": int(sol.nfev),
        "solve_ivp_s": solve_s,
    }


def main():
    table_path, method, rtol, repeats = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
    tab = common.load_table(table_path)
    rho = common.DensitySpline(tab[:, 0], tab[:, 3])
    problem = make_problem(rho)
    solve_times = []

    def run():
        r = fly(*problem, method, rtol)
        solve_times.append(r.pop("solve_ivp_s"))
        return r

    med, times, cpu, res = common.time_runs(run, repeats)
    res.update(
        tool="scipy",
        method=f"solve_ivp {method}, rtol {rtol:g}",
        median_time_s=med,
        min_time_s=min(times),
        median_cpu_s=cpu,
        solve_ivp_median_s=statistics.median(solve_times[-repeats:]),
        repeats=repeats,
        versions={"scipy": scipy.__version__, "numpy": np.__version__},
    )
    common.emit(res)


if __name__ == "__main__":
    main()
