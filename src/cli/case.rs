//! `reentry case`: one entry, printed as a table or as JSON.

use clap::{Args, ValueEnum};

use super::{usage, EXIT_OK};
use reentry::campaign::dispersion::DISPERSIONS;
use reentry::campaign::expand::Draws;
use reentry::campaign::row::{CaseRow, DENSITY_PROFILE_NODES};
use reentry::campaign::single::{row_json, CaseOptions, Naming, FLAG_OPTIONS, OPTION_KEYS};
use reentry::guidance::options::{RENAMED, SETTINGS};
use reentry::guidance::GuidanceLaw;
use reentry::kernel::{EntryInterface, KernelSettings, TrajectorySample};
use reentry::physics::heating::{RadiativeModel, SUTTON_GRAVES_K_EARTH};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum IntegratorName {
    /// Dormand–Prince 5(4) with error control and dense output.
    Adaptive,
    /// The paper's fixed-step RK4 (Eq. 1).
    Rk4,
}

#[derive(Args, Debug)]
// Every number may be negative (`--velocity-m-s -11000` is then refused by its own check, not
// taken for an unknown flag).
#[command(allow_negative_numbers = true)]
pub struct CaseArgs {
    /// Vehicle: sphere-cone-45, sphere-cone-60, truncated-sphere, or custom (with --cd, --cl,
    /// --area-m2, --nose-radius-m).
    #[arg(long, required_unless_present = "from")]
    vehicle: Option<String>,
    /// Angle of attack, degrees (negative gives lift up for these blunt bodies).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "from")]
    alpha_deg: Option<f64>,
    /// Flight-path angle at the entry interface, degrees (negative below the horizon).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "from")]
    gamma_deg: Option<f64>,
    /// Fly case --case-id of the campaign in this directory again, exactly as the campaign
    /// flew it (its spec, design point and dispersion draws, the terminal-point reference), instead of
    /// a case given by flags; says whether the result is the row the campaign stored.
    #[arg(long, value_name = "DIR", requires = "case_id", conflicts_with_all = CASE_FLAGS)]
    from: Option<std::path::PathBuf>,
    /// The case id to fly again, with --from.
    #[arg(long, requires = "from")]
    case_id: Option<u64>,
    /// Write the case's time history to this Parquet file (the columns of a campaign's
    /// trajectories table).
    #[arg(long, value_name = "FILE.parquet")]
    trajectory: Option<std::path::PathBuf>,
    /// Spacing of the time-history samples in flight time, s (default 1, 0.01 to 1e6; with
    /// --trajectory).
    #[arg(long, requires = "trajectory")]
    trajectory_interval_s: Option<f64>,
    /// Earth-relative speed at the entry interface, m/s.
    #[arg(long, default_value_t = EntryInterface::default().velocity_m_s)]
    velocity_m_s: f64,
    /// Entry-interface altitude, m.
    #[arg(long, default_value_t = EntryInterface::default().altitude_m)]
    altitude_m: f64,
    /// Heading, degrees north from east.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    heading_deg: f64,
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    latitude_deg: f64,
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    longitude_deg: f64,
    /// Entry mass, kg (default: the crew module's wet mass, Eq. 19).
    #[arg(long)]
    mass_kg: Option<f64>,
    /// Bank angle, degrees (0 = full lift up; positive turns right).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    bank_deg: f64,
    #[arg(long, value_enum, default_value_t = IntegratorName::Adaptive)]
    integrator: IntegratorName,
    /// Step of the rk4 integrator, s (default 0.1; with --integrator rk4 only).
    #[arg(long)]
    dt_s: Option<f64>,
    /// Relative tolerance of the adaptive integrator (default 3e-7; with the adaptive
    /// integrator only).
    #[arg(long)]
    rtol: Option<f64>,
    /// Integrate Eqs. 7–12 all the way to the water instead of the quasi-steady descent under
    /// the open mains.
    #[arg(long)]
    full_descent: bool,
    /// Turn Earth's rotation off (the planar reference model).
    #[arg(long)]
    no_rotation: bool,
    /// Sutton–Graves constant, SI (Eq. 13).
    #[arg(long, default_value_t = SUTTON_GRAVES_K_EARTH)]
    heating_k: f64,
    /// Radiative heating correlation: none (the paper's convective heating only),
    /// tauber-sutton, tauber-sutton-amat or brandis-johnston.
    #[arg(long, default_value = "none",
          value_parser = clap::builder::PossibleValuesParser::new(RadiativeModel::NAMES))]
    radiative: String,
    /// Bank guidance: none (the constant --bank-deg, the paper's entry), predictor-corrector,
    /// apollo (as flown) or terminal-point (to the target given by --target-downrange-km or
    /// --target-latitude-deg and --target-longitude-deg).
    #[arg(long, default_value = "none",
          value_parser = clap::builder::PossibleValuesParser::new(GuidanceLaw::NAMES))]
    guidance: String,
    /// Target: great-circle distance from the entry point along the entry heading, km.
    #[arg(long)]
    target_downrange_km: Option<f64>,
    /// Target: offset to the right of that track at its end, km (default 0; with
    /// --target-downrange-km).
    #[arg(long, allow_hyphen_values = true)]
    target_crossrange_km: Option<f64>,
    /// Target latitude, deg (with --target-longitude-deg).
    #[arg(long, allow_hyphen_values = true)]
    target_latitude_deg: Option<f64>,
    /// Target longitude, deg.
    #[arg(long, allow_hyphen_values = true)]
    target_longitude_deg: Option<f64>,
    /// The guidance settings (guidance::options), one flag each.
    #[command(flatten)]
    guidance_settings: GuidanceFlags,
    /// Survivability limit on the entry load, g.
    #[arg(long, default_value_t = KernelSettings::default().g_limit)]
    g_limit: f64,
    /// Custom vehicle: drag coefficient.
    #[arg(long)]
    cd: Option<f64>,
    /// Custom vehicle: lift coefficient.
    #[arg(long, allow_hyphen_values = true)]
    cl: Option<f64>,
    /// Custom vehicle: reference area, m².
    #[arg(long)]
    area_m2: Option<f64>,
    /// Custom vehicle: nose radius, m.
    #[arg(long)]
    nose_radius_m: Option<f64>,
    /// The scalar dispersions (campaign::dispersion::DISPERSIONS), one flag each.
    #[command(flatten)]
    draws: DrawFlags,
    /// Dispersion: the ln-density perturbation at the profile's 76 nodes (every 2 km from 0 to
    /// 150 km, comma-separated, as a campaign's `density_perturbation` column stores it).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "X0,X1,…"
    )]
    density_perturbation: Option<Vec<f64>>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Fly the case this many times and report the median wall time per trajectory (for
    /// comparisons with other tools; the results are those of the last flight).
    #[arg(long, default_value_t = 1)]
    repeat: u32,
}

