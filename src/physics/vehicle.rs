//! Entry vehicles: shapes and their Newtonian coefficients, the paper's three built-in vehicles
//! (Section V, Table 1), parachute data (Eqs. 27–30) and user-defined vehicles read with serde
//! (e.g. from a `[vehicle]` TOML table).
//!
//! Units are SI and angles are radians everywhere except in [`VehicleDef`], the user-facing
//! definition, whose angles are in degrees (`half_angle_deg`, `base_latitude_deg`).

use std::f64::consts::PI;
use std::fmt;

use serde::{Deserialize, Serialize};

use crate::physics::aero::{self, AeroCoefficients};
use crate::physics::mass;

/// Classical Newtonian stagnation pressure coefficient, the default C_p,max.
pub const DEFAULT_CP_MAX: f64 = 2.0;

/// Total volume of the Orion Crew Module from the paper's solid model (m³, Section V.A).
pub const ORION_VOLUME_M3: f64 = 30.89;
/// Orion's published habitable volume, 316 ft³ (m³, Section V.A).
pub const ORION_HABITABLE_VOLUME_M3: f64 = 8.95;
/// Orion's maximum diameter (m, Fig. 3), the length scaled to size the truncated sphere.
pub const ORION_DIAMETER_M: f64 = 5.03;
/// Base latitude μ_b of the truncated sphere (degrees, Table 1).
pub const TRUNCATED_SPHERE_BASE_LATITUDE_DEG: f64 = 24.55;

/// Names accepted by [`builtin`], in the paper's order from least to most blunt.
pub const BUILTIN_NAMES: [&str; 3] = ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"];

/// Eq. 16: volume of the two-person vehicle, V_Orion − V_hab / 2 = 26.415 m³ (printed rounded
/// as 26.42 m³; the unrounded value is used).
pub fn final_volume_m3() -> f64 {
    ORION_VOLUME_M3 - 0.5 * ORION_HABITABLE_VOLUME_M3
}

/// Linear scale factor from Orion to the two-person truncated sphere,
/// (V_final / V_Orion)^(1/3) ≈ 0.94917 (the same shape at a smaller volume).
pub fn truncated_sphere_scale() -> f64 {
    (final_volume_m3() / ORION_VOLUME_M3).cbrt()
}

/// Base radius of the built-in truncated sphere, 5.03 m · (V_final / V_Orion)^(1/3) / 2 ≈ 2.3872 m.
pub fn truncated_sphere_base_radius_m() -> f64 {
    0.5 * ORION_DIAMETER_M * truncated_sphere_scale()
}

// ---------------------------------------------------------------------------------------------
// Shapes
// ---------------------------------------------------------------------------------------------

/// The kind of a [`Shape`], as spelled in a vehicle definition (`shape = "sphere-cone"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShapeKind {
    /// `"sphere-cone"`
    SphereCone,
    /// `"truncated-sphere"`
    TruncatedSphere,
    /// `"custom"`
    Custom,
}

impl ShapeKind {
    /// The name used in vehicle definitions.
    pub fn as_str(self) -> &'static str {
        match self {
            ShapeKind::SphereCone => "sphere-cone",
            ShapeKind::TruncatedSphere => "truncated-sphere",
            ShapeKind::Custom => "custom",
        }
    }
}

impl fmt::Display for ShapeKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Geometry of an entry vehicle's forebody, which fixes its hypersonic coefficients.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "kebab-case")]
pub enum Shape {
    /// Sphere-capped cone (Eqs. 23–24).
    SphereCone {
        /// Cone half angle δ_c (rad).
        half_angle_rad: f64,
        /// Radius of the spherical nose cap r_n (m).
        nose_radius_m: f64,
        /// Base (maximum) radius r_b (m).
        base_radius_m: f64,
    },
    /// Truncated sphere, a spherical-cap heat shield (Eqs. 25–26).
    TruncatedSphere {
        /// Angle μ_b between the symmetry axis and the cap's rim, seen from the sphere's centre
        /// (rad); 90° is a hemisphere, → 0 a flat plate.
        base_latitude_rad: f64,
        /// Base (maximum) radius r_b (m).
        base_radius_m: f64,
    },
    /// Fixed coefficients, independent of the angle of attack.
    Custom {
        /// Drag coefficient.
        c_d: f64,
        /// Lift coefficient.
        c_l: f64,
        /// Reference area (m²).
        area_m2: f64,
        /// Nose radius for stagnation-point heating (m).
        nose_radius_m: f64,
    },
}

impl Shape {
    /// The kind of this shape.
    pub fn kind(&self) -> ShapeKind {
        match self {
            Shape::SphereCone { .. } => ShapeKind::SphereCone,
            Shape::TruncatedSphere { .. } => ShapeKind::TruncatedSphere,
            Shape::Custom { .. } => ShapeKind::Custom,
        }
    }

