//! `reentry`: batch Monte Carlo of atmospheric entry for a lunar-return capsule.
//!
//! Layers, each depending only on those above it in this list:
//! - [`named`], [`exit`]: the spelling of named enums and the documented exit codes, used
//!   by every layer;
//! - [`physics`]: atmosphere, aerodynamics, heating, vehicles, great-circle geometry (pure
//!   functions of state);
//! - [`integrate`]: propagators with dense output, event location, and the one driver that
//!   flies every flight ([`integrate::driver`]: events, control updates, sinks); generic over
//!   the system, so it knows no physics;
//! - [`dynamics`]: equations of motion built from the physics, as [`integrate::OdeSystem`]s;
//! - [`kernel`]: one entry case, phase by phase, to its results, its bank commanded by a
//!   guidance law through [`kernel::control::BankControl`] when it is guided;
//! - [`guidance`]: closed-loop bank guidance (the predictor-corrector), with its onboard
//!   models, flown by the kernel;
//! - [`campaign`], [`mission`]: specs expanded into cases and flown, in memory (the mission
//!   reads its spec with the campaign spec's file guards and name rules), and one case from
//!   its options ([`campaign::single`]: `reentry case` and the Python module's `fly` and
//!   `fly_many`, assembled and flown as campaign cases are);
//! - [`store`]: the output directories: atomic, journalled, verified parts and their readers;
//! - [`output`]: reports and figures from a verified store.
//!
//! Over the library, outside it: the `reentry` command (the binary, `src/main.rs` and
//! `src/cli/`, the only user of clap, anyhow and indicatif; built with the default `cli`
//! feature) and `python/` (the Python module, PyO3 bindings over the same layers). The order
//! is enforced by `tests/suite/layers.rs`.
//!
//! Errors: one typed error per layer, each with an `exit_code()` (`SpecError` for campaign and
//! mission specs alike, `CaseError` for one case's options, `MissionError`, the
//! runner's `RunError`, the integrators' `IntegrationError`, `StoreError`, `OutputError`). Their messages are whole (what was being
//! done, then why), so printing one never loses its cause. The messages name no front-end's
//! options: where the user can do something about an error, the error says what as data
//! ([`store::error::Remedy`]) and each front-end words it. `anyhow` is used only by the
//! command line, which maps an error to its code in one place (`cli::exit_code`).

// First: the macro it defines is used by the modules below.
#[macro_use]
pub mod named;

pub mod exit;

pub mod campaign;
pub mod dynamics;
pub mod guidance;
pub mod integrate;
pub mod kernel;
pub mod mission;
pub mod output;
pub mod physics;
pub mod store;