/// A number flag from a table row: `--key-in-kebab-case KEY`, negative values allowed (each is
/// refused by its own range check, not taken for an unknown flag). clap takes the names as
/// &'static str (without its `string` feature): the few dozen are made once, at start-up.
fn number_flag(key: &'static str, help: String) -> clap::Arg {
    let long = kebab(key);
    let value: &'static str = Box::leak(key.to_uppercase().into_boxed_str());
    clap::Arg::new(key)
        .long(long)
        .value_name(value)
        .value_parser(clap::value_parser!(f64))
        .allow_hyphen_values(true)
        .help(help)
}

/// A key as its flag's name (without the dashes), made once for clap.
fn kebab(key: &str) -> &'static str {
    Box::leak(key.replace('_', "-").into_boxed_str())
}

/// The renamed flags among `args`, each with its new name, for the warning that names it.
fn renamed_flags_used(args: impl Iterator<Item = String>) -> Vec<(String, String)> {
    let mut used = Vec::new();
    for a in args {
        for (old, new) in RENAMED {
            let old_flag = format!("--{}", old.replace('_', "-"));
            if a == old_flag || a.starts_with(&format!("{old_flag}=")) {
                used.push((old_flag, format!("--{}", new.replace('_', "-"))));
            }
        }
    }
    used
}

/// The guidance settings' flags, one per row of the settings table: the flag is the case
/// option in kebab case, its help the table's doc.
#[derive(Debug)]
pub struct GuidanceFlags([Option<f64>; SETTINGS.len()]);

impl clap::FromArgMatches for GuidanceFlags {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        let mut values = [None; SETTINGS.len()];
        for (v, s) in values.iter_mut().zip(&SETTINGS) {
            *v = m.get_one::<f64>(s.key).copied();
        }
        Ok(Self(values))
    }

    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