    /// Reference area A_ref (m²): the base area π r_b² for the Newtonian shapes, the given area
    /// for a custom shape.
    pub fn reference_area_m2(&self) -> f64 {
        match *self {
            Shape::SphereCone { base_radius_m, .. }
            | Shape::TruncatedSphere { base_radius_m, .. } => PI * base_radius_m * base_radius_m,
            Shape::Custom { area_m2, .. } => area_m2,
        }
    }

    /// Nose radius r_n (m) used for stagnation-point heating. For a truncated sphere it is the
    /// radius of the spherical cap, r_n = r_b / sin μ_b.
    pub fn nose_radius_m(&self) -> f64 {
        match *self {
            Shape::SphereCone { nose_radius_m, .. } | Shape::Custom { nose_radius_m, .. } => {
                nose_radius_m
            }
            Shape::TruncatedSphere {
                base_latitude_rad,
                base_radius_m,
            } => base_radius_m / base_latitude_rad.sin(),
        }
    }

    /// Lift and drag coefficients at the angle of attack `alpha_rad` (Eqs. 21–26) with the
    /// stagnation pressure coefficient `cp_max`. A custom shape returns its fixed coefficients
    /// whatever `alpha_rad` and `cp_max`.
    pub fn coefficients(&self, alpha_rad: f64, cp_max: f64) -> AeroCoefficients {
        match *self {
            Shape::SphereCone {
                half_angle_rad,
                nose_radius_m,
                base_radius_m,
            } => {
                let (c_a, c_n) = aero::sphere_cone_axial_normal(
                    alpha_rad,
                    half_angle_rad,
                    nose_radius_m,
                    base_radius_m,
                    cp_max,
                );
                AeroCoefficients::from_axial_normal(c_a, c_n, alpha_rad)
            }
            Shape::TruncatedSphere {
                base_latitude_rad, ..
            } => {
                let (c_a, c_n) =
                    aero::truncated_sphere_axial_normal(alpha_rad, base_latitude_rad, cp_max);
                AeroCoefficients::from_axial_normal(c_a, c_n, alpha_rad)
            }
            Shape::Custom { c_d, c_l, .. } => AeroCoefficients { c_l, c_d },
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Parachutes
// ---------------------------------------------------------------------------------------------

/// One parachute stage (all canopies of the stage together).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ParachuteStage {
    /// Number of canopies (informative: `area_m2` is already the total).
    pub count: u32,
    /// Drag coefficient of one canopy, referred to its nominal area.
    pub c_d: f64,
    /// Total reference area of all canopies of the stage (m²).
    pub area_m2: f64,
    /// The stage deploys when the Mach number falls to this value.
    pub deploy_mach: f64,
    /// Time from deployment to full inflation (s); 0 means the full drag area at once, the
    /// paper's instantaneous switch of β.
    pub fill_time_s: f64,
}

impl ParachuteStage {
    /// Drag area C_D·A of the fully open stage (m²).
    pub fn full_drag_area_m2(&self) -> f64 {
        self.c_d * self.area_m2
    }

    /// Drag area C_D·A (m²) `time_since_deploy_s` seconds after deployment; see [`drag_area_m2`].
    pub fn drag_area_m2(&self, time_since_deploy_s: f64) -> f64 {
        drag_area_m2(self, time_since_deploy_s)
    }
}

/// Fraction of the full drag area reached `time_since_deploy_s` after deployment, for a fill
/// time `fill_time_s`.
///
/// Growth law: the cubic "smoothstep" s(τ) = 3τ² − 2τ³ with τ = t / t_fill. It rises from 0 to 1
/// with zero slope at both ends, so the drag area, and with it the vehicle's acceleration, is
/// continuous *and* has a continuous first derivative at deployment and at full inflation:
/// an adaptive integrator sees no kink to resolve, and a fixed-step RK4 keeps its order across
/// the fill. It also starts slowly, as a canopy does while it is still stretching and filling,
/// and its mean over the fill is ½, like a linear ramp of the same duration.
///
/// Before deployment (negative time, or NaN) the fraction is 0; from `fill_time_s` on (at once if
/// the fill time is 0) it is 1.
pub fn inflation_fraction(time_since_deploy_s: f64, fill_time_s: f64) -> f64 {
    let t = time_since_deploy_s;
    if t.is_nan() || t < 0.0 {
        0.0
    } else if t >= fill_time_s {
        1.0
    } else {
        let tau = t / fill_time_s;
        tau * tau * (3.0 - 2.0 * tau)
    }
}

/// Drag area C_D·A (m²) of `stage` `time_since_deploy_s` seconds after it deployed: the full
/// drag area times [`inflation_fraction`] (smooth cubic growth over `fill_time_s`). Zero before
/// deployment.
pub fn drag_area_m2(stage: &ParachuteStage, time_since_deploy_s: f64) -> f64 {
    stage.full_drag_area_m2() * inflation_fraction(time_since_deploy_s, stage.fill_time_s)
}

/// The parachute system: drogues, then mains.
///
/// [`Default`] is the paper's system (Eqs. 27–30, Orion's canopies), with finite fill times:
///
/// * drogues: 2 canopies, C_D = 0.52, total area 36.75 m² as printed in Eq. 28 (2 × 18.37 is
///   36.74 m²; the printed total is kept), deployed at Mach 1;
/// * mains: 3 canopies, C_D = 1.75, total area 3 × 466.93 = 1400.79 m² (Eq. 30), deployed at
///   Mach 0.5;
/// * the drogues are released when the mains deploy, as on Orion.
///
/// Fill times (the paper switches instantaneously; [`Parachutes::instantaneous`] restores that):
///
/// * **drogues 1 s.** Knacke's filling-time relation t_f = n·D₀/V, with a fill constant n of
///   order 10–14 for ribbon canopies, Orion's ≈ 7 m drogue diameter and V ≈ 300 m/s at Mach 1,
///   gives ≈ 0.3 s for the canopy itself. Orion's drogues also open reefed, which stretches the
///   growth of their drag; 1 s stands in for that without modelling the reefing stage, and is
///   long enough for an integrator step to resolve. The drogue's drag area (19 m²) is smaller
///   than the capsule's own, so the choice hardly changes the peak deceleration.
/// * **mains 10 s.** Unreefed, the same relation (n of order 7 for ringsails, D₀ ≈ 35 m,
///   V ≈ 160 m/s at Mach 0.5) gives ≈ 1.5 s. Orion's mains open in two reefed stages over more
///   than ten seconds precisely to limit the opening load, and the paper deploys them at the
///   high speed of Mach 0.5: switching the 2450 m² drag area on at once decelerates the vehicle
///   at the order of 200 g, a 1.5 s fill still at about 20 g, while a 10 s fill with the growth
///   law of [`inflation_fraction`] gives about 6–7 g (rough checks at 7 km, 156 m/s, 9230 kg).
///   10 s is a single smooth stand-in for the reefed sequence.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Parachutes {
    /// Drogue stage.
    pub drogue: ParachuteStage,
    /// Main stage.
    pub main: ParachuteStage,
    /// Cut the drogues away when the mains deploy.
    pub release_drogues_at_main: bool,
}

impl Default for Parachutes {
    fn default() -> Self {
        Self {
            drogue: ParachuteStage {
                count: 2,
                c_d: 0.52,      // Eq. 27
                area_m2: 36.75, // Eq. 28, printed total (2 × 18.37 = 36.74)
                deploy_mach: 1.0,
                fill_time_s: 1.0,
            },
            main: ParachuteStage {
                count: 3,
                c_d: 1.75,        // Eq. 29
                area_m2: 1400.79, // Eq. 30, 3 × 466.93
                deploy_mach: 0.5,
                fill_time_s: 10.0,
            },
            release_drogues_at_main: true,
        }
    }
}

impl Parachutes {
    /// The paper's system exactly: [`Parachutes::default`] with both fill times 0 (β switches
    /// instantaneously at deployment).
    pub fn instantaneous() -> Self {
        let mut p = Self::default();
        p.drogue.fill_time_s = 0.0;
        p.main.fill_time_s = 0.0;
        p
    }

