//! Sobol' points, plain and Owen-scrambled, by random access.
//!
//! * Direction numbers: S. Joe and F. Y. Kuo, file `new-joe-kuo-6.21201` ("Constructing
//!   Sobol sequences with better two-dimensional projections", SIAM J. Sci. Comput. 30
//!   (2008) 2635–2654), dimensions 1..=[`MAX_DIM`]. Dimension 1 is the van der Corput
//!   sequence (all m_i = 1); the table below holds (s, a, m_1..m_s) for dimensions 2..
//! * Resolution: 32 bits, so at most 2^32 points per dimension.
//! * Order: natural (not Gray-code): point `i` is the XOR of the direction numbers
//!   v_k of the set bits k of `i`. The first 2^m points are the same set in both
//!   orders; natural order makes `i → x_i` a pure function of `i`.
//! * `dim` is 0-based: `dim = 0` is Joe & Kuo's dimension 1.
//!
//! Scrambling ([`scrambled`]) is Owen's nested uniform scrambling realised by hashing
//! (Laine & Karras 2011; B. Burley, "Practical Hash-based Owen Scrambling", JCGT 9(4),
//! 2020): reverse the bits, apply a permutation in which each bit may only be flipped
//! as a function of the bits below it, reverse back. In the original bit order that
//! flips every binary digit of the coordinate as a function of the digits before it,
//! which is exactly a nested (Owen) scramble, so every (t, m, s)-net property of the
//! plain points is kept. The hash's operations are Laine–Karras type (add a key,
//! multiply by an odd key, `x ^= x·even`), with N. Vegdahl's 2021 constants. The
//! index is **not** shuffled (Burley's optional "Owen-scrambled index"): point `i` of
//! the scrambled sequence is the scramble of plain point `i`, so every prefix keeps the
//! plain sequence's balance, and the first 2^m points form a net for every m.

use super::rng;

/// Number of dimensions available (Joe & Kuo dimensions 1..=32).
pub const MAX_DIM: usize = 32;

/// Number of points available per dimension (32-bit resolution).
pub(crate) const MAX_POINTS: u64 = 1 << 32;

/// Joe & Kuo, new-joe-kuo-6.21201, dimensions 2..=32: (s, a, m_1..m_s), where s is the
/// degree of the primitive polynomial, a encodes its inner coefficients and m_i are
/// the initial direction integers.
const JOE_KUO: [(usize, u32, [u32; 7]); MAX_DIM - 1] = [
    (1, 0, [1, 0, 0, 0, 0, 0, 0]),      // d = 2
    (2, 1, [1, 3, 0, 0, 0, 0, 0]),      // 3
    (3, 1, [1, 3, 1, 0, 0, 0, 0]),      // 4
    (3, 2, [1, 1, 1, 0, 0, 0, 0]),      // 5
    (4, 1, [1, 1, 3, 3, 0, 0, 0]),      // 6
    (4, 4, [1, 3, 5, 13, 0, 0, 0]),     // 7
    (5, 2, [1, 1, 5, 5, 17, 0, 0]),     // 8
    (5, 4, [1, 1, 5, 5, 5, 0, 0]),      // 9
    (5, 7, [1, 1, 7, 11, 19, 0, 0]),    // 10
    (5, 11, [1, 1, 5, 1, 1, 0, 0]),     // 11
    (5, 13, [1, 1, 1, 3, 11, 0, 0]),    // 12
    (5, 14, [1, 3, 5, 5, 31, 0, 0]),    // 13
    (6, 1, [1, 3, 3, 9, 7, 49, 0]),     // 14
    (6, 13, [1, 1, 1, 15, 21, 21, 0]),  // 15
    (6, 16, [1, 3, 1, 13, 27, 49, 0]),  // 16
    (6, 19, [1, 1, 1, 15, 7, 5, 0]),    // 17
    (6, 22, [1, 3, 1, 15, 13, 25, 0]),  // 18
    (6, 25, [1, 1, 5, 5, 19, 61, 0]),   // 19
    (7, 1, [1, 3, 7, 11, 23, 15, 103]), // 20
    (7, 4, [1, 3, 7, 13, 13, 15, 69]),  // 21
    (7, 7, [1, 1, 3, 13, 7, 35, 63]),   // 22
    (7, 8, [1, 3, 5, 9, 1, 25, 53]),    // 23
    (7, 14, [1, 3, 1, 13, 9, 35, 107]), // 24
    (7, 19, [1, 3, 1, 5, 27, 61, 31]),  // 25
    (7, 21, [1, 1, 5, 11, 19, 41, 61]), // 26
    (7, 28, [1, 3, 5, 3, 3, 13, 69]),   // 27
    (7, 31, [1, 1, 7, 13, 1, 19, 1]),   // 28
    (7, 32, [1, 3, 7, 5, 13, 19, 59]),  // 29
    (7, 37, [1, 1, 3, 9, 25, 29, 41]),  // 30
    (7, 41, [1, 3, 5, 13, 23, 1, 55]),  // 31
    (7, 42, [1, 3, 7, 3, 13, 59, 17]),  // 32
];

