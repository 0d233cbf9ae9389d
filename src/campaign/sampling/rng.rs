//! Keyed random numbers: one independent generator, or one uniform, per
//! (master seed, key, purpose[, dimension]).
//!
//! * `seed` is the campaign's master seed.
//! * `key` says *which* unit of work the numbers belong to, normally the case id.
//! * `purpose` says *what* they are for, as a stable label hashed by [`purpose`]
//!   (e.g. `purpose("dispersion.mass_pct")`), so adding a new dispersed quantity never
//!   shifts the numbers drawn for the existing ones.
//!
//! Nothing here holds state between calls, so a case draws the same numbers whichever
//! thread runs it, in whatever order, on whatever platform.

use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;

/// 2^64 / φ, the Weyl increment of SplitMix64.
const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// Distinct odd multipliers that separate the roles of the hashed words, so that
/// e.g. (key = 1, dim = 2) and (key = 2, dim = 1) hash differently.
const K_SEED: u64 = 0xd1b5_4a32_d192_ed03;
const K_KEY: u64 = 0xaef1_7502_108e_f2d9;
const K_PURPOSE: u64 = 0xf135_7aea_2e62_a9c5;
const K_DIM: u64 = 0xc2b2_ae3d_27d4_eb4f;

/// FNV-1a (64-bit) of `name`: the stable numeric label of a purpose.
///
/// Being a `const fn`, purposes can be named constants:
/// `const MASS: u64 = purpose("dispersion.mass_pct");`.
pub const fn purpose(name: &str) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let bytes = name.as_bytes();
    let mut h = OFFSET;
    let mut i = 0;
    while i < bytes.len() {
        h ^= bytes[i] as u64;
        h = h.wrapping_mul(PRIME);
        i += 1;
    }
    h
}

/// The SplitMix64 output function (Stafford's "Mix13" finaliser): a bijection of u64
/// with full avalanche, every output bit depending on every input bit.
#[inline]
pub const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Folds one word into a running hash. For a fixed `h` this is a bijection of `x`
/// (odd multiply, xor, add, bijective mix), so inputs that differ in the last word
/// never collide.
#[inline]
const fn absorb(h: u64, x: u64, k: u64) -> u64 {
    mix64((h ^ x.wrapping_mul(k)).wrapping_add(GOLDEN))
}

/// A 64-bit counter-based hash of (seed, key, purpose, dim): the raw bits behind
/// [`unit()`]. Pure function; use it when a keyed integer (e.g. a permutation key)
/// rather than a uniform is wanted.
#[inline]
pub const fn hash(seed: u64, key: u64, purpose: u64, dim: u64) -> u64 {
    let h = absorb(0, seed, K_SEED);
    let h = absorb(h, key, K_KEY);
    let h = absorb(h, purpose, K_PURPOSE);
    let h = absorb(h, dim, K_DIM);
    // One more round so that the last word is as well mixed as the others.
    mix64(h.wrapping_add(GOLDEN))
}

/// The top 53 bits of `bits` as a double in [0, 1): multiples of 2^-53, never 1.0.
#[inline]
pub(crate) fn bits_to_unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The top 52 bits of `bits` as a double in the open interval (0, 1): odd multiples of
/// 2^-53, from 2^-53 to 1 - 2^-53. For feeding inverse CDFs, which are infinite at 0.
#[inline]
pub fn bits_to_open_unit(bits: u64) -> f64 {
    ((bits >> 12) as f64 + 0.5) * (1.0 / (1u64 << 52) as f64)
}

/// One uniform in [0, 1) (53-bit resolution, never 1.0) as a pure function of
/// (seed, key, purpose, dim).
///
/// This is the cheap route for "one number per dimension" (e.g. Latin-hypercube
/// jitter): no generator is built. Different `dim` values of the same
/// (seed, key, purpose) are different hash inputs, hence decorrelated uniforms.
#[inline]
pub fn unit(seed: u64, key: u64, purpose: u64, dim: u64) -> f64 {
    bits_to_unit(hash(seed, key, purpose, dim))
}

/// The first uniform of [`stream`]`(seed, key, purpose)` in the open interval (0, 1): the one
/// [`dist::sample`](super::dist::sample) turns into that stream's first draw.
pub fn first_open_unit(seed: u64, key: u64, purpose: u64) -> f64 {
    use rand::Rng;
    bits_to_open_unit(stream(seed, key, purpose).next_u64())
}

/// An independent xoshiro256++ generator for (seed, key, purpose).
///
/// The 256-bit state is derived from the three 64-bit words with the SplitMix64
/// finaliser [`mix64`], as the xoshiro authors recommend for seeding (their generators
/// must not be seeded with correlated, low-entropy states; SplitMix64 output is
/// what they prescribe). The derivation is
///
/// ```text
/// a = mix(seed ⊕ c0)        b = mix(key ⊕ a ⊕ c1)     c = mix(purpose ⊕ b ⊕ c2)
/// d = mix(c ⊕ c3)
/// a' = a ⊕ mix(d ⊕ c4)      b' = b ⊕ mix(a' ⊕ c5)     c' = c ⊕ mix(b' ⊕ c6)
/// state = (a', b', c', d)
/// ```
///
/// Why the streams are independent:
/// * the map (seed, key, purpose) → state is injective (each step is invertible given
///   the later words, and `mix` is a bijection), so distinct inputs can never share a
///   state — unlike hashing the three words down to one 64-bit seed first, where the
///   birthday bound bites at ~2^32 streams;
/// * every state word depends on all three inputs through full-avalanche mixing, so
///   nearby inputs (case 41 vs 42) give unrelated starting points;
/// * those starting points sit at effectively random places on a cycle of length
///   2^256 − 1, so the chance that two of N streams drawing L numbers each overlap is
///   about N²L / 2^256 — nil for any campaign.
///
/// The generator is rand's `Xoshiro256PlusPlus`, whose output stream rand promises to
/// keep across versions (unlike `StdRng` / `SmallRng`).
pub fn stream(seed: u64, key: u64, purpose: u64) -> Xoshiro256PlusPlus {
    let a = mix64(seed ^ 0x243f_6a88_85a3_08d3);
    let b = mix64(key ^ a ^ 0x1319_8a2e_0370_7344);
    let c = mix64(purpose ^ b ^ 0xa409_3822_299f_31d0);
    let d = mix64(c ^ 0x082e_fa98_ec4e_6c89);
    let a = a ^ mix64(d ^ 0x4528_21e6_38d0_1377);
    let b = b ^ mix64(a ^ 0xbe54_66cf_34e9_0c6c);
    let c = c ^ mix64(b ^ 0xc0ac_29b7_c97c_50dd);
    let mut bytes = [0u8; 32];
    for (chunk, word) in bytes.chunks_exact_mut(8).zip([a, b, c, d]) {
        chunk.copy_from_slice(&word.to_le_bytes());
    }
    // An all-zero state (which xoshiro cannot use) is remapped by `from_seed` itself.
    Xoshiro256PlusPlus::from_seed(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_reference_values() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(purpose(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(purpose("a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(purpose("foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn unit_range() {
        assert_eq!(bits_to_unit(0), 0.0);
        assert!(bits_to_unit(u64::MAX) < 1.0);
        assert!(bits_to_open_unit(0) > 0.0);
        assert!(bits_to_open_unit(u64::MAX) < 1.0);
    }
}
