//! Equations of motion.

pub mod bank;
pub mod cislunar;
pub mod entry;
