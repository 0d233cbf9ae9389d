//! Standard atmosphere of Earth: exact models and a fast table.
//!
//! # The composite model
//!
//! The paper (Sec. III.B) uses the US Standard Atmosphere 1976 below 80 km geometric altitude
//! and the US Standard Atmosphere 1962 above. The two standards do not agree at 80 km
//! (1976: 198.64 K, 1.846e-5 kg/m³; 1962: 180.65 K, 1.999e-5 kg/m³), so a hard switch would put
//! an 8 % jump in density, and a kink in every trajectory, at 80 km. [`standard_state`] therefore
//! is
//!
//! * below 75 km: exact 1976 ([`ussa1976`]);
//! * 75–80 km: a C¹ blend. With the smoothstep weight `w = 3s² − 2s³`, `s = (z − 75 km)/5 km`
//!   (so `w = w' = 0` at 75 km and `w = 1, w' = 0` at 80 km), `ln ρ` and `T` are blended
//!   linearly in `w` between the two models and `p = ρ R T` is taken from the blended values, so
//!   the gas law holds and `ρ`, `T`, `p` and their first derivatives are continuous;
//! * from 80 km to 700 km: exact 1962 ([`ussa1962`]);
//! * above 700 km (the top of the 1962 layers): `T` held, `ln ρ` continued linearly with the
//!   slope it has at 700 km (constant scale height), so a skipping trajectory sees density keep
//!   falling smoothly instead of a cliff or a floor.
//!
//! Below 0 km the first 1976 layer is continued (the model is meant for −5 km … 700 km).
//!
//! # Conventions
//!
//! * All altitudes are geometric, in metres. Layers that the standards define in geopotential
//!   altitude are converted with `H = r0 z / (r0 + z)`, `r0 = 6 356 766 m`.
//! * Above 90 km the 1962 standard is written in molecular-scale temperature `T_M = T M0 / M`.
//!   [`AirState::temperature_k`] is `T_M` there: with it `p = ρ R* T_M / M0` and
//!   `a = sqrt(γ R* T_M / M0)` hold exactly (`T/M = T_M/M0`), which is what the flight code needs.
//! * Speed of sound uses `γ = 1.4` throughout.
//!
//! # Accuracy against the references
//!
//! The 1976 part matches `fluids` to 3e-10 and `ambiance` and `ussa1976` to 1.1e-5 (their own
//! spread); `pyatmos` drifts away from all of them with altitude, to 4.6e-4 in p at 86 km. In the
//! 1962 part the pressure is propagated continuously from the single published base 1.0377 Pa
//! at 79 km′; the other published bases (90–150 km), which are not mutually consistent, are then
//! reproduced to better than 8e-5 (see [`ussa1962`] for why this anchoring).
//!
//! # The table
//!
//! [`AtmosphereTable`] interpolates `ln ρ` and the speed of sound with cubic Hermite polynomials
//! using the analytic slopes at the nodes. Every point where a slope of the composite model jumps
//! (each layer base of either standard, 75 km and 80 km) is a node, and the nodes between two
//! such points are uniform. One `exp` per density evaluation; no allocation. Use
//! [`standard_table`] for the shared, once-built instance.

use std::sync::OnceLock;

mod table;
pub mod ussa1962;
pub mod ussa1976;

pub use table::{AtmosphereTable, DEFAULT_SPACING_M};

/// Universal gas constant of both standards, J/(kmol·K).
pub const R_STAR: f64 = 8314.32;
/// Sea-level mean molar mass of air, kg/kmol.
pub const M0: f64 = 28.9644;
/// Standard gravity, m/s².
pub const G0: f64 = 9.80665;
/// Earth radius used for the geopotential conversion, m.
pub const R0: f64 = 6_356_766.0;
/// Ratio of specific heats used for the speed of sound.
pub const GAMMA: f64 = 1.4;
/// Specific gas constant of air `R*/M0`, J/(kg·K).
pub(crate) const R_AIR: f64 = R_STAR / M0;
/// Bottom of the composite blend between the 1976 and 1962 standards, m.
pub const BLEND_START_M: f64 = 75_000.0;
/// Top of the blend; the exact 1962 standard applies from here up, m.
pub const BLEND_END_M: f64 = 80_000.0;
/// Top of the 1962 layers; above it the exponential continuation applies, m.
pub const TOP_M: f64 = 700_000.0;
/// Lowest altitude the model is meant for (and the bottom of the table), m.
pub const BOTTOM_M: f64 = -5_000.0;

