//! Correlated dispersions by a Gaussian copula: each dispersion keeps the marginal its spec
//! gives, and the normal scores Φ⁻¹(F(x)) of the correlated ones have the given correlation
//! matrix. A case's uniforms u (one per dispersion, from its own stream, as when uncorrelated)
//! become z = Φ⁻¹(u), then z' = L z with L the Cholesky factor of the matrix, then
//! u' = Φ(z') fed to each marginal's inverse CDF. Dispersions outside the matrix keep their
//! draws bit for bit.

use super::dist::{normal_cdf, normal_quantile, normal_sf};

/// Largest number of dispersions a correlation matrix can hold.
pub const MAX_DIM: usize = 16;
const _: () = assert!(crate::campaign::dispersion::COUNT <= MAX_DIM);

/// A correlation matrix over some dispersions, as its lower Cholesky factor.
#[derive(Clone, Debug, PartialEq)]
pub struct Copula {
    /// The positions (in the dispersions table) of the correlated dispersions, ascending.
    pub members: Vec<usize>,
    /// Row-major lower-triangular factor, `members.len()²` entries.
    lower: Vec<f64>,
}

/// Why a correlation matrix cannot be used.
#[derive(Debug, PartialEq)]
pub enum NotPositiveDefinite {
    /// Its smallest eigenvalue, and the largest factor by which every correlation could be
    /// multiplied for the matrix to become positive definite.
    Eigen { smallest: f64, scale_below: f64 },
}

impl Copula {
    /// The copula of the symmetric matrix with unit diagonal whose off-diagonal entries are
    /// `pairs` (member indices into `members`, correlation); entries not given are 0.
    pub fn new(
        members: Vec<usize>,
        pairs: &[(usize, usize, f64)],
    ) -> Result<Self, NotPositiveDefinite> {
        let n = members.len();
        let mut m = vec![0.0; n * n];
        for i in 0..n {
            m[i * n + i] = 1.0;
        }
        for &(a, b, r) in pairs {
            m[a * n + b] = r;
            m[b * n + a] = r;
        }
        match cholesky(&m, n) {
            Some(lower) => Ok(Self { members, lower }),
            None => {
                let smallest = smallest_eigenvalue(&m, n);
                // I + s (R − I) has eigenvalues 1 + s (λ − 1): positive for s < 1 / (1 − λ_min).
                Err(NotPositiveDefinite::Eigen {
                    smallest,
                    scale_below: 1.0 / (1.0 - smallest),
                })
            }
        }
    }

    /// Correlates the uniforms of the member dispersions in place (`u` indexed like the
    /// dispersions table). The results stay in [2⁻⁵³, 1 − 2⁻⁵³], the range independent
    /// draws take, so every draw stays within what validation checked.
    pub fn correlate(&self, u: &mut [f64]) {
        let n = self.members.len();
        let mut z = [0.0; MAX_DIM];
        for (zi, &k) in z.iter_mut().zip(&self.members) {
            *zi = normal_quantile(u[k]);
        }
        const LO: f64 = 1.0 / (1u64 << 53) as f64;
        // The first member's row of L is e₁: it keeps its uniform exactly.
        for (i, &k) in self.members.iter().enumerate().skip(1).rev() {
            // Rows from the last, so that z[..i] still holds the independent scores.
            let row = &self.lower[i * n..i * n + i + 1];
            let zc: f64 = row.iter().zip(&z[..=i]).map(|(l, z)| l * z).sum();
            z[i] = zc;
            // Φ from the nearer tail, so that a far upper score does not round to 1.
            let p = if zc > 0.0 {
                1.0 - normal_sf(zc)
            } else {
                normal_cdf(zc)
            };
            u[k] = p.clamp(LO, 1.0 - LO);
        }
    }
}

/// The lower Cholesky factor of the symmetric n×n matrix `m` (row-major), None unless it is
/// positive definite (every pivot above 1e-12, so that a singular matrix is refused too).
fn cholesky(m: &[f64], n: usize) -> Option<Vec<f64>> {
    let mut l = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum();
            if i == j {
                let d = m[i * n + i] - s;
                if !d.is_finite() || d <= 1e-12 {
                    return None;
                }
                l[i * n + i] = d.sqrt();
            } else {
                l[i * n + j] = (m[i * n + j] - s) / l[j * n + j];
            }
        }
    }
    Some(l)
}

/// The smallest eigenvalue of the symmetric n×n matrix `m`.
fn smallest_eigenvalue(m: &[f64], n: usize) -> f64 {
    let a = nalgebra::DMatrix::from_row_slice(n, n, m);
    a.symmetric_eigenvalues().min()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_of_a_two_by_two_is_the_textbook_one() {
        // [[1, r], [r, 1]] = L Lᵀ with L = [[1, 0], [r, √(1 − r²)]].
        let c = Copula::new(vec![2, 5], &[(0, 1, 0.6)]).unwrap();
        assert_eq!(c.lower, vec![1.0, 0.0, 0.6, 0.8]);
    }

    #[test]
    fn an_indefinite_matrix_is_refused_with_its_eigenvalue_and_a_scale_that_fixes_it() {
        // Three variables pairwise at +0.9, +0.9 and −0.9: eigenvalues 1.9, 1.9, −0.8.
        let pairs = [(0, 1, 0.9), (0, 2, 0.9), (1, 2, -0.9)];
        let Err(NotPositiveDefinite::Eigen {
            smallest,
            scale_below,
        }) = Copula::new(vec![0, 1, 2], &pairs)
        else {
            panic!("accepted")
        };
        assert!((smallest + 0.8).abs() < 1e-12, "{smallest}");
        assert!((scale_below - 1.0 / 1.8).abs() < 1e-12);
        // Just below that scale the matrix is accepted, just above it refused.
        let scaled = |s: f64| pairs.map(|(a, b, r)| (a, b, r * s));
        assert!(Copula::new(vec![0, 1, 2], &scaled(scale_below * 0.999)).is_ok());
        assert!(Copula::new(vec![0, 1, 2], &scaled(scale_below * 1.001)).is_err());
        // A perfectly correlated pair is singular: refused.
        assert!(Copula::new(vec![0, 1], &[(0, 1, 1.0)]).is_err());
    }

    #[test]
    fn the_first_member_keeps_its_uniform_and_scores_take_the_correlation() {
        let c = Copula::new(vec![1, 3], &[(0, 1, -0.5)]).unwrap();
        let mut u = [0.3, 0.2, 0.9, 0.7];
        c.correlate(&mut u);
        // Non-members untouched, the first member's uniform too (L's first row is e₁).
        assert_eq!((u[0], u[1], u[2]), (0.3, 0.2, 0.9));
        // The second: Φ(ρ z₁ + √(1 − ρ²) z₂).
        let (z1, z2) = (normal_quantile(0.2), normal_quantile(0.7));
        let want = normal_cdf(-0.5 * z1 + 0.75f64.sqrt() * z2);
        assert!((u[3] - want).abs() < 1e-15, "{} vs {want}", u[3]);
    }
}
