//! Equations of motion.

pub mod entry;