/// `g0 M0 / R*`, K per geopotential metre.
const GMR: f64 = G0 * M0 / R_STAR;

/// Thermodynamic state of the air at one geometric altitude. SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirState {
    /// Kinetic temperature; molecular-scale temperature above 90 km (see the module docs).
    pub temperature_k: f64,
    pub pressure_pa: f64,
    pub density_kg_m3: f64,
    pub speed_of_sound_m_s: f64,
}

impl AirState {
    /// State from temperature and density, with `p = ρ R T` and `a = sqrt(γ R T)`.
    pub(crate) fn from_temperature_density(temperature_k: f64, density_kg_m3: f64) -> Self {
        Self {
            temperature_k,
            pressure_pa: density_kg_m3 * R_AIR * temperature_k,
            density_kg_m3,
            speed_of_sound_m_s: (GAMMA * R_AIR * temperature_k).sqrt(),
        }
    }
}

/// Vertical gradients of the composite model, per geometric metre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slopes {
    /// d(ln ρ)/dz, 1/m.
    pub dln_rho_dz: f64,
    /// dT/dz, K/m.
    pub dt_dz: f64,
}

/// Geopotential altitude (m′) of a geometric altitude (m).
#[inline]
pub fn geopotential_m(z_m: f64) -> f64 {
    R0 * z_m / (R0 + z_m)
}

/// Geometric altitude (m) of a geopotential altitude (m′).
#[inline]
pub fn geometric_m(h_m: f64) -> f64 {
    R0 * h_m / (R0 - h_m)
}

/// The project's composite standard atmosphere (exact, slow; see the module docs).
pub fn standard_state(z_m: f64) -> AirState {
    composite(z_m, z_m).air_state()
}

/// d(ln ρ)/dz and dT/dz of the composite model, analytic. At a layer boundary the one-sided
/// slopes of the layer above are returned.
pub fn standard_slopes(z_m: f64) -> Slopes {
    composite(z_m, z_m).slopes()
}

/// Geometric altitudes where a slope of the composite model jumps, from [`BOTTOM_M`] to
/// [`TOP_M`] inclusive, ascending. The table puts a node on each.
pub fn standard_breakpoints_m() -> Vec<f64> {
    let mut b = vec![BOTTOM_M, BLEND_START_M, BLEND_END_M, TOP_M];
    b.extend(
        ussa1976::layers()[1..]
            .iter()
            .map(|l| l.z_base)
            .filter(|&z| z > BOTTOM_M && z < BLEND_START_M),
    );
    b.extend(
        ussa1962::layers()[1..]
            .iter()
            .map(|l| l.z_base)
            .filter(|&z| z > BLEND_START_M && z < TOP_M),
    );
    b.sort_by(f64::total_cmp);
    b.dedup();
    b
}

/// Smoothstep weight of the 1962 model in the blend and its derivative (1/m).
#[inline]
fn blend_weight(z_m: f64) -> (f64, f64) {
    let width = BLEND_END_M - BLEND_START_M;
    let s = ((z_m - BLEND_START_M) / width).clamp(0.0, 1.0);
    (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / width)
}

/// Composite model evaluated at `z_m` with the formulas of the region and layers that contain
/// `select_m`. With `select_m` inside an interval this gives the one-sided values and slopes at
/// its ends, which the table's Hermite nodes need at kinks.
fn composite(z_m: f64, select_m: f64) -> Point {
    if select_m < BLEND_START_M {
        ussa1976::point_in(z_m, select_m)
    } else if select_m < BLEND_END_M {
        let a = ussa1976::point_in(z_m, select_m);
        let b = ussa1962::point_in(z_m, select_m);
        let (w, dw) = blend_weight(z_m);
        let d_ln_rho = b.ln_rho - a.ln_rho;
        let d_t = b.t - a.t;
        Point {
            t: a.t + w * d_t,
            ln_rho: a.ln_rho + w * d_ln_rho,
            dt_dz: a.dt_dz + w * (b.dt_dz - a.dt_dz) + dw * d_t,
            dln_rho_dz: a.dln_rho_dz + w * (b.dln_rho_dz - a.dln_rho_dz) + dw * d_ln_rho,
        }
    } else {
        ussa1962::point_in(z_m, select_m)
    }
}

/// Temperature and ln ρ with their z-derivatives at one altitude.
#[derive(Clone, Copy, Debug)]
struct Point {
    t: f64,
    ln_rho: f64,
    dt_dz: f64,
    dln_rho_dz: f64,
}

