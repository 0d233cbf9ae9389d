//! One case from its options, checked and flown: `reentry case` and the Python module's
//! `fly` and `fly_many` all come here, so the same options give the same numbers and the
//! same messages (naming a flag or a keyword, [`Naming`]). The case is assembled by
//! [`assemble`] and flown by [`fly_expanded`], as a campaign's cases are.

use super::dispersion::{Base, Form, DISPERSIONS};
use super::expand::{assemble, CaseIds, DesignPoint, Draws, ExpandedCase};
use super::row::CaseRow;
use super::runner::fly_expanded;
use super::spec::{
    TargetSpec, MAX_AREA_M2, MAX_COEFFICIENT, MAX_DISPERSION_PCT, MAX_HEATING_K, MAX_LENGTH_M,
    MAX_MASS_KG, MAX_RK4_DT_S, MAX_TARGET_CROSSRANGE_KM, MAX_TARGET_DOWNRANGE_KM, MAX_VELOCITY_M_S,
};
use crate::dynamics::entry::Planet;
use crate::guidance::options::{by_key, deadbands_crossed, SETTINGS};
use crate::guidance::terminal_point::ReferenceError;
use crate::guidance::{
    GuidanceLaw, GuidanceSettings, Law, ReferenceInputs, TerminalPointReference,
};
use crate::integrate::{AdaptiveSettings, IntegratorChoice, DEFAULT_RK4_DT_S};
use crate::kernel::control::ActuatorLimits;
use crate::kernel::{
    Descent, EntryInterface, KernelSettings, TrajectoryRecorder, TrajectorySample,
};
use crate::physics::atmosphere::standard_table;
use crate::physics::heating::{HeatingModels, SUTTON_GRAVES_K_EARTH};
use crate::physics::mass::crew_module_wet_mass_kg;
use crate::physics::vehicle::{self, Parachutes, Shape, Vehicle, BUILTIN_NAMES};

/// How a message names an option: `--alpha-deg` on the command line, `alpha_deg` in Python.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Naming {
    Flag,
    Keyword,
}

impl Naming {
    /// The option `key` (snake case) as its user writes it.
    pub fn of(self, key: &str) -> String {
        match self {
            Naming::Flag => format!("--{}", key.replace('_', "-")),
            Naming::Keyword => key.to_string(),
        }
    }
}

/// An option that is out of range or does not apply (bad input: exit code 2).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct CaseError {
    /// The option (snake case) the message is about.
    pub option: &'static str,
    /// The whole message, naming the option as the user wrote it.
    pub message: String,
}

impl CaseError {
    pub fn exit_code(&self) -> i32 {
        crate::exit::USAGE
    }
}

/// The options of one case by name (snake case), in the order `reentry case` lists its
/// flags, the dispersions a campaign draws last: the Python module's keywords, and what
/// `reentry case --from` excludes.
pub const OPTION_KEYS: [&str; OPTION_COUNT] = {
    let mut keys = [""; OPTION_COUNT];
    let mut i = 0;
    while i < BEFORE.len() {
        keys[i] = BEFORE[i];
        i += 1;
    }
    let mut j = 0;
    while j < SETTINGS.len() {
        keys[i] = SETTINGS[j].key;
        i += 1;
        j += 1;
    }
    let mut k = 0;
    while k < AFTER.len() {
        keys[i] = AFTER[k];
        i += 1;
        k += 1;
    }
    let mut m = 0;
    while m < DISPERSIONS.len() {
        keys[i] = DISPERSIONS[m].column;
        i += 1;
        m += 1;
    }
    keys[i] = "density_perturbation";
    keys
};

/// BEFORE, the guidance settings of their table, AFTER, the scalar dispersions of theirs,
/// and the density profile.
const OPTION_COUNT: usize = BEFORE.len() + SETTINGS.len() + AFTER.len() + DISPERSIONS.len() + 1;

/// The case options before the guidance settings.
const BEFORE: [&str; 22] = [
    "vehicle",
    "alpha_deg",
    "gamma_deg",
    "velocity_m_s",
    "altitude_m",
    "heading_deg",
    "latitude_deg",
    "longitude_deg",
    "mass_kg",
    "bank_deg",
    "integrator",
    "dt_s",
    "rtol",
    "full_descent",
    "no_rotation",
    "heating_k",
    "radiative",
    "guidance",
    "target_downrange_km",
    "target_crossrange_km",
    "target_latitude_deg",
    "target_longitude_deg",
];
/// The vehicle's case options, after the guidance settings.
const AFTER: [&str; 5] = ["g_limit", "cd", "cl", "area_m2", "nose_radius_m"];

