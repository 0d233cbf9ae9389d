//! Equations of motion.

pub mod cislunar;
pub mod entry;
