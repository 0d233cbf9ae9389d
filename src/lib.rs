//! `reentry`: batch Monte Carlo of atmospheric entry for a lunar-return capsule.
//!
//! Layers, each depending only on those above it in this list:
//! - [`physics`]: atmosphere, aerodynamics, heating, vehicles (pure functions of state);
//! - [`dynamics`]: equations of motion built from the physics;
//! - [`integrate`]: propagators with dense output and event location, for any dynamics;
//! - [`kernel`]: one entry case, phase by phase, to its results;
//! - [`cli`]: the `reentry` command.

pub mod campaign;
pub mod cli;
pub mod dynamics;
pub mod integrate;
pub mod kernel;
pub mod mission;
pub mod output;
pub mod physics;
