# Type stubs of the reentry package: every keyword of fly() with its unit.
import os
from typing import Any, Dict, Literal, Mapping, Optional, Sequence, Union

import pyarrow

from .errors import CampaignError as CampaignError
from .errors import OptionError as OptionError
from .errors import SpecError as SpecError

__version__: str
OPTIONS: tuple[str, ...]

_Path = Union[str, os.PathLike[str]]
_Vehicle = Union[Literal["sphere-cone-45", "sphere-cone-60", "truncated-sphere", "custom"], str]
_Law = Literal["none", "predictor-corrector", "apollo", "terminal-point"]
_Radiative = Literal["none", "tauber-sutton", "tauber-sutton-amat", "brandis-johnston"]

def fly(
    vehicle: _Vehicle,
    alpha_deg: float,  # deg, |alpha| < 90 (negative: lift up)
    gamma_deg: float,  # deg at the entry interface, |gamma| < 90 (negative: below the horizon)
    *,
    repeat: int = 1,  # fly this many times, add the median wall time per trajectory
    trajectory: bool = False,  # add result["trajectory"], the time history (a pyarrow.Table)
    trajectory_interval_s: Optional[float] = None,  # s between its samples (default 1)
    velocity_m_s: float = 11000.0,  # m/s, Earth-relative at the entry interface
    altitude_m: float = 120000.0,  # m, entry-interface altitude
    heading_deg: float = 0.0,  # deg north from east
    latitude_deg: float = 0.0,  # deg
    longitude_deg: float = 0.0,  # deg
    mass_kg: Optional[float] = None,  # kg (default: the crew module's wet mass, Eq. 19)
    bank_deg: float = 0.0,  # deg, 0 = full lift up, positive turns right
    integrator: Literal["adaptive", "rk4"] = "adaptive",
    dt_s: Optional[float] = None,  # s, rk4 step (default 0.1)
    rtol: Optional[float] = None,  # adaptive integrator's relative tolerance (default 3e-7)
    full_descent: bool = False,  # integrate Eqs. 7-12 to the water under the mains
    no_rotation: bool = False,  # Earth's rotation off
    heating_k: float = ...,  # Sutton-Graves constant, SI (Eq. 13)
    radiative: _Radiative = "none",
    guidance: _Law = "none",
    target_downrange_km: Optional[float] = None,  # km along the entry heading
    target_crossrange_km: Optional[float] = None,  # km right of that track
    target_latitude_deg: Optional[float] = None,  # deg
    target_longitude_deg: Optional[float] = None,  # deg
    # The guidance settings (the spec's [guidance] keys; reentry::guidance::options).
    cycle_s: Optional[float] = None,  # s (default 1)
    activation_g: Optional[float] = None,  # g, sensed load at which guidance starts (default 0.05)
    final_bank_deg: Optional[float] = None,  # deg (default 50)
    end_speed_m_s: Optional[float] = None,  # m/s, end of the guidance profile (default 800)
    predictor_step_s: Optional[float] = None,  # s, the predictor's longest step (default 8)
    max_predictions: Optional[int] = None,  # predictions a cycle at most (default 4)
    deadband_high_deg: Optional[float] = None,  # deg, crossrange deadband at 11 km/s (default 0.8)
    deadband_low_deg: Optional[float] = None,  # deg, at the end speed (default 0.005)
    estimator_gain: Optional[float] = None,  # density estimator's gain (default 0.1; 0: off)
    g_limiter_fraction: Optional[float] = None,  # share of g_limit (default 0.95; 0: off)
    bank_rate_deg_s: Optional[float] = None,  # deg/s (default 20)
    bank_accel_deg_s2: Optional[float] = None,  # deg/s² (default 10)
    min_bank_deg: Optional[float] = None,  # deg, the lateral reserve (default 15)
    heat_rate_limit_w_cm2: Optional[float] = None,  # W/cm², path limit (default none)
    q_limit_pa: Optional[float] = None,  # Pa, dynamic-pressure limit (default none)
    g_limit: float = 9.0,  # g, survivability limit on the entry load
    cd: Optional[float] = None,  # custom vehicle: drag coefficient
    cl: Optional[float] = None,  # custom vehicle: lift coefficient
    area_m2: Optional[float] = None,  # custom vehicle: reference area, m²
    nose_radius_m: Optional[float] = None,  # custom vehicle: nose radius, m
    density_scale: float = 1.0,  # whole-profile density factor
    d_mass_pct: float = 0.0,  # %
    d_cd_pct: float = 0.0,  # %
    d_cl_pct: float = 0.0,  # %
    d_gamma_deg: float = 0.0,  # deg, added to gamma_deg
    d_velocity_m_s: float = 0.0,  # m/s, added to velocity_m_s
    d_heading_deg: float = 0.0,  # deg, added to heading_deg
    d_parachute_cd_pct: float = 0.0,  # %
    density_perturbation: Optional[Sequence[float]] = None,  # 76 ln-density values, 0-150 km
) -> Dict[str, Any]: ...

def fly_many(cases: Any, *, threads: Optional[int] = None, **options: Any) -> pyarrow.Table: ...
def validate(spec: _Path) -> Dict[str, Any]: ...
def run(
    spec: _Path,
    output: Optional[_Path] = None,
    threads: Optional[int] = None,
    progress: bool = True,
    fresh: bool = False,
) -> str: ...
def read(directory: _Path, allow_incomplete: bool = False) -> pyarrow.Table: ...
def report(directory: _Path, allow_incomplete: bool = False) -> Dict[str, Any]: ...
