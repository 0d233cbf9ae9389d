//! Expansion: case_id → the case's inputs, as a pure function of the spec.
//!
//! Case ids are law-major, then vehicle-major: `case_id = law_index · cases_per_law +
//! vehicle_index · cases_per_vehicle + design_index` (one law: `law_index` = 0). Every vehicle
//! flies the same design points (the paper's 1600 α–γ combinations per vehicle), so vehicles
//! are compared on common numbers. Factor values of design point k depend only on (seed, k);
//! dispersions of a case only on (seed, case_id mod cases_per_law, purpose): every law flies
//! every case with the same draws, so laws are compared on the same dispersed cases. Nothing
//! is enumerated or stored: any case can be rebuilt alone, which is what makes sharding,
//! resuming and bit-identical results independent of how the work was split.

use super::dispersion::{Flown, DISPERSIONS, NONE};
use super::progress::Cancel;
use super::references::References;
use super::row::{CaseInputs, DENSITY_PROFILE_NODES, DENSITY_PROFILE_STEP_KM};
use super::sampling::{dist, gauss_markov, lhs, rng, sobol};
use super::spec::{CampaignSpec, Design, Factor, FactorName, TargetSpec};
use crate::guidance::{GuidanceLaw, Target};
use crate::kernel::{Chute, EntryCase, EntryInterface, EntryVehicle};
use crate::physics::vehicle::Vehicle;

const P_DENSITY_PROFILE: u64 = rng::purpose("dispersion.density_profile");
const P_MONTE_CARLO: u64 = rng::purpose("design.monte-carlo");

/// One expanded case: the row's inputs and what the kernel flies.
#[derive(Clone, Debug)]
pub struct ExpandedCase {
    pub inputs: CaseInputs,
    pub case: EntryCase,
    /// Whole-profile density scale factor.
    pub density_scale: f64,
    /// ln-density perturbation at the nodes, exactly the f32 values stored in the row.
    pub density_profile: Option<[f64; DENSITY_PROFILE_NODES]>,
    /// Where a guided case is to land.
    pub target: Option<Target>,
    /// The nominal vehicle, as the flight computer knows it (no dispersions).
    pub onboard_vehicle: EntryVehicle,
    /// The design point's entry before its dispersions (what guidance is planned for).
    pub nominal_entry: EntryInterface,
}

/// The spec, prepared for random access by case_id.
pub struct Expansion<'a> {
    spec: &'a CampaignSpec,
    per_vehicle: u64,
    per_law: u64,
    /// Grid design: (factor position, number of levels), slowest first.
    radix: Vec<(usize, u64)>,
    /// Sampling designs: the position of each factor among the varying ones (its dimension).
    dims: Vec<Option<u64>>,
    vehicle_names: Vec<String>,
    references: std::sync::OnceLock<References>,
}

impl<'a> Expansion<'a> {
    pub fn new(spec: &'a CampaignSpec) -> Self {
        let mut radix = Vec::new();
        let mut dims = Vec::with_capacity(spec.factors.len());
        let mut next_dim = 0u64;
        for (pos, (_, f)) in spec.factors.iter().enumerate() {
            let levels = match f {
                Factor::Fixed(_) => 1,
                Factor::Values(v) => v.len() as u64,
                Factor::Grid { count, .. } => *count as u64,
                Factor::Distribution(_) => 0,
            };
            if levels > 1 {
                radix.push((pos, levels));
            }
            if matches!(f, Factor::Fixed(_)) {
                dims.push(None);
            } else {
                dims.push(Some(next_dim));
                next_dim += 1;
            }
        }
        let per_vehicle = match spec.design {
            Design::Grid => radix.iter().map(|&(_, n)| n).product(),
            Design::MonteCarlo { samples }
            | Design::LatinHypercube { samples }
            | Design::Sobol { samples } => samples,
        };
        Self {
            spec,
            per_vehicle,
            per_law: per_vehicle.saturating_mul(spec.vehicles.len() as u64),
            radix,
            dims,
            vehicle_names: spec.vehicles.iter().map(|v| v.name.clone()).collect(),
            references: std::sync::OnceLock::new(),
        }
    }

    /// The terminal-point references of the campaign's design points, computed on first use (empty
    /// when no case flies terminal-point guidance).
    pub fn references(&self) -> &References {
        self.references.get_or_init(|| {
            References::build(self.spec, self, &Cancel::default())
                .expect("a cancel nobody holds is never set")
        })
    }

    /// As [`Expansion::references`], unless `cancel` is set while they are built (None, and
    /// nothing kept).
    pub(crate) fn references_unless(&self, cancel: &Cancel) -> Option<&References> {
        if let Some(r) = self.references.get() {
            return Some(r);
        }
        let built = References::build(self.spec, self, cancel)?;
        Some(self.references.get_or_init(|| built))
    }

