//! US Standard Atmosphere 1962 (exact), meant for 79.994 km … 700 km.
//!
//! * Up to 90 km: layers with temperature linear in geopotential altitude (bases 0, 11, 20, 32,
//!   47, 52, 61, 79 km′); from 79 km′ = 79.994 km to 90 km isothermal at 180.65 K.
//! * 90–700 km: molecular-scale temperature `T_M` linear in geometric altitude; pressure from the
//!   hydrostatic equation with `g = g0 (r0/(r0+z))²`, integrated in closed form (partial
//!   fractions); `ρ = p M0 / (R* T_M)`.
//! * Above 700 km: `T_M` held and `ln ρ` continued with its slope at 700 km.
//!
//! Pressure anchoring. The standard publishes rounded base pressures (1.0377 Pa at 79 km′,
//! 0.16438 Pa at 90 km, 0.030075 Pa at 100 km, …). They are not exactly consistent with each
//! other: integrating from 1.0377 Pa reaches 0.164372 Pa at 90 km, 4.8e-5 below the published
//! value, so restarting each layer from its published base (as hapsira does) makes p and ρ jump
//! by +4.8e-5 at 90 km, +0.9e-5 at 100, −0.7e-5 at 110, +2.8e-5 at 120 and −0.6e-5 at 150 km;
//! the upward jumps would make density rise with altitude there. We instead take
//! 1.0377 Pa at 79 km′ (the base hapsira uses from 80 to 90 km, the region the project uses
//! first) and integrate continuously from there, up and down. The published bases at 90–150 km
//! are then reproduced to better than 8e-5, and so are hapsira's values at every reference row.
//! Gravity is the same as hapsira's (inverse square, `r0 = 6 356 766 m`): with the same base,
//! its numeric quadrature and our closed form agree to 2e-7 at 95, 105 and 115 km.
//!
//! hapsira's 90 km row (T = 180.6517 K) evaluates the 90–100 km gradient of 3 K/km over the
//! 0.57 m between 88.743 km′ and 90 km geometric; we keep T continuous at 180.65 K there.
//!
//! Below 79 km′ the pressures follow from the same anchor downwards, so at sea level they are
//! 1.1e-5 below 101 325 Pa. Only 75–80 km (the composite's blend) is used below 80 km.

use super::{chain, find_layer, AirState, Kind, Layer, Point, Slopes, TOP_M};
use std::sync::OnceLock;

/// Geopotential layers: base (m′), lapse rate (K/m′).
const GEOPOTENTIAL: [(f64, f64); 8] = [
    (0.0, -6.5e-3),
    (11_000.0, 0.0),
    (20_000.0, 1.0e-3),
    (32_000.0, 2.8e-3),
    (47_000.0, 0.0),
    (52_000.0, -2.0e-3),
    (61_000.0, -4.0e-3),
    (79_000.0, 0.0),
];

/// Geometric layers: base (m), gradient of `T_M` (K/m).
const GEOMETRIC: [(f64, f64); 13] = [
    (90_000.0, 3.0e-3),
    (100_000.0, 5.0e-3),
    (110_000.0, 10.0e-3),
    (120_000.0, 20.0e-3),
    (150_000.0, 15.0e-3),
    (160_000.0, 10.0e-3),
    (170_000.0, 7.0e-3),
    (190_000.0, 5.0e-3),
    (230_000.0, 4.0e-3),
    (300_000.0, 3.3e-3),
    (400_000.0, 2.6e-3),
    (500_000.0, 1.7e-3),
    (600_000.0, 1.1e-3),
];

/// Index of the 79 km′ layer in the layer list.
const ANCHOR: usize = 7;
/// Temperature of the 79 km′ … 90 km layer, K.
pub(crate) const T_ANCHOR_K: f64 = 180.65;
/// Published pressure at 79 km′ (79.994 km), Pa.
pub(crate) const P_ANCHOR_PA: f64 = 1.0377;

pub(super) fn layers() -> &'static [Layer] {
    static LAYERS: OnceLock<Vec<Layer>> = OnceLock::new();
    LAYERS.get_or_init(|| {
        let mut l: Vec<Layer> = GEOPOTENTIAL
            .iter()
            .map(|&(h, lapse)| Layer::new(Kind::Geopotential, h, lapse))
            .chain(
                GEOMETRIC
                    .iter()
                    .map(|&(z, lapse)| Layer::new(Kind::Geometric, z, lapse)),
            )
            .collect();
        chain(&mut l, ANCHOR, T_ANCHOR_K, P_ANCHOR_PA.ln());
        let last = l[l.len() - 1];
        let top = last.eval(TOP_M);
        let mut ext = Layer::new(
            Kind::Exponential {
                dln_rho_dz: top.dln_rho_dz,
            },
            TOP_M,
            0.0,
        );
        ext.t_base = top.t;
        ext.ln_p_base = last.ln_p_at(TOP_M);
        l.push(ext);
        l
    })
}

/// State at geometric altitude `z_m` (m); `temperature_k` is `T_M` above 90 km.
pub fn state(z_m: f64) -> AirState {
    point_in(z_m, z_m).air_state()
}

/// d(ln ρ)/dz and dT_M/dz at `z_m`, analytic (the layer above at a boundary).
pub fn slopes(z_m: f64) -> Slopes {
    point_in(z_m, z_m).slopes()
}

/// Evaluates at `z` with the layer that contains `select`.
pub(super) fn point_in(z: f64, select: f64) -> Point {
    let l = layers();
    l[find_layer(l, select)].eval(z)
}
