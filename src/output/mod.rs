//! Output layer.
