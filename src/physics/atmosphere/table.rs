//! Precomputed table of the composite atmosphere for the integrator's inner loop.
//!
//! Per interval, ρ and the speed of sound are cubic Hermite polynomials in `z − z_start`,
//! stored as Horner coefficients (one 64-byte cache line per interval), built from the exact
//! values and the analytic slopes at both ends. At a kink of the model the two intervals that
//! meet there use the one-sided slopes of their own side, so no accuracy is lost at layer
//! boundaries.
//!
//! Lookup: a uniform coarse index with cells of half the nominal spacing gives the interval
//! containing the start of the cell. Intervals are longer than a cell except in breakpoint
//! segments shorter than a cell (at the default spacing only 79.994–80 km), so one branch-free
//! step finishes the search; a loop covers the rare cells with more than one interval start.
//!
//! Outside the range: above the top, `ln ρ` continues linearly with the top slope and the speed
//! of sound is held, which is exactly the composite model's own continuation above 700 km;
//! below the bottom the bottom state is returned. NaN altitudes give NaN.

use super::{composite, standard_breakpoints_m, AirState, BOTTOM_M, GAMMA, R_AIR, TOP_M};

/// Default node spacing, m. The largest error against the exact composite is in the 75–80 km
/// blend: 1.05e-6 in ρ at 500 m (measured in `tests/suite/atmosphere.rs`); a 1 km spacing comes too
/// close to the 1e-5 goal there. 1 416 intervals, about 113 kB in all.
pub const DEFAULT_SPACING_M: f64 = 500.0;

/// Coefficients of one interval, in powers of `z − z_start`. ρ itself rather than ln ρ is
/// interpolated: over a 500 m interval a cubic follows the exponential to ~(h/H)⁴/384 ≈ 1e-7
/// (H the scale height), and the lookup needs no `exp`, the single most expensive operation of
/// a right-hand-side evaluation.
#[derive(Clone, Copy, Debug)]
#[repr(align(64))]
struct Cubic {
    rho: [f64; 4],
    sound: [f64; 4],
}

/// The cubic at `x`, Estrin's split: the two halves and x² are independent, so the
/// dependency chain is two multiply–adds long instead of Horner's three (a lookup is on the
/// critical path of every right-hand side).
#[inline(always)]
fn cubic_at(c: &[f64; 4], x: f64) -> f64 {
    let x2 = x * x;
    (c[0] + c[1] * x) + x2 * (c[2] + c[3] * x)
}

/// Coefficients in `x = z − z0` of the cubic on `[z0, z0 + h]` with values `f0, f1` and slopes
/// `m0, m1` at its ends.
fn hermite(f0: f64, m0: f64, f1: f64, m1: f64, h: f64) -> [f64; 4] {
    let df = (f1 - f0) / h;
    [
        f0,
        m0,
        (3.0 * df - 2.0 * m0 - m1) / h,
        (m0 + m1 - 2.0 * df) / (h * h),
    ]
}

/// Tabulated composite standard atmosphere. Immutable after construction, so it is `Send +
/// Sync` and can be shared by reference between threads.
#[derive(Clone, Debug)]
pub struct AtmosphereTable {
    bottom_m: f64,
    top_m: f64,
    spacing_m: f64,
    /// Start of every interval, then +∞ as a sentinel: `cubics.len() + 1` entries.
    starts: Vec<f64>,
    cubics: Vec<Cubic>,
    /// Coarse index: interval containing `bottom_m + i / inv_cell`.
    cells: Vec<u32>,
    inv_cell: f64,
    /// Interior breakpoints of the model, ascending: where the tabulated functions have kinks.
    kinks_m: Vec<f64>,
    top_ln_rho: f64,
    top_dln_rho_dz: f64,
    top_sound: f64,
}

impl AtmosphereTable {
    /// The composite model tabulated at [`DEFAULT_SPACING_M`].
    pub fn standard() -> Self {
        Self::with_spacing(DEFAULT_SPACING_M)
    }