    /// Gives the expansion its references, computed before (read back from a store), so
    /// that [`Expansion::references`] does not compute them again. False when it already
    /// has them.
    pub(crate) fn provide_references(&self, refs: References) -> bool {
        self.references.set(refs).is_ok()
    }

    /// How many distinct terminal-point references the design points need (counted, not computed).
    pub(crate) fn references_needed(&self) -> u64 {
        super::references::count_references(self)
    }

    pub fn cases_per_vehicle(&self) -> u64 {
        self.per_vehicle
    }

    /// The cases one law flies (all of them with one law).
    pub fn cases_per_law(&self) -> u64 {
        self.per_law
    }

    pub fn total_cases(&self) -> u64 {
        // At most `spec::MAX_TOTAL_CASES` for a validated spec.
        self.per_law
            .saturating_mul(self.spec.guidance.law.len() as u64)
    }

    pub fn vehicle_names(&self) -> &[String] {
        &self.vehicle_names
    }

    /// The design value of factor `pos` at design point `k`.
    fn factor_value(&self, pos: usize, k: u64) -> f64 {
        let (_, f) = &self.spec.factors[pos];
        let seed = self.spec.seed;
        match f {
            Factor::Fixed(v) => *v,
            Factor::Values(_) | Factor::Grid { .. } if self.spec.design == Design::Grid => {
                // Mixed-radix digit of k for this factor; the last factor varies fastest.
                let mut rest = k;
                let mut digit = 0;
                for &(p, n) in self.radix.iter().rev() {
                    if p == pos {
                        digit = rest % n;
                        break;
                    }
                    rest /= n;
                }
                match f {
                    Factor::Values(levels) => levels[digit as usize],
                    Factor::Grid { start, stop, count } => grid_level(*start, *stop, *count, digit),
                    _ => unreachable!(),
                }
            }
            _ => {
                let dim = self.dims[pos].expect("varying factor has a dimension");
                let u_raw = match self.spec.design {
                    Design::MonteCarlo { .. } => rng::unit(seed, k, P_MONTE_CARLO, dim),
                    Design::LatinHypercube { samples } => lhs::lhs_unit(k, samples, dim, seed),
                    Design::Sobol { .. } => sobol::scrambled(k, dim as usize, seed),
                    Design::Grid => unreachable!("distributions are refused in grid designs"),
                };
                // The uniforms are multiples of 2^-53 in [0, 1); hold them in [2^-53, 1 - 2^-53],
                // the range `dist::Z_MAX` is derived from (the upper limit is never active).
                let u = u_raw.clamp(f64::EPSILON / 2.0, 1.0 - f64::EPSILON / 2.0);
                match f {
                    Factor::Values(levels) => {
                        let i = ((u * levels.len() as f64) as usize).min(levels.len() - 1);
                        levels[i]
                    }
                    Factor::Distribution(d) => dist::quantile(d, u),
                    Factor::Grid { start, stop, .. } => dist::lerp(*start, *stop, u),
                    Factor::Fixed(_) => unreachable!(),
                }
            }
        }
    }