    /// Total parachute drag area C_D·A (m²), given the time since each stage deployed
    /// (`None` = not deployed yet). The drogues count for nothing once the mains have deployed
    /// if `release_drogues_at_main` is set.
    pub fn total_drag_area_m2(
        &self,
        time_since_drogue_s: Option<f64>,
        time_since_main_s: Option<f64>,
    ) -> f64 {
        let main_deployed = time_since_main_s.is_some_and(|t| t >= 0.0);
        let drogue = match time_since_drogue_s {
            Some(t) if !(main_deployed && self.release_drogues_at_main) => {
                drag_area_m2(&self.drogue, t)
            }
            _ => 0.0,
        };
        let main = time_since_main_s.map_or(0.0, |t| drag_area_m2(&self.main, t));
        drogue + main
    }
}

// ---------------------------------------------------------------------------------------------
// Vehicles
// ---------------------------------------------------------------------------------------------

/// An entry vehicle: shape, mass and parachutes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Vehicle {
    /// Name (a built-in name or the user's).
    pub name: String,
    /// Forebody shape.
    pub shape: Shape,
    /// Entry mass (kg).
    pub mass_kg: f64,
    /// Stagnation pressure coefficient C_p,max of the Newtonian shapes (unused by custom shapes).
    pub cp_max: f64,
    /// Parachute system.
    pub parachutes: Parachutes,
}

impl Vehicle {
    /// Reference area A_ref (m²).
    pub fn reference_area_m2(&self) -> f64 {
        self.shape.reference_area_m2()
    }

