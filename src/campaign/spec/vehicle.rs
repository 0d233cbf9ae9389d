//! User-defined vehicles as a spec writes them (`[[vehicle]]`): serde types in the user's
//! units (degrees) and their validation into a [`Vehicle`] of the physics layer.

use std::fmt;

use serde::Deserialize;

use super::document::table;
use super::limits::{MAX_AREA_M2, MAX_COEFFICIENT, MAX_DEPLOY_MACH, MAX_DEPLOY_Q_PA, MAX_LENGTH_M};
use crate::physics::mass;
use crate::physics::vehicle::{
    builtin, ParachuteStage, Parachutes, Shape, ShapeKind, Vehicle, BUILTIN_NAMES, DEFAULT_CP_MAX,
};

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
    #[serde(default, deserialize_with = "table")]
    pub parachutes: Option<ParachutesDef>,
}

/// Overrides of the parachute system (`[parachutes]`); anything left out keeps the default
/// (or the base vehicle's) value.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParachutesDef {
    /// `[parachutes.drogue]`
    #[serde(default, deserialize_with = "table")]
    pub drogue: Option<ParachuteStageDef>,
    /// `[parachutes.main]`
    #[serde(default, deserialize_with = "table")]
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
    /// The deploy envelope: highest Mach number and dynamic pressure (Pa) at deployment; a row
    /// says whether its drogue deploy was inside it (`drogue_in_envelope`).
    pub max_deploy_mach: Option<f64>,
    pub max_deploy_q_pa: Option<f64>,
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

        let shape = shape_of(kind, &fields)?;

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

/// The shape of `kind` from its fields (the user's over the base's), each checked.
fn shape_of(kind: ShapeKind, fields: &ShapeFields) -> Result<Shape, VehicleError> {
    // A length the shape needs: given (or the base's), positive, at most MAX_LENGTH_M.
    let length = |v: Option<f64>, field: &'static str| {
        check_positive(field, require(v, field, kind)?, MAX_LENGTH_M, " m")
    };
    Ok(match kind {
        ShapeKind::SphereCone => {
            let half = require(fields.half_angle_deg, "half_angle_deg", kind)?;
            if !(half.is_finite() && half > 0.0 && half < 90.0) {
                return Err(invalid(
                    "half_angle_deg",
                    half,
                    "between 0 and 90 degrees, both excluded",
                ));
            }
            let r_n = length(fields.nose_radius_m, "nose_radius_m")?;
            let r_b = length(fields.base_radius_m, "base_radius_m")?;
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
            let r_b = length(fields.base_radius_m, "base_radius_m")?;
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
            let nose_radius_m = length(fields.nose_radius_m, "nose_radius_m")?;
            Shape::Custom {
                c_d,
                c_l,
                area_m2,
                nose_radius_m,
            }
        }
    })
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

        let max_deploy_mach = match self.max_deploy_mach {
            Some(m) => Some(check_positive(
                &field("max_deploy_mach"),
                m,
                MAX_DEPLOY_MACH,
                "",
            )?),
            None => stage.max_deploy_mach,
        };
        let max_deploy_q_pa = match self.max_deploy_q_pa {
            Some(q) => Some(check_positive(
                &field("max_deploy_q_pa"),
                q,
                MAX_DEPLOY_Q_PA,
                " Pa",
            )?),
            None => stage.max_deploy_q_pa,
        };
        *stage = ParachuteStage {
            count,
            c_d,
            area_m2,
            deploy_mach,
            fill_time_s,
            max_deploy_mach,
            max_deploy_q_pa,
        };
        Ok(())
    }
}
