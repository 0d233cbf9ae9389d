"""The planar reference case in AMAT (Aerocapture Mission Analysis Tool), offline.

AMAT's Earth is set to the reference planet (R = 6378137 m, mu = 3.986004418e14, no rotation,
no J2/J3; its reference velocity and time are recomputed from these), its atmosphere is the
100 m fluids US 1976 table loaded with Planet.loadAtmosphereModel (AMAT's default cubic
interp1d in rho, zero above the table), and its skip-out altitude is raised to 200 km (the
entry interface is AMAT's Earth h_skip, so a rounding of h0 above 120 km would otherwise end
the run at once as a skip-out). The vehicle is AMAT's Vehicle with the custom mass, beta,
L/D, A and nose radius; its heating is Sutton-Graves with the reference K, convective only
(AMAT's Earth constant is 1.7623e-4 and it adds radiative heating: both are overridden in a
subclass). Vehicle.propogateEntry integrates with odeint (LSODA, rtol = atol = tol on AMAT's
non-dimensional state), samples every dt and cuts the trajectory at the last sample above
h = 10 km; peaks are the largest samples, the heat load the trapezoid sum of the samples.

Usage: amat_case.py TABLE TOL DT_S T_SEC REPEATS   (prints one JSON line)
"""

import sys
from importlib import metadata

import numpy as np
import scipy
from AMAT.planet import Planet
from AMAT.vehicle import Vehicle

import common


class SuttonGravesVehicle(Vehicle):
    """AMAT's vehicle with the reference case's heating: convective Sutton-Graves only."""

    def qStagConvective(self, r, v):
        rho = self.planetObj.rhovectorized(r)
        return common.HEATING_K * np.sqrt(rho / self.RN) * v**3 / 1e4  # W/cm^2

    def qStagRadiative(self, r, v):
        return np.zeros(len(r))


def reference_planet(table_path):
    p = Planet("EARTH")
    p.RP = common.R_EARTH
    p.GM = common.MU
    p.OMEGA = 0.0
    p.J2 = 0.0
    p.J3 = 0.0
    p.Vref = np.sqrt(p.GM / p.RP)
    p.tau = p.RP / p.Vref
    p.OMEGAbar = p.OMEGA * p.tau
    p.h_skip = 200e3
    p.h_trap = common.H_STOP_M
    p.loadAtmosphereModel(table_path, 0, 1, 2, 3)  # h [m], T, p, rho; cubic by default
    return p


def main():
    table_path = sys.argv[1]
    tol, dt, t_sec, repeats = float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
    planet = reference_planet(table_path)
    v = SuttonGravesVehicle(
        "reference",
        common.MASS_KG,
        common.BETA_KG_M2,
        common.L_OVER_D,
        common.AREA_M2,
        0.0,
        common.NOSE_RADIUS_M,
        planet,
    )
    v.setInitialState(common.H0_M / 1e3, 0.0, 0.0, common.V0_M_S / 1e3, 0.0, common.GAMMA0_DEG, 0.0, 0.0)
    v.setSolverParams(tol)

    def fly():
        v.propogateEntry(t_sec, dt, 0.0)
        if v.exitflag != -1.0:
            raise RuntimeError(f"AMAT: did not reach 10 km (exitflag {v.exitflag})")
        return {
            "time_to_stop_s": float(v.tc[-1] + dt),  # first sample at or below 10 km
            "heat_load_j_cm2": float(v.heatload[-1]),
            "peak_g": float(np.max(v.acc_net_g)),
            "peak_heat_rate_w_cm2": float(np.max(v.q_stag_total)),
            "samples": int(len(v.tc)),
        }

    med, times, cpu, res = common.time_runs(fly, repeats)
    res.update(
        tool="AMAT",
        method=f"odeint LSODA, tol {tol:g}, dt {dt:g} s",
        median_time_s=med,
        min_time_s=min(times),
        median_cpu_s=cpu,
        repeats=repeats,
        versions={
            "amat": metadata.version("amat"),
            "scipy": scipy.__version__,
            "numpy": np.__version__,
            "fluids": metadata.version("fluids"),
        },
    )
    common.emit(res)


if __name__ == "__main__":
    main()
