//! The bounds a campaign spec is checked against: sizes (so that nothing a user sizes can
//! exhaust memory or overflow a count) and physical domains (so that every case flown is a
//! physical case). Each is public so that the command line and the on-disk store check the
//! same numbers.

/// Most cases per campaign (vehicles × design points). 1e10 cases at ~25,000 cases/s per core
/// is over four core-days; beyond it a campaign is better split into several.
pub const MAX_TOTAL_CASES: u64 = 10_000_000_000;

/// Most design points (over all vehicles) a campaign flying terminal-point guidance may have: each
/// has a reference trajectory of its own, computed before the run (about 30 ms each).
pub const MAX_TERMINAL_POINT_DESIGN_POINTS: u64 = 10_000;

/// Most batches (Parquet part files, journal lines) per campaign: beyond a million files a
/// directory listing, a DuckDB glob and a resume's scan become the bottleneck. With
/// [`MAX_BATCH_SIZE`] every campaign up to [`MAX_TOTAL_CASES`] fits.
pub const MAX_BATCHES: u64 = 1_000_000;

/// Most shards a campaign can be split into: a shard is a set of whole batches, so more shards
/// than [`MAX_BATCHES`] would only add empty ones.
pub const MAX_SHARDS: u64 = MAX_BATCHES;

/// Largest `[output] batch_size`: a batch's rows live in memory until its part is written.
pub const MAX_BATCH_SIZE: u64 = 1_000_000;

/// Longest list a spec may hold: values of a factor, rows of a density profile table.
pub const MAX_LIST_LEN: usize = 100_000;

/// Most vehicles a campaign flies (the row stores the vehicle's index as a u16).
pub const MAX_VEHICLES: usize = u16::MAX as usize;

/// Longest name of a campaign or vehicle, in characters (names become file names).
pub const MAX_NAME_LEN: usize = 128;

/// Largest spec file, bytes (1 MiB): a spec is a page of settings, and its text is stored in
/// every part file.
pub const MAX_SPEC_BYTES: u64 = 1 << 20;

/// Largest RK4 step, s. Measured over the paper's corridor (α −10..0°, γ −7.5..−5.5°, a
/// 40 × 40 grid, the three built-in vehicles) against an adaptive run at rtol 1e-10: every
/// case keeps its status up to dt = 2.05 s with the quasi-steady descent and up to 1.4 s with
/// `descent = "full"`; one step more (2.1 s, 1.5 s) and RK4 goes unstable under the
/// parachutes, turning landed cases into `skip_out` with absurd heat loads. At 0.5 s the
/// heat load is within 6e-7 and g_max_entry within 4e-6 of the converged run, with either
/// descent and with parachute drag up to +200 %: a margin of about 3 on the worst case.
pub const MAX_RK4_DT_S: f64 = 0.5;

/// Largest entry speed, m/s (100 km/s): above any solar-system entry (meteoroids arrive at
/// 72 km/s at most, a lunar return at 11 km/s).
pub const MAX_VELOCITY_M_S: f64 = 100_000.0;

/// Highest entry altitude, km: at 1000 km the air is about 3e-15 of its sea-level density,
/// far above any entry interface (the paper's is 120 km).
pub const MAX_ALTITUDE_KM: f64 = 1000.0;

/// Largest vehicle mass, kg (1000 t): ten times the heaviest vehicle ever to enter (the
/// Space Shuttle orbiter, about 100 t).
pub const MAX_MASS_KG: f64 = 1.0e6;

/// Target ranges: half the Earth's circumference (beyond it the short way round is the other
/// way), and crossranges far beyond what a capsule's lift reaches, km.
pub const MAX_TARGET_DOWNRANGE_KM: f64 = 20_000.0;
pub const MAX_TARGET_CROSSRANGE_KM: f64 = 5_000.0;

/// Largest percent departure of a dispersion (those of the percent forms in
/// [`DISPERSIONS`](crate::campaign::dispersion::DISPERSIONS)): +1000 % is eleven times the
/// nominal, far beyond a dispersion, and keeps every flown coefficient finite.
pub const MAX_DISPERSION_PCT: f64 = 1000.0;

/// Largest 1σ of the density profile's ln ρ, percent: 100 % is a factor e at 1σ, several
/// times the largest total perturbations atmosphere models give (Earth-GRAM: ~20–30 % in the
/// lower thermosphere). It keeps the profile's density factor within e^±110 (see
/// [`fill_profile`](crate::campaign::sampling::gauss_markov::fill_profile)).
pub const MAX_SIGMA_PCT: f64 = 100.0;

/// Largest Sutton–Graves constant `[physics] heating_k`, SI: the constants of planetary
/// atmospheres are of order 1e-4 (Earth 1.74e-4, Mars 1.9e-4); 1e-2 keeps every heat rate and
/// heat load finite.
pub const MAX_HEATING_K: f64 = 1e-2;

pub use crate::campaign::sampling::dist::Z_MAX;

// Upper bounds of a vehicle's numbers: far beyond any entry vehicle, tight enough that forces,
// heat rates and ballistic coefficients stay finite whatever the rest of the case.
/// Longest length (nose or base radius), m: the largest entry vehicles are ~10 m across.
pub(crate) const MAX_LENGTH_M: f64 = 100.0;
/// Largest area (reference or canopy), m²: Orion's three mains total 1,401 m².
pub(crate) const MAX_AREA_M2: f64 = 1e5;
/// Largest |aerodynamic coefficient|: Newtonian flow gives C_D ≤ 2 (a flat plate, C_p,max 2).
pub(crate) const MAX_COEFFICIENT: f64 = 10.0;
/// Highest parachute deploy dynamic pressure an envelope may state, Pa (10 MPa: a thousand
/// times what any canopy is qualified for).
pub(crate) const MAX_DEPLOY_Q_PA: f64 = 1e7;
/// Highest parachute deploy Mach number.
pub(crate) const MAX_DEPLOY_MACH: f64 = 10.0;