    /// Nose radius r_n (m) for stagnation-point heating.
    pub fn nose_radius_m(&self) -> f64 {
        self.shape.nose_radius_m()
    }

    /// Hypersonic lift and drag coefficients at the angle of attack `alpha_rad`.
    pub fn coefficients(&self, alpha_rad: f64) -> AeroCoefficients {
        self.shape.coefficients(alpha_rad, self.cp_max)
    }

    /// Ballistic coefficient β = m / (C_D A_ref) (kg/m²) at the angle of attack `alpha_rad`.
    pub fn ballistic_coefficient(&self, alpha_rad: f64) -> f64 {
        self.mass_kg / (self.coefficients(alpha_rad).c_d * self.reference_area_m2())
    }
}

/// The paper's vehicles by name (see [`BUILTIN_NAMES`]), all with the crew module's wet mass of
/// Eq. 19 (≈ 9229.57 kg), C_p,max = 2 and the default parachutes:
///
/// * `sphere-cone-45`: δ_c = 45°, r_b = 2.22 m, r_n = 1.11 m (Table 1);
/// * `sphere-cone-60`: δ_c = 60°, r_b = 2.31 m, r_n = 1.40 m (Table 1);
/// * `truncated-sphere`: μ_b = 24.55° (Table 1), Orion's shape scaled to the volume of Eq. 16:
///   diameter 5.03 m · (26.415 / 30.89)^(1/3) ≈ 4.7743 m, r_b ≈ 2.3872 m,
///   r_n = r_b / sin μ_b ≈ 5.7455 m, A_ref ≈ 17.903 m².
pub fn builtin(name: &str) -> Option<Vehicle> {
    let shape = match name {
        "sphere-cone-45" => Shape::SphereCone {
            half_angle_rad: 45.0_f64.to_radians(),
            nose_radius_m: 1.11,
            base_radius_m: 2.22,
        },
        "sphere-cone-60" => Shape::SphereCone {
            half_angle_rad: 60.0_f64.to_radians(),
            nose_radius_m: 1.40,
            base_radius_m: 2.31,
        },
        "truncated-sphere" => Shape::TruncatedSphere {
            base_latitude_rad: TRUNCATED_SPHERE_BASE_LATITUDE_DEG.to_radians(),
            base_radius_m: truncated_sphere_base_radius_m(),
        },
        _ => return None,
    };
    Some(Vehicle {
        name: name.to_string(),
        shape,
        mass_kg: mass::crew_module_wet_mass_kg(),
        cp_max: DEFAULT_CP_MAX,
        parachutes: Parachutes::default(),
    })
}

// ---------------------------------------------------------------------------------------------
// User-defined vehicles
// ---------------------------------------------------------------------------------------------

/// A user-defined vehicle as written in a configuration file, e.g.
///
/// ```toml
/// name = "blunt-cone"
/// shape = "sphere-cone"
/// half_angle_deg = 55.0
/// nose_radius_m = 1.2
/// base_radius_m = 2.3
/// mass_kg = 9000.0          # optional, default: crew module wet mass (Eq. 19)
/// cp_max = 1.84             # optional, default 2
///
/// [parachutes.main]         # optional overrides of the default parachutes
/// fill_time_s = 0.0
/// ```
///
/// Fields by shape (`shape = ...`):
///
/// * `"sphere-cone"`: `half_angle_deg` (0 < δ_c < 90), `nose_radius_m`, `base_radius_m`
///   (0 < r_n ≤ r_b), optional `cp_max`;
/// * `"truncated-sphere"`: `base_latitude_deg` (0 < μ_b ≤ 90), `base_radius_m`, optional
///   `cp_max`; the nose radius is derived, r_b / sin μ_b;
/// * `"custom"`: `c_d` (> 0), `c_l` (optional, default 0), `area_m2`, `nose_radius_m`.
///
/// Instead of a shape, `base = "<built-in name>"` starts from a built-in vehicle (see
/// [`BUILTIN_NAMES`]) and overrides what is given (e.g. only `mass_kg`); `name` then defaults to
/// the built-in's name. Unknown keys are rejected when deserializing; [`VehicleDef::to_vehicle`]
/// checks the rest.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleDef {
    /// Vehicle name; required unless `base` is given.
    pub name: Option<String>,
    /// Built-in vehicle to start from.
    pub base: Option<String>,
    /// Shape kind; required unless `base` is given (then it must match the base's shape).
    pub shape: Option<ShapeKind>,
    /// Sphere cone: half angle δ_c (degrees).
    pub half_angle_deg: Option<f64>,
    /// Truncated sphere: base latitude μ_b (degrees).
    pub base_latitude_deg: Option<f64>,
    /// Sphere cone and custom: nose radius (m).
    pub nose_radius_m: Option<f64>,
    /// Sphere cone and truncated sphere: base radius (m).
    pub base_radius_m: Option<f64>,
    /// Custom: drag coefficient.
    pub c_d: Option<f64>,
    /// Custom: lift coefficient (default 0).
    pub c_l: Option<f64>,
    /// Custom: reference area (m²).
    pub area_m2: Option<f64>,
    /// Entry mass (kg); default the crew module wet mass of Eq. 19.
    pub mass_kg: Option<f64>,
    /// Stagnation pressure coefficient of the Newtonian shapes, 0 < C_p,max ≤ 2 (default 2).
    pub cp_max: Option<f64>,
    /// Overrides of the default parachutes.
    pub parachutes: Option<ParachutesDef>,
}