    /// The composite model from −5 km to 700 km with nodes at every breakpoint and uniform
    /// sub-intervals no longer than `dz_m` between consecutive breakpoints.
    ///
    /// # Panics
    /// If `dz_m` is not finite and positive, or so small that the table would not be indexable.
    pub fn with_spacing(dz_m: f64) -> Self {
        assert!(
            dz_m.is_finite() && dz_m > 0.0,
            "table spacing must be finite and positive, got {dz_m}"
        );
        let (bottom_m, top_m) = (BOTTOM_M, TOP_M);
        assert!(
            (top_m - bottom_m) / dz_m <= 1e7,
            "table spacing {dz_m} m is too small"
        );
        let breaks = standard_breakpoints_m();
        let mut starts = Vec::new();
        let mut cubics = Vec::new();
        for pair in breaks.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let n = ((b - a) / dz_m).ceil().max(1.0) as usize;
            let h = (b - a) / n as f64;
            for j in 0..n {
                let z0 = a + j as f64 * h;
                let z1 = if j + 1 == n {
                    b
                } else {
                    a + (j + 1) as f64 * h
                };
                let mid = 0.5 * (z0 + z1);
                let (p0, p1) = (composite(z0, mid), composite(z1, mid));
                let hj = z1 - z0;
                starts.push(z0);
                cubics.push(Cubic {
                    rho: hermite(
                        p0.ln_rho.exp(),
                        p0.ln_rho.exp() * p0.dln_rho_dz,
                        p1.ln_rho.exp(),
                        p1.ln_rho.exp() * p1.dln_rho_dz,
                        hj,
                    ),
                    sound: hermite(
                        p0.sound_speed(),
                        p0.dsound_dz(),
                        p1.sound_speed(),
                        p1.dsound_dz(),
                        hj,
                    ),
                });
            }
        }
        starts.push(f64::INFINITY);

        let cell = 0.5 * dz_m;
        let n_cells = ((top_m - bottom_m) / cell).floor() as usize + 1;
        let cells = (0..n_cells)
            .map(|i| {
                let z = bottom_m + i as f64 * cell;
                let k = starts.partition_point(|&s| s <= z).saturating_sub(1);
                k as u32
            })
            .collect();

        let top = composite(top_m, top_m);
        let kinks_m = breaks
            .iter()
            .copied()
            .filter(|&z| z > bottom_m && z < top_m)
            .collect();
        Self {
            bottom_m,
            top_m,
            spacing_m: dz_m,
            starts,
            cubics,
            cells,
            inv_cell: 1.0 / cell,
            kinks_m,
            top_ln_rho: top.ln_rho,
            top_dln_rho_dz: top.dln_rho_dz,
            top_sound: top.sound_speed(),
        }
    }

    /// Interval containing `z` and `z` relative to its start; `bottom_m <= z <= top_m` or NaN.
    #[inline(always)]
    fn locate(&self, z: f64) -> (&Cubic, f64) {
        let cell = (((z - self.bottom_m) * self.inv_cell) as usize).min(self.cells.len() - 1);
        let mut k = self.cells[cell] as usize;
        k += usize::from(z >= self.starts[k + 1]);
        while z >= self.starts[k + 1] {
            k += 1;
        }
        (&self.cubics[k], z - self.starts[k])
    }

    /// Density, kg/m³; no transcendental function inside the table's range.
    #[inline]
    pub fn density(&self, z_m: f64) -> f64 {
        if z_m > self.top_m {
            return (self.top_ln_rho + self.top_dln_rho_dz * (z_m - self.top_m)).exp();
        }
        let z = if z_m < self.bottom_m {
            self.bottom_m
        } else {
            z_m
        };
        let (c, t) = self.locate(z);
        cubic_at(&c.rho, t)
    }

    /// Density (kg/m³) and speed of sound (m/s) with one lookup.
    #[inline]
    pub fn density_and_sound_speed(&self, z_m: f64) -> (f64, f64) {
        if z_m > self.top_m {
            let ln_rho = self.top_ln_rho + self.top_dln_rho_dz * (z_m - self.top_m);
            return (ln_rho.exp(), self.top_sound);
        }
        let z = if z_m < self.bottom_m {
            self.bottom_m
        } else {
            z_m
        };
        let (c, t) = self.locate(z);
        (cubic_at(&c.rho, t), cubic_at(&c.sound, t))
    }

    /// Full state; temperature from the speed of sound, pressure from the gas law.
    pub fn state(&self, z_m: f64) -> AirState {
        let (rho, a) = self.density_and_sound_speed(z_m);
        let t = a * a / (GAMMA * R_AIR);
        AirState {
            temperature_k: t,
            pressure_pa: rho * R_AIR * t,
            density_kg_m3: rho,
            speed_of_sound_m_s: a,
        }
    }

    /// Altitudes of the model's layer boundaries and blend ends inside the table, ascending, m.
    /// The tabulated functions are smooth between them and have a kink (slope or curvature
    /// jump) at each.
    pub fn kinks_m(&self) -> &[f64] {
        &self.kinks_m
    }

    /// Highest tabulated altitude, m.
    pub fn top_m(&self) -> f64 {
        self.top_m
    }

    /// Lowest tabulated altitude, m.
    pub fn bottom_m(&self) -> f64 {
        self.bottom_m
    }

    /// Nominal node spacing, m.
    pub fn spacing_m(&self) -> f64 {
        self.spacing_m
    }

    /// Number of Hermite intervals.
    pub fn len(&self) -> usize {
        self.cubics.len()
    }

    /// Always false: a table has at least one interval.
    pub fn is_empty(&self) -> bool {
        self.cubics.is_empty()
    }
}