/// How many of [`OPTION_KEYS`] are flags of `reentry case`: all of them.
pub const FLAG_OPTIONS: usize = OPTION_KEYS.len();

/// Every option of one case, in edge units, as `reentry case` takes them.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseOptions {
    /// A built-in vehicle name, or `custom` (with `cd`, `cl`, `area_m2`, `nose_radius_m`).
    pub vehicle: String,
    pub alpha_deg: f64,
    pub gamma_deg: f64,
    pub velocity_m_s: f64,
    pub altitude_m: f64,
    pub heading_deg: f64,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// Default: the vehicle's (the crew module's wet mass, Eq. 19).
    pub mass_kg: Option<f64>,
    pub bank_deg: f64,
    /// `adaptive` or `rk4`.
    pub integrator: String,
    pub dt_s: Option<f64>,
    pub rtol: Option<f64>,
    pub full_descent: bool,
    pub no_rotation: bool,
    pub heating_k: f64,
    pub radiative: String,
    pub guidance: String,
    pub target_downrange_km: Option<f64>,
    pub target_crossrange_km: Option<f64>,
    pub target_latitude_deg: Option<f64>,
    pub target_longitude_deg: Option<f64>,
    /// The guidance settings given, by their place in [`SETTINGS`] (None: the default).
    pub guidance_settings: [Option<f64>; SETTINGS.len()],
    pub g_limit: f64,
    pub cd: Option<f64>,
    pub cl: Option<f64>,
    pub area_m2: Option<f64>,
    pub nose_radius_m: Option<f64>,
    /// Dispersions applied as a campaign applies its draws (none by default).
    pub draws: Draws,
    /// The case's ids in the rows it gives (0 by default).
    pub ids: CaseIds,
}

impl CaseOptions {
    /// `vehicle` at `alpha_deg` entering at `gamma_deg`, every other option at its default:
    /// the paper's entry interface, no bank, the adaptive integrator, no guidance.
    pub fn new(vehicle: impl Into<String>, alpha_deg: f64, gamma_deg: f64) -> Self {
        let entry = EntryInterface::default();
        Self {
            vehicle: vehicle.into(),
            alpha_deg,
            gamma_deg,
            velocity_m_s: entry.velocity_m_s,
            altitude_m: entry.altitude_m,
            heading_deg: 0.0,
            latitude_deg: 0.0,
            longitude_deg: 0.0,
            mass_kg: None,
            bank_deg: 0.0,
            integrator: "adaptive".into(),
            dt_s: None,
            rtol: None,
            full_descent: false,
            no_rotation: false,
            heating_k: SUTTON_GRAVES_K_EARTH,
            radiative: "none".into(),
            guidance: "none".into(),
            target_downrange_km: None,
            target_crossrange_km: None,
            target_latitude_deg: None,
            target_longitude_deg: None,
            guidance_settings: [None; SETTINGS.len()],
            g_limit: KernelSettings::default().g_limit,
            cd: None,
            cl: None,
            area_m2: None,
            nose_radius_m: None,
            draws: Draws::default(),
            ids: CaseIds::default(),
        }
    }

    /// The guidance setting whose case option is `key` (None: no such setting).
    pub fn guidance_setting_mut(&mut self, key: &str) -> Option<&mut Option<f64>> {
        by_key(key).map(|i| &mut self.guidance_settings[i])
    }
}

/// A guided case's law, settings and actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuidanceSetup {
    pub law: GuidanceLaw,
    pub settings: GuidanceSettings,
    pub limits: ActuatorLimits,
}

/// A checked case, ready to fly.
#[derive(Clone, Debug)]
pub struct PreparedCase {
    pub vehicle: Vehicle,
    pub kernel: KernelSettings,
    pub guidance: Option<GuidanceSetup>,
    pub expanded: ExpandedCase,
}

impl PreparedCase {
    /// What the case's reference depends on is its own nominal entry and target, so a case
    /// alone builds its reference as a campaign builds a design point's.
    pub fn needs_reference(&self) -> bool {
        self.guidance
            .is_some_and(|g| g.law == GuidanceLaw::TerminalPoint)
    }

    /// The terminal-point reference for this case (None unless it flies that law).
    pub fn reference(&self) -> Option<Result<TerminalPointReference, ReferenceError>> {
        let g = self
            .guidance
            .filter(|g| g.law == GuidanceLaw::TerminalPoint)?;
        let x = &self.expanded;
        let target = x.target?;
        Some(
            ReferenceInputs::for_target(
                &x.onboard_vehicle,
                &x.nominal_entry,
                x.case.bank_rad,
                &target,
                &g.settings,
                Planet::earth(self.kernel.rotating_earth),
                standard_table(),
            )
            .build(),
        )
    }

