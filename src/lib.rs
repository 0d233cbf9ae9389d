//! `reentry`: batch Monte Carlo of atmospheric entry for a lunar-return capsule.
//!
//! Layers, each depending only on those above it in this list:
//! - [`named`], [`exit`]: the spelling of named enums and the documented exit codes, used
//!   by every layer;
//! - [`physics`]: atmosphere, aerodynamics, heating, vehicles (pure functions of state);
//! - [`dynamics`]: equations of motion built from the physics;
//! - [`integrate`]: propagators with dense output, event location, and the one driver that
//!   flies every flight ([`integrate::driver`]: events, control updates, sinks);
//! - [`kernel`]: one entry case, phase by phase, to its results;
//! - [`campaign`], [`mission`]: specs expanded into cases and flown, in memory (the mission
//!   reads its spec with the campaign spec's file guards and name rules);
//! - [`store`]: the output directories: atomic, journalled, verified parts and their readers;
//! - [`output`]: reports and figures from a verified store;
//! - [`cli`]: the `reentry` command.
//!
//! Errors: typed, one type per concern, with an `exit_code()` where a command meets it
//! (`SpecError`, `MissionError`, `StoreError`; the runner's `RunError`, the integrators'
//! `IntegrationError`); the CLI maps the root cause of an error to its code in one place
//! (`cli::exit_code`). The layers up to `campaign` and `mission` use no `anyhow`; `store` and
//! `output` still carry `anyhow` context inside, with a `StoreError` at the root of every
//! condition that has its own exit code.

// First: the macro it defines is used by the modules below.
#[macro_use]
pub mod named;

pub mod exit;

pub mod campaign;
pub mod cli;
pub mod dynamics;
pub mod integrate;
pub mod kernel;
pub mod mission;
pub mod output;
pub mod physics;
pub mod store;
