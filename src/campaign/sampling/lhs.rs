//! Latin hypercube coordinates by random access.
//!
//! A Latin hypercube of `n` samples gives, in every dimension, exactly one sample to
//! each of the `n` equal strata of [0, 1). The usual construction stores one random
//! permutation of 0..n per dimension; here the permutation is a keyed bijection
//! evaluated on the fly ([`permute`]), so case `i` finds its stratum in O(1) time and
//! memory without anything shared between cases.

use super::rng;

const PERMUTATION_PURPOSE: u64 = rng::purpose("lhs.permutation");
const JITTER_PURPOSE: u64 = rng::purpose("lhs.jitter");

/// The largest double below 1.
const ONE_BELOW: f64 = 1.0 - f64::EPSILON / 2.0;

/// A keyed pseudo-random bijection of [0, n): `permute(·, n, key)` maps 0..n onto
/// 0..n, a different permutation for each key.
///
/// Construction: a 4-round balanced Feistel network (round function: SplitMix64
/// finaliser of the half-block and a round key) on the smallest even number of bits
/// whose range covers n — at most 4n values — made into a permutation of [0, n) by
/// cycle walking (re-apply until the value falls below n; it must, since the cycle
/// through `index` returns to `index`). Expected < 4 network evaluations per call.
///
/// # Panics
/// If `index >= n`.
pub fn permute(index: u64, n: u64, key: u64) -> u64 {
    assert!(index < n, "permute: index {index} outside [0, {n})");
    if n == 1 {
        return 0;
    }
    let bits = 64 - (n - 1).leading_zeros(); // 2^bits >= n, 1 <= bits <= 64
    let half = bits.div_ceil(2); // 1..=32
    let mask = (1u64 << half) - 1;
    let keys = [
        rng::mix64(key ^ 0x6a09_e667_f3bc_c908),
        rng::mix64(key ^ 0xbb67_ae85_84ca_a73b),
        rng::mix64(key ^ 0x3c6e_f372_fe94_f82b),
        rng::mix64(key ^ 0xa54f_f53a_5f1d_36f1),
    ];
    let mut x = index;
    loop {
        let mut left = x >> half;
        let mut right = x & mask;
        for k in keys {
            let f = rng::mix64(right ^ k) & mask;
            (left, right) = (right, left ^ f);
        }
        x = (left << half) | right;
        if x < n {
            return x;
        }
    }
}

/// The Latin-hypercube coordinate, in [0, 1), of sample `index` of `n` in dimension
/// `dim`: `(stratum + jitter) / n` with
///
/// * `stratum = permute(index, n, rng::hash(seed, 0, purpose("lhs.permutation"), dim))`,
/// * `jitter = rng::unit(seed, index, purpose("lhs.jitter"), dim)`.
///
/// For fixed (n, dim, seed) the `n` samples occupy the `n` strata once each; different
/// dimensions (and seeds) use independent permutations and jitters. Fold anything else
/// that should change the design (e.g. the vehicle) into `seed`.
///
/// # Panics
/// If `index >= n`.
pub fn lhs_unit(index: u64, n: u64, dim: u64, seed: u64) -> f64 {
    let key = rng::hash(seed, 0, PERMUTATION_PURPOSE, dim);
    let stratum = permute(index, n, key);
    let jitter = rng::unit(seed, index, JITTER_PURPOSE, dim);
    ((stratum as f64 + jitter) / n as f64).min(ONE_BELOW)
}
