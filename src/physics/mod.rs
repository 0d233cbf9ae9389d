//! Physics layer: models of the air, the vehicle and the heating, as pure functions of state.

pub mod aero;
pub mod atmosphere;
pub mod constants;
pub mod density;
pub mod ephemeris;
pub mod geo;
pub mod gravity;
pub mod heating;
pub mod mass;
pub mod time;
pub mod trig;
pub mod vehicle;