impl clap::Args for GuidanceFlags {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        SETTINGS.iter().fold(cmd, |cmd, s| {
            let flag = number_flag(s.key, format!("{} (with --guidance)", s.doc));
            // A renamed setting's old flag, hidden, still taken (see `renamed_flags_used`).
            cmd.arg(match RENAMED.iter().find(|(_, new)| *new == s.key) {
                Some((old, _)) => flag.alias(kebab(old)),
                None => flag,
            })
        })
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

/// The scalar dispersions' flags, one per row of the dispersions table (the flag is the
/// column in kebab case), their defaults those of no dispersion.
#[derive(Debug)]
pub struct DrawFlags(Draws);

impl clap::FromArgMatches for DrawFlags {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        let mut d = Draws::default();
        for (v, k) in d.values.iter_mut().zip(&DISPERSIONS) {
            if let Some(x) = m.get_one::<f64>(k.column) {
                *v = *x;
            }
        }
        Ok(Self(d))
    }

    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

impl clap::Args for DrawFlags {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        DISPERSIONS.iter().fold(cmd, |cmd, k| {
            cmd.arg(number_flag(k.column, format!("Dispersion: {}", k.doc)))
        })
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

/// The flags that describe a case (the library's case options that are flags, and
/// --repeat); --from takes the case from a campaign instead.
pub(super) const CASE_FLAGS: [&str; FLAG_OPTIONS + 1] = {
    let mut flags = [""; FLAG_OPTIONS + 1];
    let mut i = 0;
    while i < FLAG_OPTIONS {
        flags[i] = OPTION_KEYS[i];
        i += 1;
    }
    flags[FLAG_OPTIONS] = "repeat";
    flags
};

impl CaseArgs {
    fn options(&self) -> anyhow::Result<CaseOptions> {
        let a = self;
        let mut o = CaseOptions {
            velocity_m_s: a.velocity_m_s,
            altitude_m: a.altitude_m,
            heading_deg: a.heading_deg,
            latitude_deg: a.latitude_deg,
            longitude_deg: a.longitude_deg,
            mass_kg: a.mass_kg,
            bank_deg: a.bank_deg,
            integrator: match a.integrator {
                IntegratorName::Adaptive => "adaptive",
                IntegratorName::Rk4 => "rk4",
            }
            .into(),
            dt_s: a.dt_s,
            rtol: a.rtol,
            full_descent: a.full_descent,
            no_rotation: a.no_rotation,
            heating_k: a.heating_k,
            radiative: a.radiative.clone(),
            guidance: a.guidance.clone(),
            target_downrange_km: a.target_downrange_km,
            target_crossrange_km: a.target_crossrange_km,
            target_latitude_deg: a.target_latitude_deg,
            target_longitude_deg: a.target_longitude_deg,
            guidance_settings: a.guidance_settings.0,
            g_limit: a.g_limit,
            cd: a.cd,
            cl: a.cl,
            area_m2: a.area_m2,
            nose_radius_m: a.nose_radius_m,
            draws: a.draws.0,
            ..CaseOptions::new(
                a.vehicle.clone().unwrap_or_default(),
                a.alpha_deg.unwrap_or(f64::NAN),
                a.gamma_deg.unwrap_or(f64::NAN),
            )
        };
        if let Some(p) = &a.density_perturbation {
            // f32, as the campaign's column stores it, so a row's draws fly again exactly.
            let nodes: [f32; DENSITY_PROFILE_NODES] = p
                .iter()
                .map(|&x| x as f32)
                .collect::<Vec<_>>()
                .try_into()
                .map_err(|v: Vec<f32>| {
                    usage(format!(
                        "--density-perturbation: {} values given, the profile has {DENSITY_PROFILE_NODES} nodes",
                        v.len()
                    ))
                })?;
            o.draws.density_perturbation = Some(nodes);
        }
        Ok(o)
    }
}

/// The time-history file asked for, checked before anything flies: its directory must exist
/// and its name be a plain file name (it is written atomically beside it).
fn trajectory_target(a: &CaseArgs) -> anyhow::Result<Option<(std::path::PathBuf, f64)>> {
    let Some(path) = &a.trajectory else {
        return Ok(None);
    };
    let interval = reentry::kernel::check_interval(a.trajectory_interval_s.unwrap_or(1.0))
        .map_err(|m| usage(format!("--trajectory-interval-s: {m}")))?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if name.is_empty() || name.starts_with('.') {
        return Err(usage(format!(
            "--trajectory {}: needs a plain, non-hidden file name",
            path.display()
        )));
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if !parent.is_dir() {
        return Err(usage(format!(
            "--trajectory {}: the directory {} does not exist",
            path.display(),
            parent.display()
        )));
    }
    if path.is_dir() {
        return Err(usage(format!(
            "--trajectory {}: is a directory",
            path.display()
        )));
    }
    Ok(Some((path.clone(), interval)))
}

/// Writes `samples` of case `case_id` (vehicle `vehicle`) to `path`, atomically.
fn write_trajectory(
    path: &std::path::Path,
    case_id: u64,
    vehicle: &str,
    samples: &[TrajectorySample],
) -> anyhow::Result<()> {
    let rows: Vec<(u64, &str, TrajectorySample)> =
        samples.iter().map(|s| (case_id, vehicle, *s)).collect();
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => std::path::Path::new("."),
    };
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .expect("checked by trajectory_target");
    let metadata = vec![(
        "reentry.tool_version".to_string(),
        reentry::store::TOOL_VERSION.to_string(),
    )];
    reentry::store::parquet::write_trajectories_part(dir, name, &rows, &metadata)?;
    Ok(())
}

pub fn run(a: CaseArgs) -> anyhow::Result<i32> {
    for (old, new) in renamed_flags_used(std::env::args()) {
        eprintln!("warning: {old} is now {new}; the old name still works");
    }
    let history = trajectory_target(&a)?;
    if a.case_id.is_some() && a.from.is_none() {
        return Err(usage(
            "--case-id applies with --from DIR only (the campaign whose case to fly again)",
        ));
    }
    if let (Some(dir), Some(id)) = (&a.from, a.case_id) {
        return refly(dir, id, history.as_ref(), a.json);
    }
    let case = a
        .options()?
        .prepare(Naming::Flag)
        .map_err(|e| usage(e.message))?;
    if a.repeat == 0 {
        return Err(usage("--repeat 0: must be at least 1"));
    }
    // The terminal-point reference, computed for this case's entry and target as a campaign would.
    let reference = case.reference();
    let fly = || case.fly(std::hint::black_box(reference.as_ref()));
    let mut times = Vec::with_capacity(a.repeat as usize);
    let mut row = match &history {
        Some((path, interval)) => {
            let (row, samples) = case.fly_recorded(reference.as_ref(), *interval);
            write_trajectory(path, row.input.case_id, &case.vehicle.name, &samples)?;
            eprintln!(
                "trajectory: {} samples written to {}",
                samples.len(),
                path.display()
            );
            row
        }
        None => fly(),
    };
    if a.repeat > 1 {
        for _ in 0..a.repeat {
            let t0 = std::time::Instant::now();
            row = fly();
            times.push(t0.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
    }
    let median_us = (!times.is_empty()).then(|| times[times.len() / 2] * 1e6);
    if a.json {
        let mut m = case.json(&row);
        if let Some(us) = median_us {
            m.insert("median_time_per_trajectory_us".into(), us.into());
            m.insert("repeat".into(), a.repeat.into());
        }
        println!("{}", serde_json::to_string_pretty(&m)?);
    } else {
        print_table(&case.vehicle.name, &row);
        if let Some(us) = median_us {
            println!(
                "time                  {us:.1} us per trajectory (median of {})",
                a.repeat
            );
        }
    }
    Ok(EXIT_OK)
}

/// `--from DIR --case-id N`: the campaign's case flown again, with its history if asked.
fn refly(
    dir: &std::path::Path,
    case_id: u64,
    history: Option<&(std::path::PathBuf, f64)>,
    json: bool,
) -> anyhow::Result<i32> {
    let interval = history.map_or(f64::INFINITY, |h| h.1);
    let r = reentry::store::refly::refly(dir, case_id, interval)?;
    if let Some((path, _)) = history {
        write_trajectory(path, case_id, &r.vehicle, &r.samples)?;
        eprintln!(
            "trajectory: {} samples written to {}",
            r.samples.len(),
            path.display()
        );
    }
    let matches = r.matches_stored();
    match matches {
        Some(true) => {}
        Some(false) => eprintln!(
            "warning: case {case_id} flew differently from the row {} stores (was the campaign run by another version of reentry? its parts' metadata name the version that wrote them)",
            dir.display()
        ),
        None => eprintln!(
            "note: batch {} of {} is not on disk or not verified: nothing to compare with",
            case_id / r.spec.output.batch_size,
            dir.display()
        ),
    }
    let mut m = row_json(&r.vehicle, &r.row);
    m.insert("case_id".into(), case_id.into());
    m.insert("campaign".into(), r.spec.name.clone().into());
    m.insert(
        "matches_stored_row".into(),
        matches.map_or(serde_json::Value::Null, Into::into),
    );
    if json {
        println!("{}", serde_json::to_string_pretty(&m)?);
    } else {
        println!("campaign              {} case {case_id}", r.spec.name);
        print_table(&r.vehicle, &r.row);
        println!(
            "stored row            {}",
            match matches {
                Some(true) => "identical",
                Some(false) => "differs (see the warning)",
                None => "not available",
            }
        );
    }
    Ok(EXIT_OK)
}

fn print_guidance(row: &CaseRow) {
    if let Some(g) = &row.guidance {
        println!(
            "guidance              {}, target lat {:.4} deg, lon {:.4} deg",
            g.guidance_status, g.target_latitude_deg, g.target_longitude_deg
        );
        println!(
                "miss_km               {} (downrange {}, crossrange {}); {} bank reversals, {} predictions",
                opt(g.miss_km, 3),
                opt(g.miss_downrange_km, 3),
                opt(g.miss_crossrange_km, 3),
                g.bank_reversals,
                g.guidance_predictions
            );
    }
}

fn opt(v: Option<f64>, prec: usize) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.prec$}"))
}

fn print_table(vehicle: &str, row: &CaseRow) {
    let (i, r) = (&row.input, &row.result);
    println!("vehicle               {vehicle}");
    println!(
        "entry                 h {:.1} km, V {:.1} m/s, gamma {:.3} deg, heading {:.2} deg, lat {:.3} deg, lon {:.3} deg",
        i.entry_altitude_m / 1e3,
        i.entry_velocity_m_s,
        i.entry_gamma_deg,
        i.entry_heading_deg,
        i.entry_latitude_deg,
        i.entry_longitude_deg
    );
    println!(
        "aerodynamics          alpha {:.3} deg, C_D {:.4}, C_L {:.4}, L/D {:.4}, beta {:.1} kg/m2, mass {:.2} kg",
        i.alpha_deg,
        i.c_d,
        i.c_l,
        i.c_l / i.c_d,
        i.ballistic_coefficient_kg_m2,
        i.mass_kg
    );
    println!("status                {}", r.status);
    if let Some(m) = &r.message {
        println!("message               {m}");
    }
    println!(
        "g_max_entry           {:.4} g at {:.2} s",
        r.g_max_entry, r.g_max_entry_time_s
    );
    println!("g_max                 {:.4} g", r.g_max);
    println!("survivable            {}", r.survivable);
    println!(
        "peak_heat_rate_w_cm2  {:.3} at {:.2} s",
        r.peak_heat_rate_w_cm2, r.peak_heat_rate_time_s
    );
    println!("heat_load_j_cm2       {:.2}", r.heat_load_j_cm2);
    if r.peak_radiative_w_cm2 > 0.0 || r.heating_extrapolated {
        println!(
            "convective            peak {:.3} W/cm2, load {:.2} J/cm2",
            r.peak_convective_w_cm2, r.heat_load_convective_j_cm2
        );
        println!(
            "radiative             peak {:.3} W/cm2, load {:.2} J/cm2{}",
            r.peak_radiative_w_cm2,
            r.heat_load_radiative_j_cm2,
            if r.heating_extrapolated {
                " (correlation extrapolated outside its fit range)"
            } else {
                ""
            }
        );
    }
    println!("tps_fraction_pct      {:.3}", r.tps_fraction_pct);
    println!(
        "q_max_pa              {:.1} at {:.2} s",
        r.q_max_pa, r.q_max_time_s
    );
    let envelope = match r.drogue_in_envelope {
        Some(true) => ", within its envelope",
        Some(false) => ", OUTSIDE its envelope",
        None => "",
    };
    println!(
        "drogue                t {} s, h {} m, Mach {}, q {} Pa{envelope}",
        opt(r.drogue_time_s, 3),
        opt(r.drogue_altitude_m, 1),
        opt(r.mach_drogue, 3),
        opt(r.q_drogue_pa, 1)
    );
    println!(
        "main                  t {} s, h {} m",
        opt(r.main_time_s, 3),
        opt(r.main_altitude_m, 1)
    );
    println!(
        "splash                t {} s, lat {} deg, lon {} deg, speed {} m/s",
        opt(r.splash_time_s, 3),
        opt(r.splash_latitude_deg, 4),
        opt(r.splash_longitude_deg, 4),
        opt(r.splash_speed_m_s, 2)
    );
    println!("downrange_km          {}", opt(r.downrange_km, 2));
    println!(
        "steps                 {} ({} rhs evaluations)",
        r.steps, r.rhs_evals
    );
    print_guidance(row);
}
