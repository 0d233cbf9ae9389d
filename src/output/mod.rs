//! Outputs read from a verified store: `reentry report` and the figures of `reentry plot`.
//!
//! - [`report`]: per-vehicle summary of a campaign's `cases` table, in one pass.
//! - [`plot`]: the paper's Figs. 8–10, the corridor and the dispersion figures, and Figs. 6, 7
//!   and 11 of a mission directory, all in one style.
//! - [`error`]: [`OutputError`], the store's errors and the drawing's.
//! - [`fonts`]: the font embedded in the binary, so figures draw on a headless machine.

pub mod error;
pub mod fonts;
pub mod guidance_report;
pub mod plot;
pub mod report;
pub mod study;

pub use error::OutputError;
