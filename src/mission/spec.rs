//! The mission spec: a TOML file (e.g. `campaigns/lunar-return.toml`), read through the spec
//! front-end that campaign specs use ([`Document`]: serde structs for shape and types, unknown
//! keys refused) and then checked value by value; every error is a [`SpecError`] naming the
//! line, the column and the dotted field. Every key, its default and meaning is in
//! `docs/lunar-return.md`; the defaults are the paper's mission.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::flight::{Engine, Pointing};
use crate::campaign::spec::raw::RawGuidance;
use crate::campaign::spec::{
    check_guidance, check_name, check_text, read_spec_file, table, CampaignWords, Document,
    GuidanceSpec, SpecError, Vocabulary,
};
use crate::dynamics::cislunar::Body;
use crate::physics::ephemeris::interp::Interpolation;
use crate::physics::gravity::{ThirdBody, EARTH_J2, MOON_MU_M3_S2};
use crate::physics::mass::{crew_module_wet_mass_kg, MassInputs};
use crate::physics::time::{EarthOrientation, Epoch};
use crate::physics::vehicle::BUILTIN_NAMES;

/// A number, or a word naming how the number is found.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum NumberOr {
    Number(f64),
    Word(String),
}

impl<'de> Deserialize<'de> for NumberOr {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // Not `#[serde(untagged)]`, whose error names no type ("did not match any variant").
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = NumberOr;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number or a word")
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<NumberOr, E> {
                Ok(NumberOr::Number(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<NumberOr, E> {
                Ok(NumberOr::Number(v as f64))
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<NumberOr, E> {
                Ok(NumberOr::Number(v))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<NumberOr, E> {
                Ok(NumberOr::Word(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    name: Option<String>,
    description: Option<String>,
    epoch: Option<String>,
    #[serde(default, deserialize_with = "table")]
    ephemeris: Option<RawEphemeris>,
    #[serde(default, deserialize_with = "table")]
    gravity: Option<RawGravity>,
    #[serde(default, deserialize_with = "table")]
    lunar_orbit: Option<RawLunarOrbit>,
    #[serde(default, deserialize_with = "table")]
    vehicle: Option<RawVehicle>,
    #[serde(default, deserialize_with = "table")]
    engines: Option<RawEngines>,
    #[serde(default, deserialize_with = "table")]
    escape: Option<RawEscape>,
    #[serde(default, deserialize_with = "table")]
    correction: Option<RawCorrection>,
    #[serde(default, deserialize_with = "table")]
    sweep: Option<RawSweep>,
    #[serde(default, deserialize_with = "table")]
    entry: Option<RawEntry>,
    #[serde(default, deserialize_with = "table")]
    integrator: Option<RawIntegrator>,
    #[serde(default, deserialize_with = "table")]
    output: Option<RawOutput>,
    /// The campaign spec's `[guidance]` section, checked by [`check_guidance`].
    #[serde(default, deserialize_with = "table")]
    guidance: Option<RawGuidance>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEphemeris {
    source: Option<String>,
    file: Option<String>,
    interpolation: Option<String>,
    table_step_h: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGravity {
    third_body: Option<String>,
    earth_j2: Option<f64>,
    moon_mu_m3_s2: Option<f64>,
    earth_orientation: Option<String>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLunarOrbit {
    altitude_km: Option<f64>,
    revolutions_before_burn: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVehicle {
    mass_kg: Option<f64>,
    entry_mass_kg: Option<f64>,
    entry_vehicle: Option<String>,
    alpha_deg: Option<f64>,
    bank_deg: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEngine {
    thrust_n: Option<f64>,
    isp_s: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEngines {
    #[serde(default, deserialize_with = "table")]
    oms: Option<RawEngine>,
    #[serde(default, deserialize_with = "table")]
    auxiliary: Option<RawEngine>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEscape {
    dv_m_s: Option<NumberOr>,
    phase_deg: Option<NumberOr>,
    engine: Option<String>,
    direction: Option<String>,
    relative_to: Option<String>,
    vector: Option<[f64; 3]>,
    target_perigee_altitude_km: Option<f64>,
    search_step_deg: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCorrection {
    start_altitude_km: Option<f64>,
    dv_m_s: Option<NumberOr>,
    target_gamma_deg: Option<f64>,
    engine: Option<String>,
    direction: Option<String>,
    relative_to: Option<String>,
    vector: Option<[f64; 3]>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    dv_min_m_s: Option<f64>,
    dv_max_m_s: Option<f64>,
    count: Option<u64>,
    fly_entry: Option<bool>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEntry {
    altitude_km: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawIntegrator {
    rtol: Option<f64>,
    max_step_s: Option<f64>,
    max_days: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    sample_interval_s: Option<f64>,
    entry_interval_s: Option<f64>,
}

/// Where the Moon comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum EphemerisSource {
    Analytic,
    Horizons(PathBuf),
}

impl std::fmt::Display for NumberOr {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NumberOr::Number(x) => write!(f, "{x}"),
            NumberOr::Word(w) => write!(f, "{w:?}"),
        }
    }
}

/// How the escape burn's ΔV is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EscapeDv {
    /// Eq. 2 (patched conics).
    PatchedConic,
    Fixed(f64),
}

/// How the escape burn's place in the lunar orbit is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EscapePhase {
    /// The argument of latitude whose vacuum perigee is nearest the target.
    Search,
    Fixed(f64),
}

/// How the correction burn's ΔV is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CorrectionDv {
    /// Root-finding on ΔV for the target γ at the entry interface.
    Target,
    Fixed(f64),
}

/// The validated mission spec (SI, radians).
#[derive(Clone, Debug, PartialEq)]
pub struct MissionSpec {
    pub path: PathBuf,
    pub text: String,
    pub name: String,
    pub description: String,
    pub epoch: Epoch,
    pub epoch_text: String,
    pub ephemeris: EphemerisSource,
    pub interpolation: Interpolation,
    pub table_step_s: f64,
    pub third_body: ThirdBody,
    pub earth_j2: f64,
    pub moon_mu: f64,
    pub earth_orientation: EarthOrientation,
    pub lunar_orbit_altitude_m: f64,
    pub revolutions_before_burn: f64,
    pub stack_mass_kg: f64,
    pub entry_mass_kg: f64,
    pub entry_vehicle: String,
    pub alpha_rad: f64,
    pub bank_rad: f64,
    pub oms: Engine,
    pub auxiliary: Engine,
    pub escape_dv: EscapeDv,
    pub escape_phase: EscapePhase,
    pub escape_engine: Engine,
    pub escape_pointing: Pointing,
    pub target_perigee_altitude_m: f64,
    pub search_step_rad: f64,
    pub correction_start_altitude_m: f64,
    pub correction_dv: CorrectionDv,
    pub target_gamma_rad: f64,
    pub correction_engine: Engine,
    pub correction_pointing: Pointing,
    pub sweep: Option<SweepSpec>,
    pub entry_altitude_m: f64,
    /// The entry's bank guidance (the campaign spec's `[guidance]` section).
    pub guidance: GuidanceSpec,
    pub rtol: f64,
    pub max_step_s: f64,
    pub max_time_s: f64,
    pub sample_interval_s: f64,
    pub entry_interval_s: f64,
}

/// The correction-burn sweep (Fig. 7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepSpec {
    pub dv_min_m_s: f64,
    pub dv_max_m_s: f64,
    pub count: usize,
    pub fly_entry: bool,
}

/// The words a mission spec's messages add: those of its `[guidance]` section, which is the
/// campaign spec's.
struct MissionWords;

impl Vocabulary for MissionWords {
    fn expected(&self, field: &str) -> Option<String> {
        let words = match field {
            "escape.dv_m_s" => "a number (m/s) or \"patched-conic\"",
            "escape.phase_deg" => "a number (degrees) or \"search\"",
            "correction.dv_m_s" => "a number (m/s) or \"target\"",
            f if f.starts_with("guidance.") => return CampaignWords.expected(f),
            _ => return None,
        };
        Some(words.to_string())
    }
}

/// OMS engine thrust, N (Section V.F).
pub(crate) const OMS_THRUST_N: f64 = 26_689.3;
/// OMS engine specific impulse, s: about 316 s published for the AJ10-190 (OMS-E).
pub(crate) const OMS_ISP_S: f64 = 316.0;
/// Auxiliary engine thrust, N (Section V.F).
pub(crate) const AUXILIARY_THRUST_N: f64 = 444.822;
/// Auxiliary engine specific impulse, s: about 309 s published for the R-4D-11 class.
pub(crate) const AUXILIARY_ISP_S: f64 = 309.0;

/// Most nodes of the Moon's table (`ephemeris.table_step_h` over the mission's span plus a day
/// each side): 1e6 nodes are 56 MB, a table step of 36 s over a year.
pub(crate) const MAX_EPHEMERIS_NODES: f64 = 1e6;
/// Longest mission (`integrator.max_days`): a lunar return takes 3 to 6 days.
pub(crate) const MAX_MISSION_DAYS: f64 = 365.0;
/// Most phases the escape search flies (360° / `escape.search_step_deg`); each is a full
/// flight to perigee, and the scan only brackets the root that is then refined.
pub(crate) const MAX_ESCAPE_SEARCH_POINTS: f64 = 3600.0;
/// Most samples of one cislunar flight's time history (`integrator.max_days` /
/// `output.sample_interval_s`).
pub(crate) const MAX_FLIGHT_SAMPLES: f64 = 1e6;
/// The step budget of one cislunar flight (`mission::environment` sets the integrator's
/// `max_steps` to it): `integrator.max_step_s` must let `max_days` fit in it.
pub(crate) const MAX_FLIGHT_STEPS: f64 = 2e6;
/// Largest `ephemeris.table_step_h`: the Moon moves 13° a day, too far for the cubic
/// interpolation between nodes to follow.
pub(crate) const MAX_TABLE_STEP_H: f64 = 24.0;

/// Reads ([`read_spec_file`]: a regular UTF-8 file of at most 1 MiB) and checks a mission
/// spec.
pub fn load_mission_spec(path: &Path) -> Result<MissionSpec, SpecError> {
    let text = read_spec_file(path)?;
    parse_mission_spec(&text, path)
}

/// Checks the text of a mission spec; relative file names in it are relative to `path`'s
/// directory.
/// The field checks every section of a mission spec shares: a message at the field's key (or
/// the nearest table the spec writes), numbers and words with their defaults.
struct Fields<'d, 't> {
    doc: &'d Document<'t>,
}

type Res<T> = Result<T, SpecError>;

impl Fields<'_, '_> {
    /// At the field's key, or the nearest table around it that the spec writes; a value whose
    /// section is not written at all (left to its default) has no position.
    fn err(&self, field: &str, message: String) -> SpecError {
        let mut e = self.doc.at_key(field, message);
        if !self.doc.has(field.split('.').next().unwrap_or(field)) {
            (e.line, e.column) = (None, None);
        }
        e
    }

    fn positive(&self, field: &str, v: Option<f64>, default: f64) -> Res<f64> {
        let x = v.unwrap_or(default);
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(field, format!("{x} must be a positive number")))
        }
    }

    fn finite(&self, field: &str, v: Option<f64>, default: f64) -> Res<f64> {
        let x = v.unwrap_or(default);
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(field, format!("{x} must be a finite number")))
        }
    }

    /// A value left out takes its default, which is allowed.
    fn word(
        &self,
        field: &str,
        v: &Option<String>,
        allowed: &[&str],
        default: &str,
    ) -> Res<String> {
        self.doc
            .choice(field, v.as_deref().unwrap_or(default), allowed)
            .map(str::to_string)
    }

    /// A burn's pointing: along (or against) a body-relative velocity, or a fixed direction.
    fn pointing(
        &self,
        section: &str,
        direction: &Option<String>,
        relative_to: &Option<String>,
        vector: &Option<[f64; 3]>,
        default_body: &str,
    ) -> Res<Pointing> {
        let r = self;
        let d = r.word(
            &format!("{section}.direction"),
            direction,
            &["velocity", "anti-velocity", "inertial"],
            "velocity",
        )?;
        let body = r
            .word(
                &format!("{section}.relative_to"),
                relative_to,
                &Body::NAMES,
                default_body,
            )?
            .parse::<Body>()
            .expect("`word` accepts the names only");
        match d.as_str() {
            "inertial" => {
                let u = vector.ok_or_else(|| {
                    r.err(
                        &format!("{section}.vector"),
                        "direction = \"inertial\" needs `vector = [x, y, z]` (ICRF axes)".into(),
                    )
                })?;
                let n = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                if !(n.is_finite() && n > 0.0) {
                    return Err(r.err(
                        &format!("{section}.vector"),
                        "must be a finite, non-zero vector".into(),
                    ));
                }
                Ok(Pointing::Inertial(
                    nalgebra::Vector3::new(u[0], u[1], u[2]) / n,
                ))
            }
            _ => {
                if vector.is_some() {
                    return Err(r.err(
                        &format!("{section}.vector"),
                        format!(
                            "only direction = \"inertial\" takes a vector (direction is {d:?})"
                        ),
                    ));
                }
                Ok(Pointing::Velocity {
                    relative_to: body,
                    sign: if d == "velocity" { 1.0 } else { -1.0 },
                })
            }
        }
    }
}

pub fn parse_mission_spec(text: &str, path: &Path) -> Result<MissionSpec, SpecError> {
    let doc = Document::parse(text, path, &MissionWords)?;
    let raw: RawSpec = doc.deserialize()?;
    let r = Fields { doc: &doc };
    let (name, description, epoch_text, epoch) = header(&r, &raw, path)?;
    let (ephemeris, interpolation, table_step_h) = ephemeris(&r, &raw, path)?;
    let table_step_s = table_step_h * 3600.0;
    let (third_body, earth_j2, moon_mu, earth_orientation) = gravity(&r, &raw)?;
    let (lunar_orbit_altitude_m, revolutions_before_burn) = lunar_orbit(&r, &raw)?;
    let (stack_mass_kg, entry_mass_kg, entry_vehicle, alpha_deg, bank_deg) = vehicle(&r, &raw)?;
    let en = raw.engines.clone().unwrap_or_default();
    let engine =
        |key: &str, e: &Option<RawEngine>, t: f64, isp: f64| -> Result<Engine, SpecError> {
            let e = e.clone().unwrap_or_default();
            Ok(Engine {
                thrust_n: r.positive(&format!("engines.{key}.thrust_n"), e.thrust_n, t)?,
                isp_s: r.positive(&format!("engines.{key}.isp_s"), e.isp_s, isp)?,
            })
        };
    let oms = engine("oms", &en.oms, OMS_THRUST_N, OMS_ISP_S)?;
    let auxiliary = engine(
        "auxiliary",
        &en.auxiliary,
        AUXILIARY_THRUST_N,
        AUXILIARY_ISP_S,
    )?;
    let pick_engine =
        |field: &str, w: &Option<String>, default: &str| -> Result<Engine, SpecError> {
            Ok(
                match r.word(field, w, &["oms", "auxiliary"], default)?.as_str() {
                    "oms" => oms,
                    _ => auxiliary,
                },
            )
        };
    let (
        escape_dv,
        escape_phase,
        escape_engine,
        escape_pointing,
        target_perigee_altitude_m,
        search_step_deg,
    ) = escape(&r, &raw, &pick_engine)?;
    let (
        correction_start_altitude_m,
        correction_dv,
        target_gamma_deg,
        correction_engine,
        correction_pointing,
    ) = correction(&r, &raw, &pick_engine)?;
    let sweep = sweep(&r, &raw, correction_dv)?;
    let en2 = raw.entry.clone().unwrap_or_default();
    let entry_altitude_m = r.positive("entry.altitude_km", en2.altitude_km, 120.0)? * 1e3;
    if entry_altitude_m >= 199e3 {
        return Err(r.err(
            "entry.altitude_km",
            "must be below the kernel's 200 km skip-out altitude".into(),
        ));
    }
    let guidance = check_guidance(&doc, raw.guidance.as_ref())?;
    let (rtol, max_step_s, max_days, max_time_s) = integrator(&r, &raw, table_step_h)?;
    let (sample_interval_s, entry_interval_s) = output(&r, &raw, max_days, max_time_s)?;

    Ok(MissionSpec {
        path: path.to_path_buf(),
        text: text.to_string(),
        name,
        description,
        epoch,
        epoch_text,
        ephemeris,
        interpolation,
        table_step_s,
        third_body,
        earth_j2,
        moon_mu,
        earth_orientation,
        lunar_orbit_altitude_m,
        revolutions_before_burn,
        stack_mass_kg,
        entry_mass_kg,
        entry_vehicle,
        alpha_rad: alpha_deg.to_radians(),
        bank_rad: bank_deg.to_radians(),
        oms,
        auxiliary,
        escape_dv,
        escape_phase,
        escape_engine,
        escape_pointing,
        target_perigee_altitude_m,
        search_step_rad: search_step_deg.to_radians(),
        correction_start_altitude_m,
        correction_dv,
        target_gamma_rad: target_gamma_deg.to_radians(),
        correction_engine,
        correction_pointing,
        sweep,
        entry_altitude_m,
        guidance,
        rtol,
        max_step_s,
        max_time_s,
        sample_interval_s,
        entry_interval_s,
    })
}

/// A pick among the two engines, by the field that names it.
type PickEngine<'a> = dyn Fn(&str, &Option<String>, &str) -> Res<Engine> + 'a;

fn header(r: &Fields<'_, '_>, raw: &RawSpec, path: &Path) -> Res<(String, String, String, Epoch)> {
    let name = match &raw.name {
        Some(n) => {
            check_name("mission", n).map_err(|m| r.err("name", m))?;
            n.clone()
        }
        None => {
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "mission".into());
            check_name("mission", &stem).map_err(|m| {
                r.err(
                    "name",
                    format!("the name defaults to the file's name, and {m}; set `name`"),
                )
            })?;
            stem
        }
    };
    let description = raw.description.clone().unwrap_or_default();
    check_text(&description).map_err(|m| r.err("description", m))?;
    let epoch_text = raw
        .epoch
        .clone()
        .unwrap_or_else(|| "2026-03-26T00:00:00".into());
    let epoch = Epoch::parse_utc(&epoch_text).map_err(|m| r.err("epoch", m))?;

    Ok((name, description, epoch_text, epoch))
}

fn ephemeris(
    r: &Fields<'_, '_>,
    raw: &RawSpec,
    path: &Path,
) -> Res<(EphemerisSource, Interpolation, f64)> {
    let e = raw.ephemeris.clone().unwrap_or_default();
    let source = r.word(
        "ephemeris.source",
        &e.source,
        &["analytic", "horizons"],
        "analytic",
    )?;
    let ephemeris = if source == "horizons" {
        let f = e.file.clone().ok_or_else(|| {
            r.err(
                "ephemeris.file",
                "a Horizons source needs `file = \"PATH\"` (a VECTORS export)".into(),
            )
        })?;
        let fp = Path::new(&f);
        let fp = if fp.is_absolute() {
            fp.to_path_buf()
        } else {
            path.parent().unwrap_or(Path::new(".")).join(fp)
        };
        EphemerisSource::Horizons(fp)
    } else {
        if e.file.is_some() {
            return Err(r.err(
                "ephemeris.file",
                "only a Horizons source reads a file; set `source = \"horizons\"` or remove `file`"
                    .into(),
            ));
        }
        EphemerisSource::Analytic
    };
    let interpolation = match r
        .word(
            "ephemeris.interpolation",
            &e.interpolation,
            &["hermite", "linear"],
            "hermite",
        )?
        .as_str()
    {
        "linear" => Interpolation::Linear,
        _ => Interpolation::Hermite,
    };
    let table_step_h = r.positive("ephemeris.table_step_h", e.table_step_h, 1.0)?;
    if table_step_h > MAX_TABLE_STEP_H {
        return Err(r.err(
            "ephemeris.table_step_h",
            format!(
                "{table_step_h} must be at most {MAX_TABLE_STEP_H} h (the Moon moves 13° a day)"
            ),
        ));
    }
    Ok((ephemeris, interpolation, table_step_h))
}

fn gravity(r: &Fields<'_, '_>, raw: &RawSpec) -> Res<(ThirdBody, f64, f64, EarthOrientation)> {
    let g = raw.gravity.clone().unwrap_or_default();
    let third_body = r
        .word(
            "gravity.third_body",
            &g.third_body,
            &ThirdBody::NAMES,
            ThirdBody::default().as_str(),
        )?
        .parse::<ThirdBody>()
        .expect("`word` accepts the names only");
    let earth_j2 = r.finite("gravity.earth_j2", g.earth_j2, EARTH_J2)?;
    if !(0.0..0.01).contains(&earth_j2) {
        return Err(r.err(
            "gravity.earth_j2",
            format!("{earth_j2} must be in [0, 0.01)"),
        ));
    }
    let moon_mu = r.positive("gravity.moon_mu_m3_s2", g.moon_mu_m3_s2, MOON_MU_M3_S2)?;
    let earth_orientation = match r
        .word(
            "gravity.earth_orientation",
            &g.earth_orientation,
            &["precession-nutation", "rotation-angle"],
            "precession-nutation",
        )?
        .as_str()
    {
        "rotation-angle" => EarthOrientation::RotationAngleOnly,
        _ => EarthOrientation::PrecessionNutation,
    };

    Ok((third_body, earth_j2, moon_mu, earth_orientation))
}

fn lunar_orbit(r: &Fields<'_, '_>, raw: &RawSpec) -> Res<(f64, f64)> {
    let lo = raw.lunar_orbit.clone().unwrap_or_default();
    let lunar_orbit_altitude_m =
        r.positive("lunar_orbit.altitude_km", lo.altitude_km, 100.0)? * 1e3;
    if lunar_orbit_altitude_m > 10_000e3 {
        return Err(r.err("lunar_orbit.altitude_km", "must be at most 10000 km".into()));
    }
    let revolutions_before_burn = r.finite(
        "lunar_orbit.revolutions_before_burn",
        lo.revolutions_before_burn,
        1.0,
    )?;
    if !(0.0..=20.0).contains(&revolutions_before_burn) {
        return Err(r.err(
            "lunar_orbit.revolutions_before_burn",
            format!("{revolutions_before_burn} must be in [0, 20]"),
        ));
    }

    Ok((lunar_orbit_altitude_m, revolutions_before_burn))
}

fn vehicle(r: &Fields<'_, '_>, raw: &RawSpec) -> Res<(f64, f64, String, f64, f64)> {
    let v = raw.vehicle.clone().unwrap_or_default();
    let stack_mass_kg = r.positive(
        "vehicle.mass_kg",
        v.mass_kg,
        MassInputs::default().chain().total_kg,
    )?;
    let entry_mass_kg = r.positive(
        "vehicle.entry_mass_kg",
        v.entry_mass_kg,
        crew_module_wet_mass_kg(),
    )?;
    if entry_mass_kg >= stack_mass_kg {
        return Err(r.err(
            "vehicle.entry_mass_kg",
            format!("{entry_mass_kg} kg must be below the stack's mass_kg = {stack_mass_kg} kg (the service module is jettisoned at entry)"),
        ));
    }
    let entry_vehicle = r.word(
        "vehicle.entry_vehicle",
        &v.entry_vehicle,
        &BUILTIN_NAMES,
        "truncated-sphere",
    )?;
    let alpha_deg = r.finite("vehicle.alpha_deg", v.alpha_deg, -3.52)?;
    if alpha_deg.abs() >= 90.0 {
        return Err(r.err(
            "vehicle.alpha_deg",
            format!("{alpha_deg} must satisfy |alpha| < 90"),
        ));
    }
    let bank_deg = r.finite("vehicle.bank_deg", v.bank_deg, 0.0)?;

    Ok((
        stack_mass_kg,
        entry_mass_kg,
        entry_vehicle,
        alpha_deg,
        bank_deg,
    ))
}

fn escape(
    r: &Fields<'_, '_>,
    raw: &RawSpec,
    pick_engine: &PickEngine<'_>,
) -> Res<(EscapeDv, EscapePhase, Engine, Pointing, f64, f64)> {
    let es = raw.escape.clone().unwrap_or_default();
    let escape_dv = match &es.dv_m_s {
        None => EscapeDv::PatchedConic,
        Some(NumberOr::Word(w)) if w == "patched-conic" => EscapeDv::PatchedConic,
        Some(NumberOr::Number(x)) if x.is_finite() && *x > 0.0 && *x < 5000.0 => {
            EscapeDv::Fixed(*x)
        }
        Some(other) => {
            return Err(r.err(
                "escape.dv_m_s",
                format!("{other}: use a number of m/s in (0, 5000) or \"patched-conic\" (Eq. 2)"),
            ))
        }
    };
    let escape_phase = match &es.phase_deg {
        None => EscapePhase::Search,
        Some(NumberOr::Word(w)) if w == "search" => EscapePhase::Search,
        Some(NumberOr::Number(x)) if x.is_finite() => EscapePhase::Fixed(x.to_radians()),
        Some(other) => {
            return Err(r.err(
                "escape.phase_deg",
                format!("{other}: use an argument of latitude in degrees or \"search\""),
            ))
        }
    };
    let escape_engine = pick_engine("escape.engine", &es.engine, "oms")?;
    let escape_pointing =
        r.pointing("escape", &es.direction, &es.relative_to, &es.vector, "moon")?;
    let target_perigee_altitude_m = r.finite(
        "escape.target_perigee_altitude_km",
        es.target_perigee_altitude_km,
        45.0,
    )? * 1e3;
    if !(-6000e3..=1.0e9).contains(&target_perigee_altitude_m) {
        return Err(r.err(
            "escape.target_perigee_altitude_km",
            "must be in [-6000, 1e6] km".into(),
        ));
    }
    let search_step_deg = r.positive("escape.search_step_deg", es.search_step_deg, 5.0)?;
    if search_step_deg > 45.0 {
        return Err(r.err(
            "escape.search_step_deg",
            format!("{search_step_deg} must be at most 45"),
        ));
    }
    if 360.0 / search_step_deg > MAX_ESCAPE_SEARCH_POINTS {
        return Err(r.err(
            "escape.search_step_deg",
            format!(
                "{search_step_deg}° makes {} flights to scan the orbit, more than the \
                 {MAX_ESCAPE_SEARCH_POINTS} allowed; use a step of at least {}° (the scan only \
                 brackets the phase, which is then refined)",
                (360.0 / search_step_deg).round(),
                360.0 / MAX_ESCAPE_SEARCH_POINTS
            ),
        ));
    }

    Ok((
        escape_dv,
        escape_phase,
        escape_engine,
        escape_pointing,
        target_perigee_altitude_m,
        search_step_deg,
    ))
}

fn correction(
    r: &Fields<'_, '_>,
    raw: &RawSpec,
    pick_engine: &PickEngine<'_>,
) -> Res<(f64, CorrectionDv, f64, Engine, Pointing)> {
    let co = raw.correction.clone().unwrap_or_default();
    let correction_start_altitude_m = r.positive(
        "correction.start_altitude_km",
        co.start_altitude_km,
        100_000.0,
    )? * 1e3;
    let correction_dv = match &co.dv_m_s {
        None => CorrectionDv::Target,
        Some(NumberOr::Word(w)) if w == "target" => CorrectionDv::Target,
        Some(NumberOr::Number(x)) if x.is_finite() && x.abs() < 2000.0 => CorrectionDv::Fixed(*x),
        Some(other) => {
            return Err(r.err(
                "correction.dv_m_s",
                format!("{other}: use a number of m/s in (−2000, 2000) (negative reverses the direction) or \"target\""),
            ))
        }
    };
    let target_gamma_deg = r.finite("correction.target_gamma_deg", co.target_gamma_deg, -6.13)?;
    if !(-60.0..0.0).contains(&target_gamma_deg) {
        return Err(r.err(
            "correction.target_gamma_deg",
            format!("{target_gamma_deg} must be in [−60, 0)"),
        ));
    }
    let correction_engine = pick_engine("correction.engine", &co.engine, "auxiliary")?;
    let correction_pointing = r.pointing(
        "correction",
        &co.direction,
        &co.relative_to,
        &co.vector,
        "earth",
    )?;

    Ok((
        correction_start_altitude_m,
        correction_dv,
        target_gamma_deg,
        correction_engine,
        correction_pointing,
    ))
}

fn sweep(r: &Fields<'_, '_>, raw: &RawSpec, correction_dv: CorrectionDv) -> Res<Option<SweepSpec>> {
    let sweep = match &raw.sweep {
        None => None,
        Some(s) => {
            let lo = r.finite("sweep.dv_min_m_s", s.dv_min_m_s, 0.0)?;
            let hi = r.finite("sweep.dv_max_m_s", s.dv_max_m_s, 300.0)?;
            if hi <= lo {
                return Err(r.err(
                    "sweep.dv_max_m_s",
                    format!("{hi} must be above dv_min_m_s = {lo}"),
                ));
            }
            if lo.abs() >= 2000.0 || hi.abs() >= 2000.0 {
                return Err(r.err(
                    "sweep.dv_max_m_s",
                    "the range must lie within (−2000, 2000) m/s".into(),
                ));
            }
            let count = s.count.unwrap_or(21);
            if !(2..=10_000).contains(&count) {
                return Err(r.err("sweep.count", format!("{count} must be in [2, 10000]")));
            }
            Some(SweepSpec {
                dv_min_m_s: lo,
                dv_max_m_s: hi,
                count: count as usize,
                fly_entry: s.fly_entry.unwrap_or(true),
            })
        }
    };
    if correction_dv == CorrectionDv::Target && sweep.is_none() {
        return Err(r.err(
            "correction.dv_m_s",
            "\"target\" needs a [sweep] section: its ΔV range brackets the root".into(),
        ));
    }

    Ok(sweep)
}

fn integrator(r: &Fields<'_, '_>, raw: &RawSpec, table_step_h: f64) -> Res<(f64, f64, f64, f64)> {
    let ig = raw.integrator.clone().unwrap_or_default();
    let rtol = r.positive("integrator.rtol", ig.rtol, 1e-11)?;
    if rtol >= 1e-4 {
        return Err(r.err("integrator.rtol", format!("{rtol} must be below 1e-4")));
    }
    let max_step_s = r.positive("integrator.max_step_s", ig.max_step_s, 3600.0)?;
    let max_days = r.positive("integrator.max_days", ig.max_days, 12.0)?;
    if max_days > MAX_MISSION_DAYS {
        return Err(r.err(
            "integrator.max_days",
            format!(
                "{max_days} must be at most {MAX_MISSION_DAYS} (a lunar return takes 3 to 6 days)"
            ),
        ));
    }
    let max_time_s = max_days * 86_400.0;
    if max_time_s / max_step_s > MAX_FLIGHT_STEPS {
        return Err(r.err(
            "integrator.max_step_s",
            format!(
                "{max_step_s} s would need {:.3e} steps to cover max_days = {max_days}, more \
                 than a flight's budget of {MAX_FLIGHT_STEPS}; use at least {} s",
                max_time_s / max_step_s,
                max_time_s / MAX_FLIGHT_STEPS
            ),
        ));
    }
    // The Moon's table spans the mission and a day each side (`mission::moon_table`).
    let nodes = ((max_time_s + 2.0 * 86_400.0) / (table_step_h * 3600.0)).ceil() + 1.0;
    if nodes > MAX_EPHEMERIS_NODES {
        return Err(r.err(
            "ephemeris.table_step_h",
            format!(
                "{table_step_h} h makes a table of {nodes:.3e} nodes over max_days = {max_days} \
                 (plus a day each side), more than the {MAX_EPHEMERIS_NODES} allowed; use a step \
                 of at least {:.3e} h",
                (max_time_s + 2.0 * 86_400.0) / (MAX_EPHEMERIS_NODES - 1.0) / 3600.0
            ),
        ));
    }
    Ok((rtol, max_step_s, max_days, max_time_s))
}

fn output(r: &Fields<'_, '_>, raw: &RawSpec, max_days: f64, max_time_s: f64) -> Res<(f64, f64)> {
    let out = raw.output.clone().unwrap_or_default();
    let sample_interval_s = r.positive("output.sample_interval_s", out.sample_interval_s, 120.0)?;
    if max_time_s / sample_interval_s > MAX_FLIGHT_SAMPLES {
        return Err(r.err(
            "output.sample_interval_s",
            format!(
                "{sample_interval_s} s makes {:.3e} samples over max_days = {max_days}, more \
                 than the {MAX_FLIGHT_SAMPLES} allowed per flight; use at least {} s",
                max_time_s / sample_interval_s,
                max_time_s / MAX_FLIGHT_SAMPLES
            ),
        ));
    }
    let entry_interval_s = r.positive("output.entry_interval_s", out.entry_interval_s, 1.0)?;

    Ok((sample_interval_s, entry_interval_s))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<MissionSpec, SpecError> {
        parse_mission_spec(text, Path::new("campaigns/x.toml"))
    }

    #[test]
    fn defaults_are_the_papers_mission() {
        let s = parse("[sweep]\n").unwrap();
        assert_eq!(s.epoch.jd_utc(), 2_461_125.5);
        assert_eq!(s.oms.thrust_n, 26_689.3);
        assert_eq!(s.auxiliary.thrust_n, 444.822);
        assert!((s.stack_mass_kg - 23_053.8).abs() < 0.05);
        assert!((s.entry_mass_kg - 9_229.57).abs() < 0.005);
        assert!((s.alpha_rad.to_degrees() + 3.52).abs() < 1e-12);
        assert_eq!(s.escape_dv, EscapeDv::PatchedConic);
        assert_eq!(s.correction_dv, CorrectionDv::Target);
    }

    #[test]
    fn errors_name_the_field() {
        let e = parse("[escape]\ndv_m_s = \"lots\"\n").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("escape.dv_m_s"), "{e}");
        let e = parse("[gravity]\nthird_body = \"wrong\"\n").unwrap_err();
        assert!(e.to_string().contains("`gravity.third_body`"), "{e}");
        let e = parse("[escape]\ndv = 3\n").unwrap_err();
        assert!(e.to_string().contains("unknown field `dv`"), "{e}");
        let e = parse("[correction]\ndv_m_s = 10\n[sweep]\ndv_min_m_s = 5\ndv_max_m_s = 1\n")
            .unwrap_err();
        assert_eq!(e.field.as_deref(), Some("sweep.dv_max_m_s"));
        let e = parse("epoch = \"2026-13-01\"\n").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("epoch"));
        let e = parse("").unwrap_err();
        assert_eq!(
            e.field.as_deref(),
            Some("correction.dv_m_s"),
            "target needs a sweep"
        );
    }
}