/// Overrides of the parachute system (`[parachutes]`); anything left out keeps the default
/// (or the base vehicle's) value.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParachutesDef {
    /// `[parachutes.drogue]`
    pub drogue: Option<ParachuteStageDef>,
    /// `[parachutes.main]`
    pub main: Option<ParachuteStageDef>,
    /// Cut the drogues away when the mains deploy.
    pub release_drogues_at_main: Option<bool>,
}

/// Overrides of one parachute stage.
///
/// The area can be given as the stage total (`area_m2`) or per canopy (`area_each_m2`, multiplied
/// by `count`), not both. Changing only `count` keeps the area of each canopy, so the total scales
/// with the count.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParachuteStageDef {
    /// Number of canopies (≥ 1).
    pub count: Option<u32>,
    /// Drag coefficient (> 0).
    pub c_d: Option<f64>,
    /// Total area of all canopies (m², > 0).
    pub area_m2: Option<f64>,
    /// Area of one canopy (m², > 0).
    pub area_each_m2: Option<f64>,
    /// Deployment Mach number (> 0).
    pub deploy_mach: Option<f64>,
    /// Fill time (s, ≥ 0; 0 = instantaneous).
    pub fill_time_s: Option<f64>,
}

/// Why a [`VehicleDef`] does not describe a valid vehicle. Every message names the offending
/// field and what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub enum VehicleError {
    /// `base` is not a built-in vehicle.
    UnknownBase {
        /// The name given.
        name: String,
    },
    /// Neither `shape` nor `base` is given.
    MissingShape,
    /// `shape` differs from the shape of the `base` vehicle.
    ShapeMismatch {
        /// The shape given.
        shape: ShapeKind,
        /// The base vehicle.
        base: String,
        /// The base vehicle's shape.
        base_shape: ShapeKind,
    },
    /// No `name` and no `base` to take it from.
    MissingName,
    /// `name` is empty or blank.
    EmptyName,
    /// A field that the shape needs is missing.
    MissingField {
        /// Field name.
        field: &'static str,
        /// The vehicle's shape.
        shape: ShapeKind,
    },
    /// A field was given that the shape does not use.
    NotApplicable {
        /// Field name.
        field: &'static str,
        /// The vehicle's shape.
        shape: ShapeKind,
        /// Why it does not apply.
        reason: &'static str,
    },
    /// A value outside its allowed range.
    InvalidValue {
        /// Field name (dotted for nested tables, e.g. `parachutes.main.c_d`).
        field: String,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: String,
    },
    /// Two fields that exclude each other were both given.
    Conflict {
        /// One field.
        field: String,
        /// The other.
        other: String,
    },
}

impl VehicleError {
    /// The field the error is about, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            VehicleError::UnknownBase { .. } => Some("base"),
            VehicleError::MissingShape | VehicleError::ShapeMismatch { .. } => Some("shape"),
            VehicleError::MissingName | VehicleError::EmptyName => Some("name"),
            VehicleError::MissingField { field, .. }
            | VehicleError::NotApplicable { field, .. } => Some(field),
            VehicleError::InvalidValue { field, .. } | VehicleError::Conflict { field, .. } => {
                Some(field)
            }
        }
    }
}

fn quoted_builtin_names() -> String {
    BUILTIN_NAMES
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

impl fmt::Display for VehicleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VehicleError::UnknownBase { name } => write!(
                f,
                "vehicle `base` = \"{name}\" is not a built-in vehicle; allowed: {}",
                quoted_builtin_names()
            ),
            VehicleError::MissingShape => write!(
                f,
                "vehicle `shape` is missing; allowed: \"sphere-cone\", \"truncated-sphere\", \
                 \"custom\" (or give `base` = one of {})",
                quoted_builtin_names()
            ),
            VehicleError::ShapeMismatch {
                shape,
                base,
                base_shape,
            } => write!(
                f,
                "vehicle `shape` = \"{shape}\" contradicts `base` = \"{base}\", which is a \
                 \"{base_shape}\"; leave `shape` out or set it to \"{base_shape}\""
            ),
            VehicleError::MissingName => write!(
                f,
                "vehicle `name` is missing; it is required unless `base` names a built-in vehicle"
            ),
            VehicleError::EmptyName => write!(f, "vehicle `name` is empty; give a non-blank name"),
            VehicleError::MissingField { field, shape } => write!(
                f,
                "vehicle field `{field}` is required for shape = \"{shape}\""
            ),
            VehicleError::NotApplicable {
                field,
                shape,
                reason,
            } => write!(
                f,
                "vehicle field `{field}` does not apply to shape = \"{shape}\": {reason}"
            ),
            VehicleError::InvalidValue {
                field,
                value,
                allowed,
            } => {
                // Very large or small numbers as 1e300, not as 301 digits.
                let v = if *value != 0.0 && !(1e-4..1e9).contains(&value.abs()) {
                    format!("{value:e}")
                } else {
                    format!("{value}")
                };
                write!(
                    f,
                    "vehicle field `{field}` = {v} is not allowed; it must be {allowed}"
                )
            }
            VehicleError::Conflict { field, other } => write!(
                f,
                "vehicle fields `{field}` and `{other}` cannot both be given; give one of them"
            ),
        }
    }
}