/// Direction numbers v_k = m_k / 2^k as 32-bit fixed point (bit 31 = 1/2), k = 1..=32,
/// stored 0-based. For k > s the m_k follow Bratley & Fox's recurrence
/// v_k = v_{k−s} ⊕ (v_{k−s} >> s) ⊕ a_1 v_{k−1} ⊕ … ⊕ a_{s−1} v_{k−s+1}.
const fn direction_numbers() -> [[u32; 32]; MAX_DIM] {
    let mut v = [[0u32; 32]; MAX_DIM];
    let mut k = 0;
    while k < 32 {
        v[0][k] = 1 << (31 - k);
        k += 1;
    }
    let mut d = 1;
    while d < MAX_DIM {
        let (s, a, m) = JOE_KUO[d - 1];
        let mut k = 0;
        while k < 32 {
            if k < s {
                v[d][k] = m[k] << (31 - k);
            } else {
                let mut x = v[d][k - s] ^ (v[d][k - s] >> s);
                let mut j = 1;
                while j < s {
                    if (a >> (s - 1 - j)) & 1 == 1 {
                        x ^= v[d][k - j];
                    }
                    j += 1;
                }
                v[d][k] = x;
            }
            k += 1;
        }
        d += 1;
    }
    v
}

static DIRECTIONS: [[u32; 32]; MAX_DIM] = direction_numbers();

const SCRAMBLE_PURPOSE: u64 = rng::purpose("sobol.owen_scramble");
const LOW_BITS_PURPOSE: u64 = rng::purpose("sobol.owen_scramble.low_bits");

/// 2^-32 and 2^-53.
const INV_2_32: f64 = 1.0 / (1u64 << 32) as f64;
const INV_2_53: f64 = 1.0 / (1u64 << 53) as f64;

/// The 32-bit fixed-point Sobol' coordinate of point `index` in dimension `dim`.
///
/// # Panics
/// If `dim >= MAX_DIM` or `index >= MAX_POINTS`.
#[inline]
pub(crate) fn sobol_bits(index: u64, dim: usize) -> u32 {
    assert!(dim < MAX_DIM, "Sobol' dimension {dim} >= {MAX_DIM}");
    assert!(index < MAX_POINTS, "Sobol' index {index} >= 2^32");
    let v = &DIRECTIONS[dim];
    let mut i = index;
    let mut x = 0u32;
    while i != 0 {
        x ^= v[i.trailing_zeros() as usize];
        i &= i - 1;
    }
    x
}

/// Point `index` (natural order, from 0) of the plain Sobol' sequence in dimension
/// `dim` (0-based), in [0, 1). Point 0 is 0 in every dimension.
///
/// # Panics
/// If `dim >= MAX_DIM` or `index >= MAX_POINTS`.
#[inline]
pub fn sobol_point(index: u64, dim: usize) -> f64 {
    sobol_bits(index, dim) as f64 * INV_2_32
}

