//! Inputs of one case, already resolved to numbers: the kernel knows nothing of shapes,
//! specs or dispersions.

use crate::dynamics::entry::EntryState;
use crate::integrate::IntegratorChoice;
use crate::physics::heating::{HeatingModels, SUTTON_GRAVES_K_EARTH};
use crate::physics::vehicle::{ParachuteStage, Vehicle};

/// The state at the entry interface (SI; angles in radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EntryInterface {
    pub altitude_m: f64,
    /// Earth-relative speed.
    pub velocity_m_s: f64,
    /// Flight-path angle, negative below the horizon.
    pub gamma_rad: f64,
    /// Heading, measured north from east.
    pub heading_rad: f64,
    pub latitude_rad: f64,
    pub longitude_rad: f64,
}

impl EntryInterface {
    /// The entry state at the interface, no heat taken yet.
    pub fn state(&self) -> EntryState {
        EntryState::from([
            self.velocity_m_s,
            self.gamma_rad,
            self.heading_rad,
            self.altitude_m,
            self.longitude_rad,
            self.latitude_rad,
            0.0,
            0.0,
        ])
    }
}

impl Default for EntryInterface {
    /// The paper's entry interface (120 km, Section IV.B) at 11 km/s, due east from (0°, 0°),
    /// with the flown flight-path angle of −6.13° (Section VI.B).
    fn default() -> Self {
        Self {
            altitude_m: 120_000.0,
            velocity_m_s: 11_000.0,
            gamma_rad: (-6.13f64).to_radians(),
            heading_rad: 0.0,
            latitude_rad: 0.0,
            longitude_rad: 0.0,
        }
    }
}

/// One parachute stage as the kernel sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chute {
    /// C_D · A of all canopies of the stage, m².
    pub cd_area_m2: f64,
    pub deploy_mach: f64,
    pub fill_time_s: f64,
    /// The stated deploy envelope (None: not stated).
    pub max_deploy_mach: Option<f64>,
    pub max_deploy_q_pa: Option<f64>,
}

impl Chute {
    pub(crate) fn from_stage(stage: &ParachuteStage, cd_scale: f64) -> Self {
        Self {
            cd_area_m2: stage.c_d * cd_scale * stage.area_m2,
            deploy_mach: stage.deploy_mach,
            fill_time_s: stage.fill_time_s,
            max_deploy_mach: stage.max_deploy_mach,
            max_deploy_q_pa: stage.max_deploy_q_pa,
        }
    }
}

/// The vehicle at its commanded angle of attack, as plain numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EntryVehicle {
    pub mass_kg: f64,
    pub reference_area_m2: f64,
    pub c_d: f64,
    pub c_l: f64,
    pub nose_radius_m: f64,
    pub drogue: Chute,
    pub main: Chute,
    /// Drogues cut away when the mains deploy (Orion's sequence).
    pub release_drogues_at_main: bool,
}

impl EntryVehicle {
    /// Resolves a vehicle at angle of attack `alpha_rad` (hypersonic Newtonian coefficients,
    /// held through the supersonic regime as the paper assumes, Section V.D).
    pub fn at_alpha(vehicle: &Vehicle, alpha_rad: f64) -> Self {
        let c = vehicle.coefficients(alpha_rad);
        Self {
            mass_kg: vehicle.mass_kg,
            reference_area_m2: vehicle.reference_area_m2(),
            c_d: c.c_d,
            c_l: c.c_l,
            nose_radius_m: vehicle.nose_radius_m(),
            drogue: Chute::from_stage(&vehicle.parachutes.drogue, 1.0),
            main: Chute::from_stage(&vehicle.parachutes.main, 1.0),
            release_drogues_at_main: vehicle.parachutes.release_drogues_at_main,
        }
    }

    /// Ballistic coefficient β = m / (C_D A_ref), kg/m².
    pub fn ballistic_coefficient(&self) -> f64 {
        self.mass_kg / (self.c_d * self.reference_area_m2)
    }
}

/// How the descent under the open mains is flown.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
pub enum Descent {
    /// Quasi-steady terminal descent once the canopy is open and settled (see
    /// `kernel::descent`): about 15 steps instead of about 800.
    #[default]
    QuasiSteady,
    /// Eqs. 7–12 all the way to the water.
    Full,
}

/// How a case is flown and judged; shared by every case of a campaign.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct KernelSettings {
    pub integrator: IntegratorChoice,
    /// Earth rotation on (the paper) or off (the planar reference model).
    pub rotating_earth: bool,
    /// Sutton–Graves constant, SI (Eq. 13).
    pub heating_k: f64,
    /// Survivability limit on g_max_entry, in g (the paper's 9 G).
    pub g_limit: f64,
    /// Flight-time limit, s.
    pub max_time_s: f64,
    /// Climbing through this altitude ends the case as `skip_out`: above it the density is
    /// below 1e-9 of sea level, so what follows is a Kepler arc and a different entry.
    pub skip_out_altitude_m: f64,
    pub descent: Descent,
    /// Heating correlations; absent from the spec hash while they are the defaults, so that a
    /// spec without radiation keeps its hash.
    #[serde(skip_serializing_if = "HeatingModels::is_default")]
    pub heating: HeatingModels,
}

impl Default for KernelSettings {
    fn default() -> Self {
        Self {
            integrator: IntegratorChoice::default(),
            rotating_earth: true,
            heating_k: SUTTON_GRAVES_K_EARTH,
            g_limit: 9.0,
            // Entry (~500 s) plus the descent under the mains (~1300 s), with margin for a
            // skipping trajectory that comes back.
            max_time_s: 7200.0,
            skip_out_altitude_m: 200_000.0,
            descent: Descent::default(),
            heating: HeatingModels::default(),
        }
    }
}

/// Everything that differs between two cases of a campaign.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EntryCase {
    pub vehicle: EntryVehicle,
    pub entry: EntryInterface,
    /// Bank angle σ, rad (0 = full lift up).
    pub bank_rad: f64,
}
