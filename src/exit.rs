//! The documented exit codes (README, "Exit codes"), in one place below every layer: each
//! layer's error type maps its conditions to these, and the CLI returns them.

/// Success.
pub const OK: i32 = 0;
/// A run-time failure (I/O, a search that does not converge, …).
pub const FAILURE: i32 = 1;
/// Bad input: a flag, a spec or a file it names, a directory that is not what it must be,
/// a lock held.
pub const USAGE: i32 = 2;
/// The work ran but some of it did not succeed: cases ended `failed` (`run`), the capsule did
/// not land (`mission`).
pub const NOT_ALL_SUCCEEDED: i32 = 3;
/// `status`: the campaign is incomplete or holds files out of place.
pub const INCOMPLETE: i32 = 4;