    /// Builds case `case_id` (must be below [`Expansion::total_cases`]).
    pub fn case(&self, case_id: u64) -> ExpandedCase {
        let spec = self.spec;
        let law = spec.guidance.law.as_slice()[(case_id / self.per_law) as usize];
        // The case's number within its law: what its dispersions are drawn from.
        let draw_id = case_id % self.per_law;
        let vehicle_index = (draw_id / self.per_vehicle) as usize;
        let k = draw_id % self.per_vehicle;
        let vehicle = &spec.vehicles[vehicle_index];
        let nominal = &spec.entry;

        let mut alpha_deg = 0.0;
        let mut gamma_deg = 0.0;
        let mut bank_deg = nominal.bank_deg;
        let mut velocity = nominal.velocity_m_s;
        let mut altitude = nominal.altitude_m;
        let mut heading_deg = nominal.heading_deg;
        let mut latitude_deg = nominal.latitude_deg;
        let mut longitude_deg = nominal.longitude_deg;
        let mut mass = vehicle.mass_kg;
        let mut target_downrange_km = None;
        let mut target_crossrange_km = None;
        for (pos, (name, _)) in spec.factors.iter().enumerate() {
            let v = self.factor_value(pos, k);
            match name {
                FactorName::AlphaDeg => alpha_deg = v,
                FactorName::GammaDeg => gamma_deg = v,
                FactorName::BankDeg => bank_deg = v,
                FactorName::VelocityMS => velocity = v,
                FactorName::AltitudeKm => altitude = v * 1e3,
                FactorName::HeadingDeg => heading_deg = v,
                FactorName::LatitudeDeg => latitude_deg = v,
                FactorName::LongitudeDeg => longitude_deg = v,
                FactorName::MassKg => mass = v,
                FactorName::TargetDownrangeKm => target_downrange_km = Some(v),
                FactorName::TargetCrossrangeKm => target_crossrange_km = Some(v),
            }
        }

        let d = &spec.dispersions;
        let seed = spec.seed;
        let mut draws = Draws::default();
        // Each dispersion's uniform from its own stream (as `dist::sample` draws it), then
        // correlated by the spec's copula if it has one, then through its inverse CDF.
        let mut u = [0.5; DISPERSIONS.len()];
        for ((u, dist), kind) in u.iter_mut().zip(&d.scalars).zip(&DISPERSIONS) {
            if dist.is_some() {
                *u = rng::first_open_unit(seed, draw_id, kind.purpose);
            }
        }
        if let Some(c) = &d.correlation {
            c.copula.correlate(&mut u);
        }
        for (((value, dist), kind), u) in draws
            .values
            .iter_mut()
            .zip(&d.scalars)
            .zip(&DISPERSIONS)
            .zip(u)
        {
            if let Some(dist) = dist {
                // A factor's draw stays above -100 % (validation), so the factor is positive.
                *value = kind.stored(dist::quantile(dist, u));
            }
        }
        if let Some(p) = &d.density_profile {
            let mut buf = [0f64; DENSITY_PROFILE_NODES];
            let mut r = rng::stream(seed, draw_id, P_DENSITY_PROFILE);
            gauss_markov::fill_profile(
                &mut r,
                &p.sigma_pct,
                p.correlation_km,
                DENSITY_PROFILE_STEP_KM,
                &mut buf,
            );
            draws.density_perturbation = Some(buf.map(|b| b as f32));
        }
        let design = DesignPoint {
            alpha_deg,
            gamma_deg,
            bank_deg,
            velocity_m_s: velocity,
            altitude_m: altitude,
            heading_deg,
            latitude_deg,
            longitude_deg,
            mass_kg: mass,
            target_downrange_km,
            target_crossrange_km,
        };
        let ids = CaseIds {
            case_id,
            vehicle_index: vehicle_index as u16,
            design_index: k,
        };
        assemble(ids, law, vehicle, &design, &draws, spec.guidance.target)
    }

    /// Range (min, max) of a factor's design values, for `reentry validate`; distributions
    /// report the values they can draw ([`dist::support`]: mean ± Z_MAX·sd for a normal).
    pub fn factor_range(&self, pos: usize) -> (f64, f64) {
        self.spec.factors[pos].1.range()
    }
}

/// Where a case sits in its campaign (or, for cases flown alone, its row number).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CaseIds {
    pub case_id: u64,
    pub vehicle_index: u16,
    pub design_index: u64,
}

/// A design point: the values of the spec's factors (edge units; the altitude in m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignPoint {
    pub alpha_deg: f64,
    pub gamma_deg: f64,
    pub bank_deg: f64,
    pub velocity_m_s: f64,
    pub altitude_m: f64,
    pub heading_deg: f64,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub mass_kg: f64,
    /// Override the target spec's along-track range and offset.
    pub target_downrange_km: Option<f64>,
    pub target_crossrange_km: Option<f64>,
}

/// A case's drawn dispersions, as the `cases` table stores them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Draws {
    /// The scalar dispersions, in the order of [`DISPERSIONS`].
    pub values: [f64; DISPERSIONS.len()],
    /// ln-density perturbation at the profile nodes, as stored (None: no profile).
    pub density_perturbation: Option<[f32; DENSITY_PROFILE_NODES]>,
}

impl Default for Draws {
    /// No dispersion.
    fn default() -> Self {
        Self {
            values: NONE,
            density_perturbation: None,
        }
    }
}

