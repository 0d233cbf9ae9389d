//! What one case produces. Field names are the column names of the campaign tables; units
//! are in the names (SI except degrees, km, W/cm² and J/cm² at this edge).

use std::borrow::Cow;

use serde::Serialize;

named_enum! {
    /// How a case ended.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub enum Status {
        /// Reached h = 0 under the mains.
        Landed = "landed",
        /// Climbed back out of the atmosphere (through the skip-out altitude, or still above
        /// the entry interface at the time limit).
        SkipOut = "skip_out",
        /// Flight-time limit reached inside the atmosphere.
        TimeLimit = "time_limit",
        /// The integration broke down (non-finite state, step-size underflow, step budget).
        Failed = "failed",
    }
}

/// The kernel's per-case results. `None` (null in tables and JSON) where an event did not
/// happen, never NaN.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseResult {
    pub status: Status,
    /// Why a case did not land (None when it did). Static text for the physical endings
    /// (skip-out, time limit), so flying a case allocates nothing; formatted only for failures.
    pub message: Option<Cow<'static, str>>,
    /// Peak aerodynamic load √(L² + D²)/(m g0) before drogue deploy: the 9 G criterion.
    pub g_max_entry: f64,
    /// Peak load over the whole flight, parachute openings included.
    pub g_max: f64,
    /// g_max_entry below the limit (and the case landed).
    pub survivable: bool,
    /// Peak of the total (convective + radiative) stagnation heat rate.
    pub peak_heat_rate_w_cm2: f64,
    /// ∫ q̇ dt over the whole flight, convective plus radiative.
    pub heat_load_j_cm2: f64,
    /// Eq. 15 applied to the heat load.
    pub tps_fraction_pct: f64,
    pub g_max_entry_time_s: f64,
    pub peak_heat_rate_time_s: f64,
    pub drogue_time_s: Option<f64>,
    pub drogue_altitude_m: Option<f64>,
    pub main_time_s: Option<f64>,
    pub main_altitude_m: Option<f64>,
    pub splash_time_s: Option<f64>,
    pub splash_latitude_deg: Option<f64>,
    pub splash_longitude_deg: Option<f64>,
    pub splash_speed_m_s: Option<f64>,
    /// Great-circle distance from the entry interface to splashdown.
    pub downrange_km: Option<f64>,
    /// Flight time to the end of the case.
    pub final_time_s: f64,
    pub steps: u64,
    pub rhs_evals: u64,
    /// Peak convective heat rate (= `peak_heat_rate_w_cm2` without a radiative model).
    pub peak_convective_w_cm2: f64,
    /// Peak radiative heat rate (0 without a radiative model).
    pub peak_radiative_w_cm2: f64,
    pub heat_load_convective_j_cm2: f64,
    pub heat_load_radiative_j_cm2: f64,
    /// At least [`EXTRAPOLATED_SHARE`](crate::kernel::EXTRAPOLATED_SHARE) of the heat load
    /// came from a correlation outside its fit range.
    pub heating_extrapolated: bool,
    /// Highest apogee of a skip: an altitude maximum after the first entry with the load
    /// below [`SKIP_LOAD_G`](crate::kernel::SKIP_LOAD_G) (null when the flight did not skip).
    pub skip_apogee_km: Option<f64>,
    /// Peak dynamic pressure ½ρV² over the whole flight (Earth-relative speed), Pa, and its
    /// time.
    pub q_max_pa: f64,
    pub q_max_time_s: f64,
    /// Mach number and dynamic pressure at drogue deploy (None: no drogue deploy).
    pub mach_drogue: Option<f64>,
    pub q_drogue_pa: Option<f64>,
    /// Whether the drogue deployed inside its stated envelope (None: no deploy, or no
    /// envelope stated).
    pub drogue_in_envelope: Option<bool>,
}
