//! Entry vehicles: shapes and their Newtonian coefficients, the paper's three built-in vehicles
//! (Section V, Table 1) and parachute data (Eqs. 27–30). SI units, angles in radians; a
//! vehicle as a user writes it (degrees, optional fields) is the spec's
//! `campaign::spec::VehicleDef`.

use std::f64::consts::PI;

use serde::Serialize;

use crate::physics::aero::{self, AeroCoefficients};
use crate::physics::mass;

/// Classical Newtonian stagnation pressure coefficient, the default C_p,max.
pub(crate) const DEFAULT_CP_MAX: f64 = 2.0;

/// Total volume of the Orion Crew Module from the paper's solid model (m³, Section V.A).
pub(crate) const ORION_VOLUME_M3: f64 = 30.89;
/// Orion's published habitable volume, 316 ft³ (m³, Section V.A).
pub(crate) const ORION_HABITABLE_VOLUME_M3: f64 = 8.95;
/// Orion's maximum diameter (m, Fig. 3), the length scaled to size the truncated sphere.
pub(crate) const ORION_DIAMETER_M: f64 = 5.03;
/// Base latitude μ_b of the truncated sphere (degrees, Table 1).
pub(crate) const TRUNCATED_SPHERE_BASE_LATITUDE_DEG: f64 = 24.55;

/// Names accepted by [`builtin`], in the paper's order from least to most blunt.
pub const BUILTIN_NAMES: [&str; 3] = ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"];

/// Eq. 16: volume of the two-person vehicle, V_Orion − V_hab / 2 = 26.415 m³ (printed rounded
/// as 26.42 m³; the unrounded value is used).
pub(crate) fn final_volume_m3() -> f64 {
    ORION_VOLUME_M3 - 0.5 * ORION_HABITABLE_VOLUME_M3
}

/// Linear scale factor from Orion to the two-person truncated sphere,
/// (V_final / V_Orion)^(1/3) ≈ 0.94917 (the same shape at a smaller volume).
pub(crate) fn truncated_sphere_scale() -> f64 {
    (final_volume_m3() / ORION_VOLUME_M3).cbrt()
}

/// Base radius of the built-in truncated sphere, 5.03 m · (V_final / V_Orion)^(1/3) / 2 ≈ 2.3872 m.
pub(crate) fn truncated_sphere_base_radius_m() -> f64 {
    0.5 * ORION_DIAMETER_M * truncated_sphere_scale()
}

// ---------------------------------------------------------------------------------------------
// Shapes
// ---------------------------------------------------------------------------------------------

named_enum! {
    /// The kind of a [`Shape`], as spelled in a vehicle definition (`shape = "sphere-cone"`).
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub enum ShapeKind {
        SphereCone = "sphere-cone",
        TruncatedSphere = "truncated-sphere",
        Custom = "custom",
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
    /// The deploy envelope the canopy is qualified for: highest Mach number and dynamic
    /// pressure (Pa) at deployment (None: not stated). Left out of the spec hash when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_deploy_mach: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_deploy_q_pa: Option<f64>,
}

impl ParachuteStage {
    /// Drag area C_D·A of the fully open stage (m²).
    pub fn full_drag_area_m2(&self) -> f64 {
        self.c_d * self.area_m2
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
                max_deploy_mach: None,
                max_deploy_q_pa: None,
            },
            main: ParachuteStage {
                count: 3,
                c_d: 1.75,        // Eq. 29
                area_m2: 1400.79, // Eq. 30, 3 × 466.93
                deploy_mach: 0.5,
                fill_time_s: 10.0,
                max_deploy_mach: None,
                max_deploy_q_pa: None,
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
