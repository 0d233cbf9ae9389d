//! The integration tests, as one binary: one link instead of one per file, and one process
//! whose test threads share both cores. Each module is one former test file; run a part with
//! a filter, e.g. `cargo test --release --test suite -- kernel::`.

mod common;

mod apollo;
mod atmosphere;
mod campaign;
mod corruption;
mod descent;
mod ephemeris;
mod exit_codes;
mod guidance;
mod heating;
mod interop;
mod kernel;
mod layers;
mod lunar;
mod mission_spec_errors;
mod output;
mod plot_report;
mod sampling;
mod spec_errors;
mod spec_properties;
mod status;
mod vehicles;
