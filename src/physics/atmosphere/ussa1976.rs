//! US Standard Atmosphere 1976, lower atmosphere (exact).
//!
//! Seven layers with temperature linear in geopotential altitude, from sea level
//! (288.15 K, 101 325 Pa) up to 84.852 km′ = 86 km geometric. Base temperatures and pressures are
//! derived from the sea-level values by the hydrostatic equation, as the standard defines them.
//!
//! Valid from −5 km (the first layer continued below sea level) to 86 km. Above 86 km the real
//! standard changes formulation; here the last base (84.852 km′, 186.946 K) is simply continued
//! isothermally, as most lower-atmosphere implementations do. Do not rely on it there.

use super::{chain, find_layer, AirState, Kind, Layer, Point, Slopes};
use std::sync::OnceLock;

/// Layer bases (geopotential m′) and lapse rates (K/m′).
const BASES: [(f64, f64); 8] = [
    (0.0, -6.5e-3),
    (11_000.0, 0.0),
    (20_000.0, 1.0e-3),
    (32_000.0, 2.8e-3),
    (47_000.0, 0.0),
    (51_000.0, -2.8e-3),
    (71_000.0, -2.0e-3),
    (84_852.0, 0.0),
];

/// Sea-level temperature, K.
pub(crate) const T0_K: f64 = 288.15;
/// Sea-level pressure, Pa.
pub(crate) const P0_PA: f64 = 101_325.0;
/// Top of validity (84.852 km′), geometric m.
pub const TOP_M: f64 = 86_000.0;

pub(super) fn layers() -> &'static [Layer] {
    static LAYERS: OnceLock<Vec<Layer>> = OnceLock::new();
    LAYERS.get_or_init(|| {
        let mut l: Vec<Layer> = BASES
            .iter()
            .map(|&(h, lapse)| Layer::new(Kind::Geopotential, h, lapse))
            .collect();
        chain(&mut l, 0, T0_K, P0_PA.ln());
        l
    })
}

/// State at geometric altitude `z_m` (m). Valid −5 km … 86 km.
pub fn state(z_m: f64) -> AirState {
    point_in(z_m, z_m).air_state()
}

/// d(ln ρ)/dz and dT/dz at `z_m`, analytic (the layer above at a boundary).
pub fn slopes(z_m: f64) -> Slopes {
    point_in(z_m, z_m).slopes()
}

/// Evaluates at `z` with the layer that contains `select`.
pub(super) fn point_in(z: f64, select: f64) -> Point {
    let l = layers();
    l[find_layer(l, select)].eval(z)
}