/// The case flown from a design point and its draws: the one place where dispersions are
/// applied, for campaign cases and for cases given row by row (`reentry case`, Python).
pub fn assemble(
    ids: CaseIds,
    law: GuidanceLaw,
    vehicle: &Vehicle,
    design: &DesignPoint,
    draws: &Draws,
    target: Option<TargetSpec>,
) -> ExpandedCase {
    let DesignPoint {
        alpha_deg,
        gamma_deg,
        bank_deg,
        altitude_m: altitude,
        heading_deg,
        latitude_deg,
        longitude_deg,
        ..
    } = *design;
    let mut target_downrange_km = design.target_downrange_km;
    let mut target_crossrange_km = design.target_crossrange_km;
    let stored = draws
        .density_perturbation
        .unwrap_or([0f32; DENSITY_PROFILE_NODES]);
    // Fly exactly what the row stores.
    let density_profile = draws.density_perturbation.map(|p| p.map(f64::from));

    let mut onboard_vehicle = EntryVehicle::at_alpha(vehicle, alpha_deg.to_radians());
    onboard_vehicle.mass_kg = design.mass_kg;
    let mut flown = Flown {
        vehicle: onboard_vehicle,
        parachute_cd_factor: 1.0,
        density_scale: 1.0,
        gamma_deg,
        velocity_m_s: design.velocity_m_s,
        d_heading_deg: 0.0,
    };
    for (kind, &x) in DISPERSIONS.iter().zip(&draws.values) {
        (kind.apply)(&mut flown, x);
    }
    let mut ev = flown.vehicle;
    let chute = flown.parachute_cd_factor;
    ev.drogue = Chute::from_stage(&vehicle.parachutes.drogue, chute);
    ev.main = Chute::from_stage(&vehicle.parachutes.main, chute);

    let entry_gamma_deg = flown.gamma_deg;
    let entry_velocity = flown.velocity_m_s;
    let entry_heading_deg = heading_deg + flown.d_heading_deg;
    // The row keeps the degrees as given; what is flown is reduced first, so that a huge
    // angle keeps its precision (and the dispersion is not lost against it).
    let flown_heading_deg = reduce_deg(reduce_deg(heading_deg) + flown.d_heading_deg);
    let case = EntryCase {
        vehicle: ev,
        entry: EntryInterface {
            altitude_m: altitude,
            velocity_m_s: entry_velocity,
            gamma_rad: entry_gamma_deg.to_radians(),
            heading_rad: flown_heading_deg.to_radians(),
            latitude_rad: latitude_deg.to_radians(),
            longitude_rad: reduce_deg(longitude_deg).to_radians(),
        },
        bank_rad: reduce_deg(bank_deg).to_radians(),
    };
    // The target is laid out from the design point's entry, before its dispersions: the
    // flight computer is told where to land, whatever the entry it then flies.
    let target = target.map(|t| match t {
        TargetSpec::AlongTrack {
            downrange_km,
            crossrange_km,
        } => {
            let down = target_downrange_km.or(downrange_km).unwrap_or(0.0);
            let cross = target_crossrange_km.unwrap_or(crossrange_km);
            target_downrange_km = Some(down);
            target_crossrange_km = Some(cross);
            Target::along_track(
                latitude_deg.to_radians(),
                reduce_deg(longitude_deg).to_radians(),
                reduce_deg(heading_deg).to_radians(),
                down * 1e3,
                cross * 1e3,
            )
        }
        TargetSpec::Geographic {
            latitude_deg,
            longitude_deg,
        } => Target {
            latitude_rad: latitude_deg.to_radians(),
            longitude_rad: reduce_deg(longitude_deg).to_radians(),
        },
    });
    let inputs = CaseInputs {
        case_id: ids.case_id,
        vehicle_index: ids.vehicle_index,
        design_index: ids.design_index,
        alpha_deg,
        gamma_deg,
        bank_deg,
        entry_altitude_m: altitude,
        entry_velocity_m_s: entry_velocity,
        entry_gamma_deg,
        entry_heading_deg,
        entry_latitude_deg: latitude_deg,
        entry_longitude_deg: longitude_deg,
        mass_kg: ev.mass_kg,
        c_d: ev.c_d,
        c_l: ev.c_l,
        ballistic_coefficient_kg_m2: ev.ballistic_coefficient(),
        dispersions: draws.values,
        density_perturbation: stored,
        guidance_law: law,
        target_downrange_km,
        target_crossrange_km,
    };
    let nominal_entry = EntryInterface {
        velocity_m_s: design.velocity_m_s,
        gamma_rad: gamma_deg.to_radians(),
        heading_rad: reduce_deg(heading_deg).to_radians(),
        ..case.entry
    };
    ExpandedCase {
        inputs,
        case,
        density_scale: flown.density_scale,
        density_profile,
        target,
        onboard_vehicle,
        nominal_entry,
    }
}

/// An angle in degrees reduced modulo 360 (exact, keeps the sign; the identity below 360 in
/// magnitude), so that its conversion to radians keeps full precision.
fn reduce_deg(deg: f64) -> f64 {
    deg % 360.0
}

/// Level `i` of `count` evenly spaced values from `start` to `stop` inclusive, computed so that
/// both ends are exact.
fn grid_level(start: f64, stop: f64, count: usize, i: u64) -> f64 {
    if count <= 1 {
        return start;
    }
    let t = i as f64 / (count - 1) as f64;
    if i as usize == count - 1 {
        stop
    } else {
        dist::lerp(start, stop, t)
    }
}