    /// Flies the case (with the terminal-point `reference` when it flies that law).
    pub fn fly(
        &self,
        reference: Option<&Result<TerminalPointReference, ReferenceError>>,
    ) -> CaseRow {
        self.fly_into(reference, None)
    }

    /// Flies the case as [`PreparedCase::fly`] does, keeping its time history every
    /// `interval_s` of flight time.
    pub fn fly_recorded(
        &self,
        reference: Option<&Result<TerminalPointReference, ReferenceError>>,
        interval_s: f64,
    ) -> (CaseRow, Vec<TrajectorySample>) {
        let mut rec = TrajectoryRecorder::new(interval_s);
        let row = self.fly_into(reference, Some(&mut rec));
        (row, rec.into_samples())
    }

    fn fly_into(
        &self,
        reference: Option<&Result<TerminalPointReference, ReferenceError>>,
        rec: Option<&mut TrajectoryRecorder>,
    ) -> CaseRow {
        let (law, settings, limits) = match &self.guidance {
            Some(g) => (Law::of(g.law, reference), g.settings, g.limits),
            None => (
                Law::PredictorCorrector,
                GuidanceSettings::default(),
                ActuatorLimits::default(),
            ),
        };
        fly_expanded(
            self.expanded.clone(),
            &self.kernel,
            &settings,
            &limits,
            law,
            rec,
        )
    }

    /// The fields of `reentry case --json` for `row`, a flight of this case (see
    /// [`row_json`]).
    pub fn json(&self, row: &CaseRow) -> serde_json::Map<String, serde_json::Value> {
        row_json(&self.vehicle.name, row)
    }
}

/// The fields of `reentry case --json` for `row`, a flight of vehicle `vehicle`: the kernel's
/// results, the inputs (the drawn dispersions among them) named as the cases table's columns,
/// and a guided case's outcome.
pub fn row_json(vehicle: &str, row: &CaseRow) -> serde_json::Map<String, serde_json::Value> {
    {
        let mut m = match serde_json::to_value(&row.result) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => unreachable!("a case result serializes to an object"),
        };
        let i = &row.input;
        for (k, v) in [
            ("vehicle", vehicle.into()),
            ("alpha_deg", i.alpha_deg.into()),
            ("gamma_deg", i.gamma_deg.into()),
            ("bank_deg", i.bank_deg.into()),
            ("entry_altitude_m", i.entry_altitude_m.into()),
            ("entry_velocity_m_s", i.entry_velocity_m_s.into()),
            ("entry_gamma_deg", i.entry_gamma_deg.into()),
            ("entry_heading_deg", i.entry_heading_deg.into()),
            ("entry_latitude_deg", i.entry_latitude_deg.into()),
            ("entry_longitude_deg", i.entry_longitude_deg.into()),
            ("mass_kg", i.mass_kg.into()),
            ("c_d", i.c_d.into()),
            ("c_l", i.c_l.into()),
            ("lift_to_drag", (i.c_l / i.c_d).into()),
            (
                "ballistic_coefficient_kg_m2",
                i.ballistic_coefficient_kg_m2.into(),
            ),
        ] {
            m.insert(k.into(), v);
        }
        for (d, v) in DISPERSIONS.iter().zip(&i.dispersions) {
            m.insert(d.column.into(), (*v).into());
        }
        if let Some(o) = &row.guidance {
            m.insert("guidance_law".into(), i.guidance_law.as_str().into());
            if let Ok(serde_json::Value::Object(o)) = serde_json::to_value(o) {
                m.extend(o);
            }
        }
        m
    }
}

/// A number as a message shows it: 1e300, not 301 digits.
fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e9).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// The checks of one set of options, naming them as `naming` says.
struct Checker {
    naming: Naming,
}

impl Checker {
    fn n(&self, key: &str) -> String {
        self.naming.of(key)
    }

    fn err(&self, option: &'static str, message: String) -> CaseError {
        CaseError { option, message }
    }

