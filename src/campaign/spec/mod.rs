//! The campaign spec: one TOML file that says which vehicles fly which entries, how the
//! cases are chosen, what is dispersed, how each case is integrated and judged, and what is
//! written. [`load_spec`] reads a file and [`parse_spec`] a string; both return a validated
//! [`CampaignSpec`] (the model, SI where the kernel needs SI) or a [`SpecError`] that names the
//! file, the line and column, the dotted field and what is allowed. A spec is checked
//! completely before anything runs.
//!
//! Both spec kinds (this one and `mission::spec`) go through one front-end, [`Document`]: the
//! text is parsed into toml's spanned tree, deserialized into serde structs for shape and
//! types ([`raw`] here), and then checked by a hand-written pass of domain rules that locates
//! its errors by field path in the kept tree. One [`SpecError`] serves both.
//!
//! # Example
//!
//! Every key, with its default or an example value. Only `name`, `seed`, `vehicles`,
//! `[design]` and `[factors]` (with `alpha_deg` and `gamma_deg`) are required.
//!
//! ```toml
//! name = "paper-figs-8-10"          # required; letters, digits, . _ - (names the output directory)
//! description = "alpha x gamma sweep"   # optional, free text (no control characters)
//! seed = 20260326                   # required; integer 0 ..= 2^64 - 1, the root of every random draw
//! vehicles = ["sphere-cone-45", "sphere-cone-60", "truncated-sphere", "my-cone"]
//!                                   # required, non-empty, no duplicates; flown in this order
//!
//! [[vehicle]]                       # optional, repeatable: user-defined vehicles
//! name = "my-cone"
//! shape = "sphere-cone"
//! half_angle_deg = 50.0
//! nose_radius_m = 1.2
//! base_radius_m = 2.3
//!
//! [entry]                           # nominal entry interface; all optional
//! altitude_km = 120.0               # > 0, at most 1000
//! velocity_m_s = 11000.0            # > 0, at most 100000; Earth-relative
//! heading_deg = 0.0                 # measured north from east (0 = due east)
//! latitude_deg = 0.0                # strictly between -90 and 90
//! longitude_deg = 0.0
//! bank_deg = 0.0                    # 0 = full lift up
//!
//! [design]
//! kind = "grid"                     # "grid" | "monte-carlo" | "latin-hypercube" | "sobol"
//! # samples = 1600                  # per vehicle: required for the sampling kinds, refused for "grid"
//!                                   # (at most 1e10 cases in all)
//!
//! [factors]                         # alpha_deg and gamma_deg required
//! alpha_deg = { start = -10.0, stop = 0.0, count = 40 }   # grid range: evenly spaced, inclusive
//! gamma_deg = [-7.0, -6.5, -6.0]                          # list of values
//! bank_deg = 0.0                                          # fixed value
//! # Sampling designs take distributions instead of grid ranges:
//! # alpha_deg = { distribution = "uniform", min = -10.0, max = 0.0 }
//! # gamma_deg = { distribution = "truncated-normal", mean = -6.1, sd = 0.2, min = -7.0, max = -5.0 }
//! # heading_deg = { distribution = "normal", mean = 0.0, sd = 1.0 }
//!
//! [dispersions]                     # optional; per-case random departures from the nominal case
//! density_scale_pct = { distribution = "normal", sd = 5.0 }   # mean defaults to 0 here
//! density_profile = { sigma_pct = [[0.0, 1.0], [20.0, 2.0], [50.0, 4.0], [80.0, 8.0], [120.0, 15.0]], correlation_km = 10.0 }
//! mass_pct = { distribution = "normal", sd = 1.0 }
//! cd_pct = { distribution = "normal", sd = 3.0 }
//! cl_pct = { distribution = "normal", sd = 5.0 }
//! gamma_deg = { distribution = "normal", sd = 0.05 }
//! velocity_m_s = { distribution = "normal", sd = 5.0 }
//! heading_deg = { distribution = "normal", sd = 0.1 }
//! parachute_cd_pct = { distribution = "uniform", min = -10.0, max = 10.0 }
//!
//! [integrator]                      # optional
//! method = "adaptive"               # "adaptive" (Dormand–Prince 5(4), default) or "rk4"
//! rtol = 3e-7                       # adaptive only: 0 < rtol < 1 (default 3e-7)
//! # dt_s = 0.1                      # rk4 only: 0 < dt_s <= 0.5 s (default 0.1)
//!
//! [limits]                          # optional
//! g_limit = 9.0                     # survivability limit on the entry deceleration, g (> 0)
//! max_time_s = 7200.0               # flight-time limit, s (> 0)
//! skip_out_altitude_km = 200.0      # climbing through it ends a case as skip-out
//!
//! [physics]                         # optional
//! rotating_earth = true             # false: the planar, non-rotating reference model
//! heating_k = 1.74153e-4            # Sutton–Graves constant, SI (> 0, at most 1e-2)
//! descent = "quasi-steady"          # or "full": Eqs. 7–12 all the way to the water
//!
//! [guidance]                        # optional; default law = "none" (constant bank)
//! law = "predictor-corrector"
//! target = { downrange_km = 3000.0, crossrange_km = 0.0 }
//!
//! [output]                          # optional
//! batch_size = 4096                 # cases per batch and per Parquet part, 1 ..= 1000000
//!                                   # (at most 1000000 batches)
//! trajectories = { every = 0, best = true, interval_s = 1.0 }   # optional
//! ```
//!
//! # Keys
//!
//! ## Top level
//!
//! * `name` (required): the campaign's name, 1 to 128 characters from `A-Z a-z 0-9 . _ -`,
//!   starting with a letter or digit ([`check_name`], the rule of every name that becomes a
//!   file name: vehicles and missions too); it names the output directory.
//! * `description` (optional): free text, kept with the outputs and printed by the commands,
//!   so control characters other than line feed and tab are refused ([`check_text`]).
//! * `seed` (required): a non-negative integer. Every random draw of the campaign (sampling
//!   designs and dispersions) is a function of the seed and the case, so the same spec gives
//!   the same cases. (TOML itself only guarantees integers up to 2^63 − 1; larger seeds are
//!   read, but other TOML tools may refuse them.)
//! * `vehicles` (required): the vehicles to fly, by name, in order: the built-in vehicles
//!   `"sphere-cone-45"`, `"sphere-cone-60"` and `"truncated-sphere"` (see
//!   [`builtin`](crate::physics::vehicle::builtin)) or names defined with `[[vehicle]]`. Each
//!   vehicle flies every design point.
//!
//! ## `[[vehicle]]`
//!
//! One table per user-defined vehicle, with the fields of
//! [`VehicleDef`]: `name`, `shape` (`"sphere-cone"`,
//! `"truncated-sphere"` or `"custom"`) and the shape's parameters, or `base = "<built-in>"`
//! to start from a built-in vehicle and override some fields; optional `mass_kg`, `cp_max`
//! and `[vehicle.parachutes.drogue]` / `[vehicle.parachutes.main]` overrides (`count`, `c_d`,
//! `area_m2` or `area_each_m2`, `deploy_mach`, `fill_time_s`, and the deploy envelope the
//! canopy is qualified for, `max_deploy_mach` and `max_deploy_q_pa`: each row's
//! `drogue_in_envelope` says whether its drogue deployed inside it). A user-defined
//! vehicle needs a name of its own (not a built-in's, not another `[[vehicle]]`'s), so
//! `base = "sphere-cone-45"` comes with e.g. `name = "light-45"`. Definitions are validated
//! even if `vehicles` does not list them. Names follow [`check_name`], and `mass_kg` is at most
//! [`MAX_MASS_KG`]. Errors name the field inside the table, e.g.
//! `vehicle[0].half_angle_deg` or `vehicle[1].parachutes.main.c_d`.
//!
//! ## `[entry]`
//!
//! The nominal entry interface, used by every case unless a factor varies the same quantity:
//! `altitude_km` (default 120, > 0, at most 1000), `velocity_m_s` (11000, > 0, at most
//! 100000), `heading_deg` (0, north from east), `latitude_deg` (0, strictly between −90 and
//! 90), `longitude_deg` (0) and `bank_deg` (0). Altitude is converted to metres; angles stay
//! in degrees as given in [`NominalEntry`] and in the rows, and what is flown is reduced modulo
//! 360° first (exactly, so `longitude_deg = 1e17` flies at 280°). A quantity is given either here or in
//! `[factors]`, not in both; the flight-path angle and the angle of attack are factors only.
//!
//! ## `[design]`
//!
//! * `kind = "grid"`: the full factorial of every factor's levels; its size per vehicle is
//!   the product of the level counts. `samples` is refused.
//! * `kind = "monte-carlo"`: `samples` independent draws per vehicle.
//! * `kind = "latin-hypercube"`: `samples` stratified draws, one per stratum of every factor.
//! * `kind = "sobol"`: the first `samples` points (at most 2^32) of a scrambled Sobol
//!   sequence.
//!
//! `samples` (an integer from 1 to [`MAX_TOTAL_CASES`]) is required for the three sampling
//! kinds. Every vehicle flies the same design points; the campaign (vehicles × samples, or ×
//! the grid's points) may have at most [`MAX_TOTAL_CASES`] = 1e10 cases.
//!
//! ## `[factors]`
//!
//! The case inputs that vary over the design, each in the unit of its name: `alpha_deg`
//! (angle of attack) and `gamma_deg` (entry flight-path angle, negative below the horizon)
//! are required; `bank_deg`, `velocity_m_s`, `altitude_km`, `heading_deg`, `latitude_deg`,
//! `longitude_deg` and `mass_kg` (replacing the vehicle's mass) are optional, and so are
//! `target_downrange_km` (0, 20000] and `target_crossrange_km` [−5000, 5000] of guided
//! campaigns (see `[guidance]`). Factors keep
//! these units in the model (see [`FactorName`]) and are stored in the order of
//! [`FactorName::ALL`], whatever the order in the file. Each factor is one of:
//!
//! | form | example | grid | sampling |
//! |---|---|---|---|
//! | fixed value | `bank_deg = 0.0` | yes | yes |
//! | list of values | `gamma_deg = [-7.0, -6.5]` | the levels | equally likely choices |
//! | grid range | `{ start = -10.0, stop = 0.0, count = 40 }` | `count` levels, both ends included | no: use `"uniform"` |
//! | distribution | `{ distribution = "uniform", min = -10.0, max = 0.0 }` | no | drawn per design point |
//!
//! A grid range needs `start ≤ stop` and `count ≥ 1`; `start == stop` only with
//! `count = 1`, and `count = 1` only with `start == stop`. A list has at most
//! [`MAX_LIST_LEN`] values.
//!
//! Every value a factor can take must be physical (see [Domains](#domains-and-bounds)):
//! `alpha_deg`, `gamma_deg` and `latitude_deg` strictly between −90 and 90 degrees;
//! `velocity_m_s` in (0, 100000], `altitude_km` in (0, 1000], `mass_kg` in (0, 1e6];
//! `bank_deg`, `heading_deg` and `longitude_deg` any finite value. This is checked on fixed
//! values, on every list value, on both ends of a grid range, on the bounds of `uniform` and
//! `truncated-normal`, and on mean ± [`Z_MAX`]·sd of a `normal`.
//!
//! ## Distributions
//!
//! | `distribution` | keys | notes |
//! |---|---|---|
//! | `"uniform"` | `min`, `max` | `min < max` |
//! | `"normal"` | `mean`, `sd` | `sd > 0` |
//! | `"truncated-normal"` | `mean`, `sd`, `min`, `max` | `sd > 0`, `min < max`; renormalised to `[min, max]`, not clipped; the mean may lie outside the bounds |
//!
//! In `[factors]` the `mean` is required; in `[dispersions]` it defaults to 0. A normal draws
//! only from mean ± [`Z_MAX`]·sd (8.3 sd): the uniforms behind every draw lie in
//! [2⁻⁵³, 1 − 2⁻⁵³], where |Φ⁻¹| ≤ 8.2096, and the samplers limit z to ±8.3 besides, so
//! that range is what validation checks.
//!
//! ## `[dispersions]`
//!
//! Per-case random departures from the case's design values, drawn independently for every
//! case (also in a grid design). Each key is a distribution table, except
//! `density_profile`:
//!
//! * `density_scale_pct`: the whole density profile scaled by (1 + x/100);
//! * `density_profile`: an altitude-correlated perturbation of ln ρ, a first-order
//!   Gauss–Markov process in altitude. `sigma_pct` is a table of `[altitude_km, sigma_pct]`
//!   rows (1σ of ln ρ in percent, linearly interpolated, held beyond the ends), sorted by
//!   strictly increasing altitude ≥ 0 with every sigma ≥ 0; `correlation_km` (> 0) is the
//!   correlation length. The process is drawn at nodes every 2 km (the `density_perturbation`
//!   column) and the density factor exp(δ) is filled between them by a C1 cubic
//!   ([`DispersedAtmosphere`](crate::physics::density::DispersedAtmosphere)). Either key may be
//!   left out to take its default:
//!   `[[0, 1], [20, 2], [50, 4], [80, 8], [120, 15]]` and 10 km
//!   ([`gauss_markov::DEFAULT_SIGMA_PCT`](crate::campaign::sampling::gauss_markov::DEFAULT_SIGMA_PCT),
//!   representative magnitudes, not Earth-GRAM output). `density_profile = true` takes both
//!   defaults, `false` is the same as leaving the key out;
//! * `mass_pct`, `cd_pct`, `cl_pct`, `parachute_cd_pct`: percent departures of the mass, the
//!   drag and lift coefficients and the parachutes' drag coefficient;
//! * `gamma_deg`, `velocity_m_s`, `heading_deg`: additive, in the unit of the name;
//! * `correlation = [["cd_pct", "cl_pct", 0.8], …]`: correlated scalar dispersions, by a
//!   Gaussian copula ([`copula`](crate::campaign::sampling::copula)): each keeps the marginal
//!   its table gives, and the normal scores Φ⁻¹(F(x)) of the named ones have these
//!   correlations (pairs not named: 0). Each name must be a dispersion given in this table,
//!   each pair given once, each correlation in [−1, 1], and the matrix positive definite (a
//!   matrix that is not is refused with its smallest eigenvalue and the factor by which
//!   scaling every correlation would make it valid). Dispersions outside the matrix, and the
//!   first of those in it (in the order above), draw exactly what they draw independently.
//!
//! What each may draw: `density_scale_pct`, `mass_pct`, `cd_pct` and `parachute_cd_pct` in
//! (−100, 1000] % (a factor in (0, 11]); `cl_pct` in [−1000, 1000] %; `gamma_deg`,
//! `velocity_m_s` and `heading_deg` such that the flown value, design value plus draw, stays
//! in its domain for every design value: γ strictly between −90 and 90 degrees, V in
//! (0, 100000] m/s, the heading finite. `sigma_pct` of the density profile is at most
//! [`MAX_SIGMA_PCT`] = 100 %, which keeps its density factor within e^±110.
//!
//! ## `[integrator]`
//!
//! `method = "adaptive"` (the default: Dormand–Prince 5(4) with error control) takes `rtol`
//! (0 < rtol < 1, default 3e-7); `method = "rk4"` (the paper's fixed-step RK4) takes `dt_s`
//! (0 < dt_s ≤ [`MAX_RK4_DT_S`] = 0.5 s, default 0.1; from about 1.5 s RK4 goes unstable
//! under the parachutes and turns landed cases into skip-outs). A key of the other method is
//! refused as not applicable.
//!
//! ## `[limits]` and `[physics]`
//!
//! `g_limit` (> 0, default 9), `max_time_s` (> 0, default 7200) and `skip_out_altitude_km`
//! (default 200, converted to metres), which must be above the entry altitude: the `[entry]`
//! value, or the largest value of an `altitude_km` factor. `rotating_earth` (default true)
//! and `heating_k` (> 0 and at most [`MAX_HEATING_K`] = 1e-2, default the Sutton–Graves
//! constant for Earth, 1.74153e-4 SI), and
//! `descent`: `"quasi-steady"` (default; the terminal descent under the open mains as a
//! quasi-steady model, see `kernel::descent`) or `"full"`.
//! Anything not given keeps [`KernelSettings::default`](crate::kernel::KernelSettings).
//!
//! ## `[guidance]`
//!
//! `law`: `"none"` (default: every case flies its constant bank, and no other guidance key
//! or target factor may be given), `"predictor-corrector"`, `"apollo"` or `"terminal-point"`,
//! or a list of guiding laws (`["predictor-corrector", "apollo"]`: each flies every case, with
//! the same draws; at most [`MAX_TERMINAL_POINT_DESIGN_POINTS`] design points with the
//! terminal-point law, each its own reference). A
//! guiding law needs a target: `target =
//! { downrange_km, crossrange_km }` (along the great circle leaving each design point's entry
//! on its heading, then to its right; crossrange default 0; either may instead be a factor,
//! not both) or `target = { latitude_deg, longitude_deg }` (latitude in [−90, 90]). The law's
//! parameters (the cycle, the activation load, the deadbands, the estimator gain, the load
//! limiter's share of `[limits] g_limit`, the lateral reserve, the path limits, the truth
//! actuator's rate and acceleration, …) are the rows of the settings table
//! [`SETTINGS`](crate::guidance::options::SETTINGS), each with its key, range and default
//! (listed in `docs/guidance.md`, which a test keeps in step with the table); the deadband at
//! the end speed may not be wider than the one at entry speed. A mission spec's `[guidance]`
//! is the same section, for its entry (an
//! along-track target is laid out from the entry interface the mission reaches). See
//! `docs/guidance.md`. A mission flies one law.
//!
//! ## `[output]`
//!
//! `batch_size` (1 ..= 1 000 000, default 4096): cases per batch, the unit of parallel work,
//! of checkpointing and of a Parquet part file; a campaign has at most [`MAX_BATCHES`] =
//! 1 000 000 batches (raise `batch_size` for more than 4.1e9 cases). `trajectories` keeps
//! time histories:
//! `every` (keep every k-th case by case id; 0 = none, the default), `best` (re-fly and keep
//! the best survivable case of each vehicle; default false) and `interval_s` (the spacing
//! of the samples in flight time, 0.01 ..= 1e6 s, default 1 s: samples at 0, Δ, 2Δ, … from
//! the integrator's dense output, plus each canopy deploy and the last point). A
//! `trajectories` table that keeps nothing is the same as none. A batch holds its histories
//! until its part file is written, so a spec whose batch would hold more than 4 GiB of them
//! (kept cases × min(max_time_s, 3000 s) / interval_s samples × 240 B) is refused, with the
//! estimate.
//!
//! # Domains and bounds
//!
//! One rule for every factor and dispersion: **a spec whose distributions can draw a value
//! outside the quantity's physical domain is refused** at validation, before any case runs;
//! nothing is clamped or redrawn. A value "can be drawn" if it lies in the support as sampled
//! ([`support`](crate::campaign::sampling::dist::support)): the bounds of a uniform or
//! truncated normal, mean ± [`Z_MAX`]·sd of a normal; a dispersion that is added to or scales
//! a design value is checked on the flown value, for the lowest and the highest design value.
//! The error names the parameter to change and what would fit: a smaller sd, or
//! `truncated-normal` or `uniform` bounds inside the allowed range. So every case is physical
//! by construction, and every drawn and flown number is finite.
//!
//! Upper bounds are physical, and keep every derived number finite:
//!
//! | bound | value | why |
//! |---|---|---|
//! | [`MAX_VELOCITY_M_S`] | 100 km/s | above any solar-system entry (meteoroids: 72 km/s at most) |
//! | [`MAX_ALTITUDE_KM`] | 1000 km | the air there is 3e-15 of sea level |
//! | [`MAX_MASS_KG`] | 1e6 kg | ten times the heaviest vehicle ever to enter |
//! | [`MAX_DISPERSION_PCT`] | 1000 % | eleven times the nominal |
//! | [`MAX_SIGMA_PCT`] | 100 % | 1σ of ln ρ = 1, a factor e |
//! | [`MAX_HEATING_K`] | 1e-2 SI | Sutton–Graves constants are of order 1e-4 |
//!
//! Sizes, all checked with overflow-safe arithmetic and refused with the field named:
//! [`MAX_TOTAL_CASES`] = 1e10 cases per campaign (also the cap of `samples` and of a grid's
//! points per vehicle), [`MAX_BATCHES`] = 1e6 part files (and so at most [`MAX_SHARDS`]
//! shards), [`MAX_BATCH_SIZE`] = 1e6 cases per part, [`MAX_LIST_LEN`] = 1e5 values per list,
//! [`MAX_VEHICLES`] vehicles.
//!
//! The spec file itself ([`read_spec_file`], also used for mission specs) must be a regular
//! file (a FIFO, a directory or a device such as `/dev/zero` is refused before it is read),
//! at most [`MAX_SPEC_BYTES`] = 1 MiB (no more than that is ever read) and UTF-8 (the error
//! gives the line, column and byte of the first bad byte).
//!
//! # General rules
//!
//! * Unknown keys are errors everywhere (with a suggestion for a likely misspelling), as are
//!   values of the wrong type. Where a number is expected, an integer will do (`120` or
//!   `120.0`); numbers must be finite (`inf` and `nan` are refused). Counts (`seed`,
//!   `samples`, `count`, `batch_size`, `every`) must be integers.
//! * Errors read `file:line:column: `field`: message`, e.g.
//!   `campaigns/x.toml:12:5: `factors.alpha_deg.count`: must be at least 1, got 0`. The
//!   location is the offending key or value; for something missing, the table it is missing
//!   from (line 1 for the top level). The first error found is reported. User text quoted in
//!   a message has its control characters escaped ([`printable`]).
//! * [`CampaignSpec::spec_hash`] identifies what a spec means: comments, layout, key order,
//!   the description and the name do not change it, any value that reaches the run does.
//!   Outputs record it, so a changed spec is recognised.

mod document;
mod file;
pub mod limits;
pub mod model;
mod names;
mod parse;
pub mod raw;
mod vehicle;

pub use document::{
    backticked, fields_of, quoted, suggestion, table, tables, Document, OneOrMany, SpecError,
    Vocabulary,
};
pub use file::{line_column, read_data_file, read_spec_file};
pub use limits::*;
pub use model::*;
pub use names::{check_name, check_text, printable, NAME_ALPHABET};
pub use parse::{check_guidance, load_spec, parse_spec, CampaignWords};
pub use vehicle::{ParachuteStageDef, ParachutesDef, VehicleDef, VehicleError};
