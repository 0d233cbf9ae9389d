//! Deterministic random numbers and sampling designs for campaigns.
//!
//! * [`rng`] — keyed generators and uniforms: purposes are hashed labels.
//! * [`dist`] — Φ, Φ⁻¹ and the inverse CDF / draw of each spec `Distribution`.
//! * [`sobol`] — Sobol' points (Joe & Kuo directions), plain and Owen-scrambled.
//! * [`lhs`] — Latin-hypercube strata through a keyed bijection, no stored permutations.
//! * [`gauss_markov`] — altitude-correlated ln-density perturbation profiles.
//!
//! Determinism contract: every draw is a pure function of (master seed, key, purpose
//! [, dimension]) — `key` normally the case id — computed by random access with no
//! state carried between cases, no allocation and O(1) memory in the number of cases,
//! so results do not depend on thread count or batch order. The integer parts (hashes,
//! generators, Sobol' digits, permutations) are bit-exact on every platform; the float
//! transforms use IEEE arithmetic plus std's `exp`/`ln` family, so across different
//! libms they may differ in the last bit.

pub mod copula;
pub mod dist;
pub mod gauss_markov;
pub mod lhs;
pub mod rng;
pub mod sobol;
