//! The engine's Criterion benchmarks (`kernel.rs`, `runner.rs`), a workspace member of their
//! own so that criterion stays out of the test build: `cargo bench -p reentry-bench`.