    fn positive(&self, key: &'static str, v: f64) -> Result<(), CaseError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.err(
                key,
                format!("{} {}: must be a positive number", self.n(key), num(v)),
            ))
        }
    }

    fn bounded(&self, key: &'static str, v: f64, max: f64) -> Result<(), CaseError> {
        self.positive(key, v)?;
        if v > max {
            return Err(self.err(
                key,
                format!("{} {}: at most {}", self.n(key), num(v), num(max)),
            ));
        }
        Ok(())
    }

    fn finite(&self, key: &'static str, v: f64) -> Result<(), CaseError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.err(key, format!("{} {v}: must be a finite number", self.n(key))))
        }
    }

    fn vehicle(&self, o: &CaseOptions) -> Result<Vehicle, CaseError> {
        let custom = [o.cd, o.cl, o.area_m2, o.nose_radius_m];
        let mut v = if o.vehicle == "custom" {
            let (Some(c_d), Some(c_l), Some(area_m2), Some(nose_radius_m)) =
                (o.cd, o.cl, o.area_m2, o.nose_radius_m)
            else {
                return Err(self.err(
                    "vehicle",
                    format!(
                        "{} custom needs all of {}, {}, {} and {}",
                        self.n("vehicle"),
                        self.n("cd"),
                        self.n("cl"),
                        self.n("area_m2"),
                        self.n("nose_radius_m")
                    ),
                ));
            };
            for (key, x, max) in [
                ("cd", c_d, MAX_COEFFICIENT),
                ("area_m2", area_m2, MAX_AREA_M2),
                ("nose_radius_m", nose_radius_m, MAX_LENGTH_M),
            ] {
                self.positive(key, x)?;
                if x > max {
                    return Err(self.err(key, format!("{} {}: at most {max}", self.n(key), num(x))));
                }
            }
            if !(c_l.is_finite() && c_l.abs() <= MAX_COEFFICIENT) {
                return Err(self.err(
                    "cl",
                    format!(
                        "{} {c_l}: must be a finite number between -{MAX_COEFFICIENT} and {MAX_COEFFICIENT}",
                        self.n("cl")
                    ),
                ));
            }
            Vehicle {
                name: "custom".into(),
                shape: Shape::Custom {
                    c_d,
                    c_l,
                    area_m2,
                    nose_radius_m,
                },
                mass_kg: crew_module_wet_mass_kg(),
                cp_max: 2.0,
                parachutes: Parachutes::default(),
            }
        } else {
            if custom.iter().any(Option::is_some) {
                return Err(self.err(
                    "vehicle",
                    format!(
                        "{}, {}, {} and {} apply to {} custom only, not to '{}'",
                        self.n("cd"),
                        self.n("cl"),
                        self.n("area_m2"),
                        self.n("nose_radius_m"),
                        self.n("vehicle"),
                        o.vehicle
                    ),
                ));
            }
            vehicle::builtin(&o.vehicle).ok_or_else(|| {
                self.err(
                    "vehicle",
                    format!(
                        "{} '{}': unknown vehicle; expected one of {}, custom",
                        self.n("vehicle"),
                        o.vehicle,
                        BUILTIN_NAMES.join(", ")
                    ),
                )
            })?
        };
        if let Some(m) = o.mass_kg {
            self.bounded("mass_kg", m, MAX_MASS_KG)?;
            v.mass_kg = m;
        }
        Ok(v)
    }

    fn integrator(&self, o: &CaseOptions) -> Result<IntegratorChoice, CaseError> {
        match o.integrator.as_str() {
            "adaptive" => {
                if let Some(dt) = o.dt_s {
                    return Err(self.err(
                        "dt_s",
                        format!(
                            "{} {dt}: applies to {} rk4 only (the adaptive integrator takes {})",
                            self.n("dt_s"),
                            self.n("integrator"),
                            self.n("rtol")
                        ),
                    ));
                }
                let rtol = o.rtol.unwrap_or(AdaptiveSettings::default().rtol);
                if !(rtol.is_finite() && rtol > 0.0 && rtol < 1.0) {
                    return Err(self.err(
                        "rtol",
                        format!("{} {rtol}: must be in (0, 1)", self.n("rtol")),
                    ));
                }
                Ok(IntegratorChoice::Adaptive(AdaptiveSettings {
                    rtol,
                    ..AdaptiveSettings::default()
                }))
            }
            "rk4" => {
                if let Some(r) = o.rtol {
                    return Err(self.err(
                        "rtol",
                        format!(
                            "{} {r}: applies to the adaptive integrator only (rk4 takes {})",
                            self.n("rtol"),
                            self.n("dt_s")
                        ),
                    ));
                }
                let dt_s = o.dt_s.unwrap_or(DEFAULT_RK4_DT_S);
                if !(dt_s.is_finite() && dt_s > 0.0 && dt_s <= MAX_RK4_DT_S) {
                    return Err(self.err(
                        "dt_s",
                        format!(
                            "{} {dt_s}: must be in (0, {MAX_RK4_DT_S}] s (larger steps do not resolve the entry)",
                            self.n("dt_s")
                        ),
                    ));
                }
                Ok(IntegratorChoice::Rk4 { dt_s })
            }
            other => Err(self.err(
                "integrator",
                format!(
                    "{} '{other}': expected adaptive or rk4",
                    self.n("integrator")
                ),
            )),
        }
    }

    /// The drawn dispersions, in the domains a campaign draws them from (`campaign::spec`,
    /// "What each may draw"), so that every campaign row can be flown again from its draws.
    fn draws(&self, o: &CaseOptions) -> Result<(), CaseError> {
        let d = &o.draws;
        for (kind, &v) in DISPERSIONS.iter().zip(&d.values) {
            self.dispersion(o, kind.column, kind.form, kind.base, v)?;
        }
        if let Some(p) = &d.density_perturbation {
            // A profile drawn with the largest sigma_pct stays within ±110 (e^±110).
            if let Some(x) = p.iter().find(|x| !(x.is_finite() && x.abs() <= 110.0)) {
                return Err(self.err(
                    "density_perturbation",
                    format!(
                        "{} holds {x}: each ln-density perturbation must be within ±110",
                        self.n("density_perturbation")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// One scalar dispersion's value, in the domain its [`Form`] draws from, and what it is
    /// added to still physical as flown.
    fn dispersion(
        &self,
        o: &CaseOptions,
        key: &'static str,
        form: Form,
        base: Option<Base>,
        v: f64,
    ) -> Result<(), CaseError> {
        let max_scale = 1.0 + MAX_DISPERSION_PCT / 100.0;
        let refuse = |why: String| Err(self.err(key, format!("{} {}: {why}", self.n(key), num(v))));
        match form {
            Form::Factor if !(v.is_finite() && v > 0.0 && v <= max_scale) => {
                return refuse(format!("must be in (0, {max_scale}]"));
            }
            Form::Percent if !(v.is_finite() && v > -100.0 && v <= MAX_DISPERSION_PCT) => {
                return refuse(format!("must be in (-100, {MAX_DISPERSION_PCT}] %"));
            }
            Form::SignedPercent if !(v.is_finite() && v.abs() <= MAX_DISPERSION_PCT) => {
                return refuse(format!("must be within ±{MAX_DISPERSION_PCT} %"));
            }
            Form::Added => self.finite(key, v)?,
            _ => {}
        }
        match base {
            Some(Base::Gamma) => {
                let gamma = o.gamma_deg + v;
                if !(gamma.is_finite() && gamma.abs() < 90.0) {
                    return refuse(format!(
                        "the flown flight-path angle {} must satisfy |gamma| < 90",
                        num(gamma)
                    ));
                }
            }
            Some(Base::Velocity) => {
                let speed = o.velocity_m_s + v;
                if !(speed.is_finite() && speed > 0.0 && speed <= MAX_VELOCITY_M_S) {
                    return refuse(format!(
                        "the flown entry speed {} m/s must be in (0, {}] m/s",
                        num(speed),
                        num(MAX_VELOCITY_M_S)
                    ));
                }
            }
            // The row keeps the heading as given plus its draw: any finite angle.
            Some(Base::Heading) => {
                let heading = o.heading_deg + v;
                if !heading.is_finite() {
                    return refuse(format!(
                        "the flown heading {} must be a finite number",
                        num(heading)
                    ));
                }
            }
            // A percent departure above -100 % keeps a positive mass positive.
            Some(Base::Mass) | None => {}
        }
        Ok(())
    }

    /// The target of a guided case, checked: along the entry track or a point, not both.
    fn target(&self, o: &CaseOptions) -> Result<TargetSpec, CaseError> {
        Ok(
            match (
                o.target_downrange_km,
                o.target_latitude_deg,
                o.target_longitude_deg,
            ) {
                (Some(r), None, None) => {
                    if !(r.is_finite() && r > 0.0 && r <= MAX_TARGET_DOWNRANGE_KM) {
                        return Err(self.err(
                            "target_downrange_km",
                            format!(
                                "{} {}: must be in (0, {MAX_TARGET_DOWNRANGE_KM}] km",
                                self.n("target_downrange_km"),
                                num(r)
                            ),
                        ));
                    }
                    let c = o.target_crossrange_km.unwrap_or(0.0);
                    if !(c.is_finite() && c.abs() <= MAX_TARGET_CROSSRANGE_KM) {
                        return Err(self.err(
                            "target_crossrange_km",
                            format!(
                                "{} {}: must be within ±{MAX_TARGET_CROSSRANGE_KM} km",
                                self.n("target_crossrange_km"),
                                num(c)
                            ),
                        ));
                    }
                    TargetSpec::AlongTrack {
                        downrange_km: Some(r),
                        crossrange_km: c,
                    }
                }
                (None, Some(lat), Some(lon)) => {
                    if o.target_crossrange_km.is_some() {
                        return Err(self.err(
                            "target_crossrange_km",
                            format!(
                                "{}: applies with {} only",
                                self.n("target_crossrange_km"),
                                self.n("target_downrange_km")
                            ),
                        ));
                    }
                    if !(lat.is_finite() && lat.abs() <= 90.0 && lon.is_finite()) {
                        return Err(self.err(
                            "target_latitude_deg",
                            format!(
                                "{} {} {} {}: need |lat| ≤ 90 and a finite longitude",
                                self.n("target_latitude_deg"),
                                num(lat),
                                self.n("target_longitude_deg"),
                                num(lon)
                            ),
                        ));
                    }
                    TargetSpec::Geographic {
                        latitude_deg: lat,
                        longitude_deg: lon,
                    }
                }
                (Some(_), lat, lon) if lat.is_some() || lon.is_some() => {
                    let other = if lat.is_some() {
                        "target_latitude_deg"
                    } else {
                        "target_longitude_deg"
                    };
                    return Err(self.err(
                        other,
                        format!(
                            "{} and {} are two targets: give {} R [{} C], or {} and {}, not both",
                            self.n("target_downrange_km"),
                            self.n(other),
                            self.n("target_downrange_km"),
                            self.n("target_crossrange_km"),
                            self.n("target_latitude_deg"),
                            self.n("target_longitude_deg")
                        ),
                    ));
                }
                (None, Some(_), None) | (None, None, Some(_)) => {
                    let (given, missing) = if o.target_latitude_deg.is_some() {
                        ("target_latitude_deg", "target_longitude_deg")
                    } else {
                        ("target_longitude_deg", "target_latitude_deg")
                    };
                    return Err(self.err(
                        missing,
                        format!(
                            "{} needs {} too (a target point is a latitude and a longitude)",
                            self.n(given),
                            self.n(missing)
                        ),
                    ));
                }
                _ => {
                    return Err(self.err(
                        "guidance",
                        format!(
                            "{} {} needs a target: {} R [{} C], or {} and {}",
                            self.n("guidance"),
                            o.guidance,
                            self.n("target_downrange_km"),
                            self.n("target_crossrange_km"),
                            self.n("target_latitude_deg"),
                            self.n("target_longitude_deg")
                        ),
                    ))
                }
            },
        )
    }

    /// The guidance of `o` and its target, checked (None: unguided).
    fn guidance(&self, o: &CaseOptions) -> Result<Option<(GuidanceSetup, TargetSpec)>, CaseError> {
        let targets = [
            ("target_downrange_km", o.target_downrange_km.is_some()),
            ("target_crossrange_km", o.target_crossrange_km.is_some()),
            ("target_latitude_deg", o.target_latitude_deg.is_some()),
            ("target_longitude_deg", o.target_longitude_deg.is_some()),
        ];
        let settings_given = SETTINGS
            .iter()
            .zip(&o.guidance_settings)
            .map(|(s, v)| (s.key, v.is_some()));
        let mut given = targets.into_iter().chain(settings_given);
        let law: GuidanceLaw = o.guidance.parse().map_err(|e| {
            self.err(
                "guidance",
                format!("{} {}: {e}", self.n("guidance"), o.guidance),
            )
        })?;
        if law == GuidanceLaw::None {
            if let Some((key, _)) = given.find(|(_, g)| *g) {
                return Err(self.err(
                    key,
                    format!(
                        "{}: applies with {} predictor-corrector, apollo or terminal-point only",
                        self.n(key),
                        self.n("guidance")
                    ),
                ));
            }
            return Ok(None);
        }
        let target = self.target(o)?;
        let mut settings = GuidanceSettings::default();
        let mut limits = ActuatorLimits::default();
        for (setting, value) in SETTINGS.iter().zip(&o.guidance_settings) {
            let Some(v) = *value else { continue };
            if !setting.contains(v) {
                let whole = if setting.integer {
                    "a whole number "
                } else {
                    ""
                };
                return Err(self.err(
                    setting.key,
                    format!(
                        "{} {}: must be {whole}in [{}, {}]{}",
                        self.n(setting.key),
                        num(v),
                        num(setting.lo),
                        num(setting.hi),
                        setting.unit
                    ),
                ));
            }
            setting.apply(&mut settings, &mut limits, v);
        }
        if let Some((low, high)) = deadbands_crossed(&settings) {
            return Err(self.err(
                "deadband_low_deg",
                format!(
                    "{} {}: the deadband at the end speed must not be wider than {} ({} deg)",
                    self.n("deadband_low_deg"),
                    num(low),
                    self.n("deadband_high_deg"),
                    num(high)
                ),
            ));
        }
        Ok(Some((
            GuidanceSetup {
                law,
                settings,
                limits,
            },
            target,
        )))
    }
}

impl CaseOptions {
    /// Checks every option (messages naming them as `naming` says) and assembles the case.
    pub fn prepare(&self, naming: Naming) -> Result<PreparedCase, CaseError> {
        let c = Checker { naming };
        let o = self;
        let vehicle = c.vehicle(o)?;
        // The spec's bounds, for the same reasons (see `campaign::spec::limits`).
        c.bounded("velocity_m_s", o.velocity_m_s, MAX_VELOCITY_M_S)?;
        c.positive("altitude_m", o.altitude_m)?;
        c.positive("g_limit", o.g_limit)?;
        c.bounded("heating_k", o.heating_k, MAX_HEATING_K)?;
        for (key, v, what) in [
            ("alpha_deg", o.alpha_deg, "|alpha| < 90"),
            ("gamma_deg", o.gamma_deg, "|gamma| < 90"),
            (
                "latitude_deg",
                o.latitude_deg,
                "|latitude| < 90 (the equations are singular at the poles)",
            ),
        ] {
            if !(v.is_finite() && v.abs() < 90.0) {
                return Err(c.err(key, format!("{} {v}: must satisfy {what}", c.n(key))));
            }
        }
        c.finite("heading_deg", o.heading_deg)?;
        c.finite("longitude_deg", o.longitude_deg)?;
        c.finite("bank_deg", o.bank_deg)?;
        let integrator = c.integrator(o)?;
        let radiative = o.radiative.parse().map_err(|e| {
            c.err(
                "radiative",
                format!("{} {}: {e}", c.n("radiative"), o.radiative),
            )
        })?;
        let kernel = KernelSettings {
            integrator,
            rotating_earth: !o.no_rotation,
            heating_k: o.heating_k,
            g_limit: o.g_limit,
            descent: if o.full_descent {
                Descent::Full
            } else {
                Descent::QuasiSteady
            },
            heating: HeatingModels { radiative },
            ..KernelSettings::default()
        };
        if o.altitude_m >= kernel.skip_out_altitude_m {
            return Err(c.err(
                "altitude_m",
                format!(
                    "{} {}: must be below the skip-out altitude of {} m",
                    c.n("altitude_m"),
                    o.altitude_m,
                    kernel.skip_out_altitude_m
                ),
            ));
        }
        c.draws(o)?;
        let guidance = c.guidance(o)?;
        let design = DesignPoint {
            alpha_deg: o.alpha_deg,
            gamma_deg: o.gamma_deg,
            bank_deg: o.bank_deg,
            velocity_m_s: o.velocity_m_s,
            altitude_m: o.altitude_m,
            heading_deg: o.heading_deg,
            latitude_deg: o.latitude_deg,
            longitude_deg: o.longitude_deg,
            mass_kg: vehicle.mass_kg,
            target_downrange_km: None,
            target_crossrange_km: None,
        };
        let law = guidance.map_or(GuidanceLaw::None, |(g, _)| g.law);
        let expanded = assemble(
            o.ids,
            law,
            &vehicle,
            &design,
            &o.draws,
            guidance.map(|(_, t)| t),
        );
        Ok(PreparedCase {
            vehicle,
            kernel,
            guidance: guidance.map(|(g, _)| g),
            expanded,
        })
    }
}

/// Rows flown and handed to the sink at a time by [`fly_rows`]: enough that the cores rarely
/// wait at a slice's end, few enough that a slice's rows (and what the sink makes of them)
/// stay at tens of MB however many rows there are.
pub const SLICE_ROWS: usize = 16_384;

/// Flies rows `0..n` in parallel on `pool` (None: rayon's global pool), slice by slice in
/// row order, and hands each flown slice to `sink` while the next one flies (so that, as in
/// a campaign, writing the rows overlaps flying them): what `sink` returned, slice by slice.
/// A slice's rows are dropped once the sink has them. Row `i` is `case(i)`, prepared when it
/// is flown (a million rows never sit in memory as cases). Each terminal-point reference is computed
/// once for all the rows that share it, as a campaign shares a design point's. Every row is
/// prepared once before any flies, so a refused row is the error (the first one by row
/// number) before any time is spent. `cancel` is looked at before each row is checked or
/// flown and before each reference is built: `Ok(None)` once it is set.
pub fn fly_rows<E: Send, T: Send>(
    n: usize,
    case: impl Fn(usize) -> Result<PreparedCase, E> + Sync,
    pool: Option<&rayon::ThreadPool>,
    cancel: &super::progress::Cancel,
    sink: impl Fn(&[CaseRow]) -> T + Sync,
) -> Result<Option<Vec<T>>, E> {
    use super::references::{shared_references, ReferenceTable};
    use rayon::prelude::*;

    // One pass checks every row (the first refused row, by number, is the error: nothing
    // has flown yet) and keeps the rows that fly the terminal-point law, grouped below by guidance
    // settings and planet (the other inputs of a reference are in its key). Only their
    // numbers are kept: a group's cases are prepared again while its references are built.
    type Scanned<E> = (usize, Result<(GuidanceSettings, bool), E>);
    let scanned: Vec<Scanned<E>> = on(pool, || {
        (0..n)
            .into_par_iter()
            .map(|i| {
                (!cancel.is_cancelled()).then(|| match case(i) {
                    Ok(c) => match c.guidance {
                        Some(g) if c.needs_reference() => {
                            Some((i, Ok((g.settings, c.kernel.rotating_earth))))
                        }
                        _ => None,
                    },
                    Err(e) => Some((i, Err(e))),
                })
            })
            .while_some()
            .flatten()
            .collect()
    });
    if cancel.is_cancelled() {
        return Ok(None);
    }
    let mut groups: Vec<((GuidanceSettings, bool), Vec<usize>)> = Vec::new();
    for (i, c) in scanned {
        let key = c?;
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push(i),
            None => groups.push((key, vec![i])),
        }
    }
    let mut reference_of: std::collections::HashMap<usize, (usize, u32)> =
        std::collections::HashMap::new();
    let mut tables: Vec<Vec<ReferenceTable>> = Vec::new();
    for (group, ((settings, rotating), rows)) in groups.into_iter().enumerate() {
        let xs: Vec<ExpandedCase> = on(pool, || {
            rows.par_iter()
                .map(|&i| case(i).map(|c| c.expanded))
                .collect::<Result<_, E>>()
        })?;
        let Some((built, of_case)) = on(pool, || {
            shared_references(&xs, &settings, Planet::earth(rotating), cancel)
        }) else {
            return Ok(None);
        };
        reference_of.extend(
            rows.into_iter()
                .zip(of_case.into_iter().map(|t| (group, t))),
        );
        tables.push(built.into_iter().map(|(_, t)| t).collect());
    }
    // A slice's rows, or None if `cancel` was set before they had all flown.
    let fly_slice = |range: std::ops::Range<usize>| {
        let len = range.len();
        range
            .into_par_iter()
            .map(|i| {
                (!cancel.is_cancelled()).then(|| {
                    let reference = reference_of.get(&i).map(|&(g, t)| &tables[g][t as usize]);
                    case(i).map(|c| c.fly(reference))
                })
            })
            .while_some()
            .collect::<Result<Vec<CaseRow>, E>>()
            .map(|rows| (rows.len() == len).then_some(rows))
    };
    let mut out = Vec::with_capacity(n.div_ceil(SLICE_ROWS));
    let mut flown: Option<Vec<CaseRow>> = None;
    let mut start = 0;
    while start < n {
        let end = (start + SLICE_ROWS).min(n);
        let done = flown.take();
        let (sunk, next) = on(pool, || {
            rayon::join(|| done.map(|rows| sink(&rows)), || fly_slice(start..end))
        });
        out.extend(sunk);
        let Some(next) = next? else {
            return Ok(None);
        };
        flown = Some(next);
        start = end;
    }
    if let Some(rows) = flown {
        out.push(on(pool, || sink(&rows)));
    }
    Ok(Some(out))
}

/// Runs `f` on `pool`, or where it is called (rayon's global pool) without one.
fn on<R: Send>(pool: Option<&rayon::ThreadPool>, f: impl FnOnce() -> R + Send) -> R {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}