/// Nested-uniform (Owen) scramble of a 32-bit fixed-point coordinate: output digit j
/// (from the most significant) is input digit j flipped by a keyed function of
/// digits 1..j−1. A bijection of u32 for every key.
#[inline]
pub(crate) fn owen_scramble(x: u32, key: u64) -> u32 {
    let add = key as u32;
    let mul = ((key >> 32) as u32) | 1;
    // Reversed, "depends only on the digits before" becomes "depends only on lower
    // bits", which add, odd multiply and x ^= x·even all respect.
    let mut v = x.reverse_bits();
    v ^= v.wrapping_mul(0x3d20_adea);
    v = v.wrapping_add(add);
    v = v.wrapping_mul(mul);
    v ^= v.wrapping_mul(0x0552_6c56);
    v ^= v.wrapping_mul(0x53a2_2864);
    v.reverse_bits()
}

/// Point `index` of the Owen-scrambled Sobol' sequence in dimension `dim` (0-based),
/// in [0, 1), scrambled with a per-dimension key derived from `seed`.
///
/// The 32 scrambled digits are extended to 53 bits with digits that are a keyed
/// hash of the 32 above them — what a full-depth Owen scramble does to the (all-zero)
/// digits beyond the sequence's resolution — so coordinates are not confined to
/// multiples of 2^-32, are never exactly 0 in practice, and stay in the same 2^-32
/// cell (nets and stratification unaffected). Never returns 1.0.
///
/// # Panics
/// If `dim >= MAX_DIM` or `index >= MAX_POINTS`.
#[inline]
pub fn scrambled(index: u64, dim: usize, seed: u64) -> f64 {
    let key = rng::hash(seed, 0, SCRAMBLE_PURPOSE, dim as u64);
    let x = owen_scramble(sobol_bits(index, dim), key) as u64;
    let low = rng::hash(seed, x, LOW_BITS_PURPOSE, dim as u64) >> 43;
    ((x << 21) | low) as f64 * INV_2_53
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direction_numbers_are_odd_multiples() {
        // m_k is odd and < 2^k, i.e. v_k has its lowest set bit exactly at 2^-k:
        // the generator matrices are unit upper triangular.
        for v in DIRECTIONS.iter() {
            for (k, &vk) in v.iter().enumerate() {
                assert_eq!(vk.trailing_zeros() as usize, 31 - k);
            }
        }
    }

    #[test]
    fn dim2_recurrence_by_hand() {
        // s = 1, a = 0: m_k = 2 m_{k-1} ⊕ m_{k-1}: 1, 3, 5, 15, 17.
        let m: Vec<u32> = (0..5).map(|k| DIRECTIONS[1][k] >> (31 - k)).collect();
        assert_eq!(m, [1, 3, 5, 15, 17]);
        // s = 2, a = 1 (dim 3): m_3 = 2·3 ⊕ 4·1 ⊕ 1 = 3, m_4 = 2·3 ⊕ 4·3 ⊕ 3 = 9.
        let m: Vec<u32> = (0..4).map(|k| DIRECTIONS[2][k] >> (31 - k)).collect();
        assert_eq!(m, [1, 3, 3, 9]);
    }

    #[test]
    fn owen_scramble_is_nested() {
        // Points sharing their first j digits still share them after scrambling.
        let key = 0x1234_5678_9abc_def0;
        for j in 1..32 {
            let a = 0xdead_beefu32;
            let b = a ^ (1 << (31 - j)); // differs first at digit j+1
            let (sa, sb) = (owen_scramble(a, key), owen_scramble(b, key));
            assert_eq!(sa >> (32 - j), sb >> (32 - j));
            assert_ne!(sa >> (31 - j), sb >> (31 - j));
        }
    }
}