impl Point {
    fn air_state(&self) -> AirState {
        AirState::from_temperature_density(self.t, self.ln_rho.exp())
    }

    fn slopes(&self) -> Slopes {
        Slopes {
            dln_rho_dz: self.dln_rho_dz,
            dt_dz: self.dt_dz,
        }
    }

    fn sound_speed(&self) -> f64 {
        (GAMMA * R_AIR * self.t).sqrt()
    }

    /// da/dz = a/(2T) dT/dz.
    fn dsound_dz(&self) -> f64 {
        0.5 * self.sound_speed() * self.dt_dz / self.t
    }
}

/// How a layer's temperature varies.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    /// T linear in geopotential altitude (both standards up to 90 km).
    Geopotential,
    /// T_M linear in geometric altitude (1962 above 90 km).
    Geometric,
    /// T held, ln ρ linear in z with this slope (continuation above [`TOP_M`]).
    Exponential { dln_rho_dz: f64 },
}

/// One layer of a standard: base values and gradient.
#[derive(Clone, Copy, Debug)]
struct Layer {
    kind: Kind,
    /// Geometric altitude of the base, m (used for lookup and breakpoints).
    z_base: f64,
    /// Base on the layer's own axis: H (m′) for geopotential layers, z (m) otherwise.
    x_base: f64,
    t_base: f64,
    /// dT/dx on the layer's own axis, K/m.
    lapse: f64,
    ln_p_base: f64,
}

impl Layer {
    fn new(kind: Kind, x_base: f64, lapse: f64) -> Self {
        let z_base = match kind {
            Kind::Geopotential => geometric_m(x_base),
            _ => x_base,
        };
        Self {
            kind,
            z_base,
            x_base,
            t_base: f64::NAN,
            lapse,
            ln_p_base: f64::NAN,
        }
    }

    /// T, ln p and their z-derivatives from this layer's formulas (valid slightly outside the
    /// layer too, which the one-sided node slopes use).
    fn eval(&self, z: f64) -> Point {
        let g_ratio = (R0 / (R0 + z)).powi(2); // g/g0 = dH/dz
        let (t, ln_p, dt_dz, dln_p_dz) = match self.kind {
            Kind::Geopotential => {
                let dx = geopotential_m(z) - self.x_base;
                let t = self.t_base + self.lapse * dx;
                let drop = if self.lapse == 0.0 {
                    GMR * dx / self.t_base
                } else {
                    GMR / self.lapse * (self.lapse * dx / self.t_base).ln_1p()
                };
                (
                    t,
                    self.ln_p_base - drop,
                    self.lapse * g_ratio,
                    -GMR * g_ratio / t,
                )
            }
            Kind::Geometric => {
                let dz = z - self.x_base;
                let t = self.t_base + self.lapse * dz;
                let drop =
                    GMR * R0 * R0 * gravity_integral(self.t_base, self.lapse, self.x_base, dz);
                (t, self.ln_p_base - drop, self.lapse, -GMR * g_ratio / t)
            }
            Kind::Exponential { dln_rho_dz } => {
                let d = dln_rho_dz * (z - self.x_base);
                (self.t_base, self.ln_p_base + d, 0.0, dln_rho_dz)
            }
        };
        Point {
            t,
            ln_rho: ln_p - (R_AIR * t).ln(),
            dt_dz,
            dln_rho_dz: dln_p_dz - dt_dz / t,
        }
    }

    /// Pressure at `z` from this layer's formulas (for chaining bases).
    fn ln_p_at(&self, z: f64) -> f64 {
        let p = self.eval(z);
        p.ln_rho + (R_AIR * p.t).ln()
    }

    fn t_at(&self, z: f64) -> f64 {
        self.eval(z).t
    }
}

/// ∫ dz' / ((r0+z')²/r0² · T(z')) · 1/r0² over [zb, zb+dz] with T = Tb + L (z' − zb), i.e.
/// ∫ du / (u² (a + L u)), u = r0 + z', a = Tb − L (r0 + zb), by partial fractions.
fn gravity_integral(tb: f64, lapse: f64, zb: f64, dz: f64) -> f64 {
    let ub = R0 + zb;
    let u = ub + dz;
    if lapse == 0.0 {
        return dz / (tb * ub * u);
    }
    let a = tb - lapse * ub;
    let logs = (lapse * dz / tb).ln_1p() - (dz / ub).ln_1p();
    lapse / (a * a) * logs + dz / (a * u * ub)
}