impl std::error::Error for VehicleError {}

/// Shape parameters in the units of [`VehicleDef`], each present or not.
#[derive(Clone, Copy, Default)]
struct ShapeFields {
    half_angle_deg: Option<f64>,
    base_latitude_deg: Option<f64>,
    nose_radius_m: Option<f64>,
    base_radius_m: Option<f64>,
    c_d: Option<f64>,
    c_l: Option<f64>,
    area_m2: Option<f64>,
}

impl ShapeFields {
    fn of_shape(shape: &Shape) -> Self {
        match *shape {
            Shape::SphereCone {
                half_angle_rad,
                nose_radius_m,
                base_radius_m,
            } => Self {
                half_angle_deg: Some(half_angle_rad.to_degrees()),
                nose_radius_m: Some(nose_radius_m),
                base_radius_m: Some(base_radius_m),
                ..Self::default()
            },
            Shape::TruncatedSphere {
                base_latitude_rad,
                base_radius_m,
            } => Self {
                base_latitude_deg: Some(base_latitude_rad.to_degrees()),
                base_radius_m: Some(base_radius_m),
                ..Self::default()
            },
            Shape::Custom {
                c_d,
                c_l,
                area_m2,
                nose_radius_m,
            } => Self {
                c_d: Some(c_d),
                c_l: Some(c_l),
                area_m2: Some(area_m2),
                nose_radius_m: Some(nose_radius_m),
                ..Self::default()
            },
        }
    }

    /// `self` where given, `base` elsewhere.
    fn or(self, base: Self) -> Self {
        Self {
            half_angle_deg: self.half_angle_deg.or(base.half_angle_deg),
            base_latitude_deg: self.base_latitude_deg.or(base.base_latitude_deg),
            nose_radius_m: self.nose_radius_m.or(base.nose_radius_m),
            base_radius_m: self.base_radius_m.or(base.base_radius_m),
            c_d: self.c_d.or(base.c_d),
            c_l: self.c_l.or(base.c_l),
            area_m2: self.area_m2.or(base.area_m2),
        }
    }
}

/// Why `field` does not apply to `shape`, or `None` if it does.
fn not_applicable_reason(field: &str, shape: ShapeKind) -> Option<&'static str> {
    use ShapeKind::*;
    match (field, shape) {
        ("half_angle_deg", TruncatedSphere | Custom) => Some("it is a sphere-cone parameter"),
        ("base_latitude_deg", SphereCone | Custom) => Some("it is a truncated-sphere parameter"),
        ("nose_radius_m", TruncatedSphere) => {
            Some("the nose radius is derived as base_radius_m / sin(base_latitude_deg)")
        }
        ("base_radius_m", Custom) => Some("a custom vehicle gives its reference area as area_m2"),
        ("c_d" | "c_l" | "area_m2", SphereCone | TruncatedSphere) => Some(
            "only shape = \"custom\" takes fixed coefficients; this shape's come from Newtonian \
             flow and its reference area from base_radius_m",
        ),
        ("cp_max", Custom) => Some("a custom vehicle's coefficients are fixed"),
        _ => None,
    }
}

fn invalid(field: &str, value: f64, allowed: impl Into<String>) -> VehicleError {
    VehicleError::InvalidValue {
        field: field.to_string(),
        value,
        allowed: allowed.into(),
    }
}

fn require(value: Option<f64>, field: &'static str, shape: ShapeKind) -> Result<f64, VehicleError> {
    value.ok_or(VehicleError::MissingField { field, shape })
}

// Upper bounds of a vehicle's numbers: far beyond any entry vehicle, tight enough that forces,
// heat rates and ballistic coefficients stay finite whatever the rest of the case.
/// Longest length (nose or base radius), m: the largest entry vehicles are ~10 m across.
pub const MAX_LENGTH_M: f64 = 100.0;
/// Largest area (reference or canopy), m²: Orion's three mains total 1,401 m².
pub const MAX_AREA_M2: f64 = 1e5;
/// Largest |aerodynamic coefficient|: Newtonian flow gives C_D ≤ 2 (a flat plate, C_p,max 2).
pub const MAX_COEFFICIENT: f64 = 10.0;
/// Highest parachute deploy Mach number.
pub const MAX_DEPLOY_MACH: f64 = 10.0;

