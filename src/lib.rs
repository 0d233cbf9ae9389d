//! `reentry`: batch Monte Carlo of atmospheric entry for a lunar-return capsule.
//!
//! Layers, each depending only on those above it in this list:
//! - [`physics`]: atmosphere, aerodynamics, heating, vehicles (pure functions of state);
//! - [`dynamics`]: equations of motion built from the physics;
//! - [`integrate`]: propagators with dense output and event location, for any dynamics;
//! - [`kernel`]: one entry case, phase by phase, to its results;
//! - [`campaign`], [`mission`]: specs expanded into cases and flown, in memory;
//! - [`store`]: the output directories: atomic, journalled, verified parts and their readers;
//! - [`output`]: reports and figures from a verified store;
//! - [`cli`]: the `reentry` command.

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