/// Fills in base temperatures and pressures of `layers` so that T and p are continuous, starting
/// from the given base state of layer `anchor` and chaining up and down from it.
fn chain(layers: &mut [Layer], anchor: usize, t_anchor: f64, ln_p_anchor: f64) {
    layers[anchor].t_base = t_anchor;
    layers[anchor].ln_p_base = ln_p_anchor;
    for i in anchor + 1..layers.len() {
        let top = layers[i].z_base;
        layers[i].t_base = layers[i - 1].t_at(top);
        layers[i].ln_p_base = layers[i - 1].ln_p_at(top);
    }
    for i in (0..anchor).rev() {
        let top = layers[i + 1].z_base;
        let dx = match layers[i].kind {
            Kind::Geopotential => geopotential_m(top) - layers[i].x_base,
            _ => top - layers[i].z_base,
        };
        layers[i].t_base = layers[i + 1].t_base - layers[i].lapse * dx;
        layers[i].ln_p_base = 0.0;
        let drop = -layers[i].ln_p_at(top);
        layers[i].ln_p_base = layers[i + 1].ln_p_base + drop;
    }
}

/// Index of the layer containing `z`: the highest base at or below `z`, else the lowest layer.
fn find_layer(layers: &[Layer], z: f64) -> usize {
    layers.iter().rposition(|l| z >= l.z_base).unwrap_or(0)
}

/// The shared table of the composite model at [`DEFAULT_SPACING_M`], built on first use.
pub fn standard_table() -> &'static AtmosphereTable {
    static TABLE: OnceLock<AtmosphereTable> = OnceLock::new();
    TABLE.get_or_init(AtmosphereTable::standard)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Composite Gauss–Legendre (5 points) of g(z)/g0 / T(z).
    fn quad(tb: f64, lapse: f64, zb: f64, dz: f64) -> f64 {
        let x = [
            0.0,
            0.538_469_310_105_683_1,
            -0.538_469_310_105_683_1,
            0.906_179_845_938_664,
            -0.906_179_845_938_664,
        ];
        let w = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
            0.236_926_885_056_189_1,
        ];
        let n = 200;
        let h = dz / n as f64;
        let mut s = 0.0;
        for k in 0..n {
            let c = zb + (k as f64 + 0.5) * h;
            for (xi, wi) in x.iter().zip(w) {
                let z = c + 0.5 * h * xi;
                s += wi * 0.5 * h / ((R0 + z).powi(2) * (tb + lapse * (z - zb)));
            }
        }
        s
    }

    #[test]
    fn gravity_integral_matches_quadrature() {
        for &(tb, lapse, zb, dz) in &[
            (180.65, 3.0e-3, 90e3, 10e3),
            (360.65, 20.0e-3, 120e3, 30e3),
            (2590.65, 1.1e-3, 600e3, 100e3),
            (500.0, 0.0, 200e3, 50e3),
            (210.65, 5.0e-3, 100e3, 1.0),
        ] {
            let exact = gravity_integral(tb, lapse, zb, dz);
            let q = quad(tb, lapse, zb, dz);
            assert!(
                (exact / q - 1.0).abs() < 1e-12,
                "{tb} {lapse}: {exact} vs {q}"
            );
        }
    }

    #[test]
    fn analytic_slopes_match_finite_differences() {
        let mut z = -4_990.0;
        while z < 900e3 {
            // Fourth-order central difference, so truncation stays below 1e-9 in the blend.
            let d = 0.5;
            let at = |k: f64| composite(z + k * d, z);
            let fd = |f: fn(&Point) -> f64| {
                (8.0 * (f(&at(1.0)) - f(&at(-1.0))) - (f(&at(2.0)) - f(&at(-2.0)))) / (12.0 * d)
            };
            let p = composite(z, z);
            let fd_rho = fd(|q| q.ln_rho);
            let fd_t = fd(|q| q.t);
            assert!(
                (fd_rho - p.dln_rho_dz).abs() < 1e-9 * p.dln_rho_dz.abs().max(1e-6),
                "{z}"
            );
            assert!((fd_t - p.dt_dz).abs() < 1e-8, "{z}: {fd_t} vs {}", p.dt_dz);
            z += 977.0;
        }
    }

    #[test]
    fn chaining_down_inverts_chaining_up() {
        let l = ussa1962::layers();
        for i in 0..l.len() - 1 {
            let top = l[i + 1].z_base;
            assert!((l[i].ln_p_at(top) - l[i + 1].ln_p_base).abs() < 1e-12);
            assert!((l[i].t_at(top) - l[i + 1].t_base).abs() < 1e-9);
        }
    }
}