/// `value` in (0, max].
fn check_positive(field: &str, value: f64, max: f64, unit: &str) -> Result<f64, VehicleError> {
    if value.is_finite() && value > 0.0 && value <= max {
        Ok(value)
    } else if value.is_finite() && value > max {
        Err(invalid(field, value, format!("at most {max}{unit}")))
    } else {
        Err(invalid(field, value, format!("a finite number > 0{unit}")))
    }
}

fn check_finite(field: &str, value: f64) -> Result<f64, VehicleError> {
    if value.is_finite() && value.abs() <= MAX_COEFFICIENT {
        Ok(value)
    } else if value.is_finite() {
        Err(invalid(
            field,
            value,
            format!("between -{MAX_COEFFICIENT} and {MAX_COEFFICIENT}"),
        ))
    } else {
        Err(invalid(field, value, "a finite number"))
    }
}

impl VehicleDef {
    /// Validates the definition and builds the vehicle.
    pub fn to_vehicle(&self) -> Result<Vehicle, VehicleError> {
        let base = match &self.base {
            Some(b) => {
                Some(builtin(b).ok_or_else(|| VehicleError::UnknownBase { name: b.clone() })?)
            }
            None => None,
        };

        let kind = match (self.shape, &base) {
            (Some(shape), Some(b)) if shape != b.shape.kind() => {
                return Err(VehicleError::ShapeMismatch {
                    shape,
                    base: b.name.clone(),
                    base_shape: b.shape.kind(),
                })
            }
            (Some(shape), _) => shape,
            (None, Some(b)) => b.shape.kind(),
            (None, None) => return Err(VehicleError::MissingShape),
        };

        let name = match (&self.name, &base) {
            (Some(n), _) if n.trim().is_empty() => return Err(VehicleError::EmptyName),
            (Some(n), _) => n.clone(),
            (None, Some(b)) => b.name.clone(),
            (None, None) => return Err(VehicleError::MissingName),
        };

        let user = ShapeFields {
            half_angle_deg: self.half_angle_deg,
            base_latitude_deg: self.base_latitude_deg,
            nose_radius_m: self.nose_radius_m,
            base_radius_m: self.base_radius_m,
            c_d: self.c_d,
            c_l: self.c_l,
            area_m2: self.area_m2,
        };
        let given: [(&'static str, bool); 8] = [
            ("half_angle_deg", user.half_angle_deg.is_some()),
            ("base_latitude_deg", user.base_latitude_deg.is_some()),
            ("nose_radius_m", user.nose_radius_m.is_some()),
            ("base_radius_m", user.base_radius_m.is_some()),
            ("c_d", user.c_d.is_some()),
            ("c_l", user.c_l.is_some()),
            ("area_m2", user.area_m2.is_some()),
            ("cp_max", self.cp_max.is_some()),
        ];
        for (field, is_given) in given {
            if let (true, Some(reason)) = (is_given, not_applicable_reason(field, kind)) {
                return Err(VehicleError::NotApplicable {
                    field,
                    shape: kind,
                    reason,
                });
            }
        }

        let fields = user.or(base
            .as_ref()
            .map(|b| ShapeFields::of_shape(&b.shape))
            .unwrap_or_default());

        let shape = match kind {
            ShapeKind::SphereCone => {
                let half = require(fields.half_angle_deg, "half_angle_deg", kind)?;
                if !(half.is_finite() && half > 0.0 && half < 90.0) {
                    return Err(invalid(
                        "half_angle_deg",
                        half,
                        "between 0 and 90 degrees, both excluded",
                    ));
                }
                let r_n = check_positive(
                    "nose_radius_m",
                    require(fields.nose_radius_m, "nose_radius_m", kind)?,
                    MAX_LENGTH_M,
                    " m",
                )?;
                let r_b = check_positive(
                    "base_radius_m",
                    require(fields.base_radius_m, "base_radius_m", kind)?,
                    MAX_LENGTH_M,
                    " m",
                )?;
                if r_n > r_b {
                    return Err(invalid(
                        "nose_radius_m",
                        r_n,
                        format!("at most base_radius_m = {r_b} m for a sphere cone"),
                    ));
                }
                Shape::SphereCone {
                    half_angle_rad: half.to_radians(),
                    nose_radius_m: r_n,
                    base_radius_m: r_b,
                }
            }
            ShapeKind::TruncatedSphere => {
                let lat = require(fields.base_latitude_deg, "base_latitude_deg", kind)?;
                if !(lat.is_finite() && lat > 0.0 && lat <= 90.0) {
                    return Err(invalid(
                        "base_latitude_deg",
                        lat,
                        "greater than 0 and at most 90 degrees",
                    ));
                }
                let r_b = check_positive(
                    "base_radius_m",
                    require(fields.base_radius_m, "base_radius_m", kind)?,
                    MAX_LENGTH_M,
                    " m",
                )?;
                Shape::TruncatedSphere {
                    base_latitude_rad: lat.to_radians(),
                    base_radius_m: r_b,
                }
            }
            ShapeKind::Custom => {
                let c_d = check_positive(
                    "c_d",
                    require(fields.c_d, "c_d", kind)?,
                    MAX_COEFFICIENT,
                    "",
                )?;
                let c_l = check_finite("c_l", fields.c_l.unwrap_or(0.0))?;
                let area_m2 = check_positive(
                    "area_m2",
                    require(fields.area_m2, "area_m2", kind)?,
                    MAX_AREA_M2,
                    " m²",
                )?;
                let nose_radius_m = check_positive(
                    "nose_radius_m",
                    require(fields.nose_radius_m, "nose_radius_m", kind)?,
                    MAX_LENGTH_M,
                    " m",
                )?;
                Shape::Custom {
                    c_d,
                    c_l,
                    area_m2,
                    nose_radius_m,
                }
            }
        };

        let mass_kg = match (self.mass_kg, &base) {
            (Some(m), _) => check_positive("mass_kg", m, f64::MAX, " kg")?,
            (None, Some(b)) => b.mass_kg,
            (None, None) => mass::crew_module_wet_mass_kg(),
        };

        let cp_max = match (self.cp_max, &base) {
            (Some(cp), _) => {
                if !(cp.is_finite() && cp > 0.0 && cp <= 2.0) {
                    return Err(invalid(
                        "cp_max",
                        cp,
                        "greater than 0 and at most 2 (2 = classical Newtonian flow)",
                    ));
                }
                cp
            }
            (None, Some(b)) => b.cp_max,
            (None, None) => DEFAULT_CP_MAX,
        };

        let mut parachutes = base
            .as_ref()
            .map_or_else(Parachutes::default, |b| b.parachutes);
        if let Some(p) = &self.parachutes {
            p.apply(&mut parachutes)?;
        }

        Ok(Vehicle {
            name,
            shape,
            mass_kg,
            cp_max,
            parachutes,
        })
    }
}

impl ParachutesDef {
    fn apply(&self, parachutes: &mut Parachutes) -> Result<(), VehicleError> {
        if let Some(d) = &self.drogue {
            d.apply(&mut parachutes.drogue, "drogue")?;
        }
        if let Some(m) = &self.main {
            m.apply(&mut parachutes.main, "main")?;
        }
        if let Some(r) = self.release_drogues_at_main {
            parachutes.release_drogues_at_main = r;
        }
        Ok(())
    }
}

impl ParachuteStageDef {
    fn apply(&self, stage: &mut ParachuteStage, which: &str) -> Result<(), VehicleError> {
        let field = |name: &str| format!("parachutes.{which}.{name}");

        let old_count = stage.count;
        let count = match self.count {
            Some(0) => return Err(invalid(&field("count"), 0.0, "at least 1")),
            Some(c) => c,
            None => old_count,
        };
        let area_m2 = match (self.area_m2, self.area_each_m2) {
            (Some(_), Some(_)) => {
                return Err(VehicleError::Conflict {
                    field: field("area_m2"),
                    other: field("area_each_m2"),
                })
            }
            (Some(total), None) => check_positive(&field("area_m2"), total, MAX_AREA_M2, " m²")?,
            (None, Some(each)) => {
                let total = check_positive(&field("area_each_m2"), each, MAX_AREA_M2, " m²")?
                    * f64::from(count);
                check_positive(&field("area_each_m2"), total, MAX_AREA_M2, " m² in all")?
            }
            (None, None) if count == old_count => stage.area_m2,
            // Same canopies, a different number of them.
            (None, None) => stage.area_m2 / f64::from(old_count.max(1)) * f64::from(count),
        };
        let c_d = match self.c_d {
            Some(c) => check_positive(&field("c_d"), c, MAX_COEFFICIENT, "")?,
            None => stage.c_d,
        };
        let deploy_mach = match self.deploy_mach {
            Some(m) => check_positive(&field("deploy_mach"), m, MAX_DEPLOY_MACH, "")?,
            None => stage.deploy_mach,
        };
        let fill_time_s = match self.fill_time_s {
            Some(t) if t.is_finite() && t >= 0.0 => t,
            Some(t) => {
                return Err(invalid(
                    &field("fill_time_s"),
                    t,
                    "a finite number ≥ 0 s (0 = instantaneous)",
                ))
            }
            None => stage.fill_time_s,
        };

        *stage = ParachuteStage {
            count,
            c_d,
            area_m2,
            deploy_mach,
            fill_time_s,
        };
        Ok(())
    }
}
