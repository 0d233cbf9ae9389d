//! Stagnation-point heating: the paper's convective Sutton–Graves (Section IV.C) and, beyond
//! the paper, shock-layer radiation from the correlations of Tauber–Sutton (1991, and AMAT's
//! simplified form of it) and Brandis–Johnston (2014). Each correlation is a fit over a range
//! of speed and nose radius; [`Radiative::in_range`] says where a point lies outside it.

/// Sutton–Graves constant for Earth's air, SI (kg^0.5 / m), Eq. 13. Gives W/m² in Eq. 14.
pub const SUTTON_GRAVES_K_EARTH: f64 = 1.74153e-4;

/// J/m² in one J/cm².
pub const J_M2_PER_J_CM2: f64 = 1.0e4;

/// Sutton–Graves stagnation heat flux, W/m² (Eq. 14): q = K √(ρ/r_n) V³.
#[inline]
pub fn sutton_graves_w_m2(k: f64, density_kg_m3: f64, nose_radius_m: f64, speed_m_s: f64) -> f64 {
    k * (density_kg_m3 / nose_radius_m).sqrt() * speed_m_s * speed_m_s * speed_m_s
}

/// TPS mass fraction in percent from the heat load in J/cm² (Eq. 15, the historical
/// correlation of the paper's Fig. 2).
#[inline]
pub(crate) fn tps_mass_fraction_pct(heat_load_j_cm2: f64) -> f64 {
    0.091 * heat_load_j_cm2.max(0.0).powf(0.51575)
}

/// The one stagnation-point convective correlation, Eq. 14 with the campaign's K (the paper's
/// model): the only value `[physics] heating.convective` takes.
pub const CONVECTIVE_MODEL: &str = "sutton-graves";

named_enum! {
    /// Stagnation-point radiative (shock-layer) heating correlation for Earth's air.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
    pub enum RadiativeModel {
        /// No radiative heating (the paper's model).
        #[default]
        None = "none",
        /// Tauber and Sutton, J. Spacecraft Rockets 28(1), 1991: q = C r_n^a ρ^b f(V), with
        /// a = 1.072e6 V^−1.88 ρ^−0.325 bounded by nose radius and f(V) their Table 2.
        TauberSutton = "tauber-sutton",
        /// The simplified Tauber–Sutton of AMAT 2.3 (`Vehicle.qStagRadiative`, Earth): a = 0.6,
        /// f(V) linear between the 1 km/s nodes, zero below 9 km/s and held above 16 km/s.
        TauberSuttonAmat = "tauber-sutton-amat",
        /// Brandis and Johnston, AIAA 2014-2374: q = C r_n^a ρ^b f(V), a = 3.175e6 V^−1.80
        /// ρ^−0.1575 bounded by nose radius, f(V) = −53.26 + 6555 / (1 + (16 km/s / V)^8.25).
        BrandisJohnston = "brandis-johnston",
    }
}

/// The heating models of a campaign (`[physics] heating = { convective, radiative }`); the
/// convective one is always [`CONVECTIVE_MODEL`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HeatingModels {
    pub radiative: RadiativeModel,
}

impl serde::Serialize for HeatingModels {
    /// As `{ convective, radiative }`: the spec hash of a campaign with radiation has always
    /// held the convective correlation's name, and keeps it.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("HeatingModels", 2)?;
        st.serialize_field("convective", CONVECTIVE_MODEL)?;
        st.serialize_field("radiative", &self.radiative)?;
        st.end()
    }
}

impl HeatingModels {
    pub(crate) fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// W/m² in one W/cm².
pub const W_M2_PER_W_CM2: f64 = 1.0e4;

/// Tauber–Sutton's Earth constant C, W/cm² (with r_n in m, ρ in kg/m³).
const TS_C: f64 = 4.736e4;
/// Tauber–Sutton's density exponent b.
const TS_B: f64 = 1.22;
/// Tauber–Sutton's Table 2 for Earth: f(V), W/cm², against V in m/s, 9–16 km/s.
pub(crate) const TAUBER_SUTTON_F_EARTH: [(f64, f64); 19] = [
    (9_000.0, 1.5),
    (9_250.0, 4.3),
    (9_500.0, 9.7),
    (9_750.0, 19.5),
    (10_000.0, 35.0),
    (10_250.0, 55.0),
    (10_500.0, 81.0),
    (10_750.0, 115.0),
    (11_000.0, 151.0),
    (11_500.0, 238.0),
    (12_000.0, 359.0),
    (12_500.0, 495.0),
    (13_000.0, 660.0),
    (13_500.0, 850.0),
    (14_000.0, 1065.0),
    (14_500.0, 1313.0),
    (15_000.0, 1550.0),
    (15_500.0, 1780.0),
    (16_000.0, 2040.0),
];
/// Where Tauber–Sutton's table, continued below 9 km/s along its first interval's slope (1.5
/// at 9.0, 4.3 at 9.25 km/s), reaches zero, m/s: 9000 − 1.5 · 250 / 2.8. The paper's table starts
/// at 9 km/s with an f of 1 % of its 11 km/s value; continuing it to zero instead of cutting
/// it there keeps the rate continuous, which an adaptive integrator needs (a jump of the
/// integrand rejects steps until they are tiny).
const TS_V_ZERO_M_S: f64 = 9_000.0 - 1.5 * 250.0 / 2.8;
/// The nodes of [`TAUBER_SUTTON_F_EARTH`] that AMAT 2.3 interpolates (every 1 km/s).
const TS_AMAT_NODES: [usize; 8] = [0, 4, 8, 10, 12, 14, 16, 18];
const TS_KINKS_M_S: [f64; 2] = [TS_V_ZERO_M_S, 16_000.0];
const TS_AMAT_KINKS_M_S: [f64; 8] = [
    9_000.0, 10_000.0, 11_000.0, 12_000.0, 13_000.0, 14_000.0, 15_000.0, 16_000.0,
];
/// Tauber–Sutton's bounds on a: (largest nose radius, m; largest a). Beyond 3 m the paper
/// gives none; the 2–3 m bound is kept and the row flagged.
const TS_A_MAX: [(f64, f64); 3] = [(1.0, 1.0), (2.0, 0.6), (3.0, 0.5)];

/// Brandis–Johnston's constant C, W/cm².
const BJ_C: f64 = 3.416e4;
/// Brandis–Johnston's density exponent b.
const BJ_B: f64 = 1.261;
/// Brandis–Johnston's bounds on a: (largest nose radius, m; largest a).
const BJ_A_MAX: [(f64, f64); 3] = [(0.5, 0.61), (2.0, 1.23), (10.0, 0.49)];
/// The speed below which Brandis–Johnston's f(V) is negative, m/s: 16 km/s / 122.07^(1/8.25),
/// where 6555 / (1 + x) = 53.26.
const BJ_V_ZERO_M_S: f64 = 8_937.07;
/// Brandis–Johnston's fit range in speed, m/s.
const BJ_V_RANGE_M_S: (f64, f64) = (9_500.0, 17_000.0);

/// One vehicle's radiative correlation, with what depends only on the nose radius computed
/// once (the right-hand side evaluates [`Radiative::rate_w_m2`] at every stage).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radiative {
    pub model: RadiativeModel,
    ln_rn: f64,
    a_max: f64,
    ln_a_max: f64,
    /// The nose radius lies inside the correlation's fit range.
    rn_in_range: bool,
}

fn a_bound(table: &[(f64, f64)], rn: f64) -> (f64, bool) {
    match table.iter().find(|&&(r, _)| rn <= r) {
        Some(&(_, a)) => (a, true),
        None => (table[table.len() - 1].1, false),
    }
}

impl Radiative {
    /// No radiation (no logarithms to take: the predictor builds its dynamics every step).
    pub const NONE: Radiative = Radiative {
        model: RadiativeModel::None,
        ln_rn: 0.0,
        a_max: 0.0,
        ln_a_max: f64::NEG_INFINITY,
        rn_in_range: true,
    };

    pub fn new(model: RadiativeModel, nose_radius_m: f64) -> Self {
        let (a_max, rn_in_range) = match model {
            RadiativeModel::None => (0.0, true),
            RadiativeModel::TauberSutton | RadiativeModel::TauberSuttonAmat => {
                a_bound(&TS_A_MAX, nose_radius_m)
            }
            RadiativeModel::BrandisJohnston => a_bound(&BJ_A_MAX, nose_radius_m),
        };
        Self {
            model,
            ln_rn: nose_radius_m.ln(),
            a_max,
            ln_a_max: a_max.ln(),
            rn_in_range,
        }
    }

    /// Stagnation radiative heat flux, W/m², at free-stream density `rho` and speed `v` (SI).
    // Inlined down to the model test, so that a campaign without radiation pays one branch.
    #[inline(always)]
    pub fn rate_w_m2(&self, rho: f64, v: f64) -> f64 {
        if self.model == RadiativeModel::None || rho <= 0.0 {
            return 0.0;
        }
        self.correlation_w_m2(rho, v)
    }

    #[inline(never)]
    fn correlation_w_m2(&self, rho: f64, v: f64) -> f64 {
        let w_cm2 = match self.model {
            RadiativeModel::None => return 0.0,
            RadiativeModel::TauberSutton => {
                if v <= TS_V_ZERO_M_S {
                    return 0.0;
                }
                let ln_rho = rho.ln();
                // a = 1.072e6 V^−1.88 ρ^−0.325, bounded (Tauber–Sutton, Eq. 2).
                let a = self.bounded(1.072e6f64.ln() - 1.88 * v.ln() - 0.325 * ln_rho);
                TS_C * (a * self.ln_rn + TS_B * ln_rho).exp() * tauber_sutton_f(v)
            }
            RadiativeModel::TauberSuttonAmat => {
                if v < TAUBER_SUTTON_F_EARTH[0].0 {
                    return 0.0;
                }
                let f = amat_f(v);
                TS_C * (0.6 * self.ln_rn + TS_B * rho.ln()).exp() * f
            }
            RadiativeModel::BrandisJohnston => {
                if v <= BJ_V_ZERO_M_S {
                    return 0.0;
                }
                let (ln_v, ln_rho) = (v.ln(), rho.ln());
                let f = -53.26 + 6555.0 / (1.0 + (8.25 * (16_000f64.ln() - ln_v)).exp());
                let a = self.bounded(3.175e6f64.ln() - 1.80 * ln_v - 0.1575 * ln_rho);
                BJ_C * (a * self.ln_rn + BJ_B * ln_rho).exp() * f.max(0.0)
            }
        };
        w_cm2 * W_M2_PER_W_CM2
    }

    /// min(a, a_max) from ln a, without the exp where the bound holds (it mostly does).
    #[inline]
    fn bounded(&self, ln_a: f64) -> f64 {
        if ln_a >= self.ln_a_max {
            self.a_max
        } else {
            ln_a.exp()
        }
    }

    /// The nose-radius exponent's law ln a = c + k_V ln V + k_ρ ln ρ and its bound, as
    /// (c, k_V, k_ρ, ln a_max), for the correlations where a varies: where the law reaches the
    /// bound the rate has a kink (its slope jumps), which the integrator steps to.
    pub(crate) fn exponent_law(&self) -> Option<(f64, f64, f64, f64)> {
        match self.model {
            RadiativeModel::TauberSutton => Some((1.072e6f64.ln(), -1.88, -0.325, self.ln_a_max)),
            RadiativeModel::BrandisJohnston => {
                Some((3.175e6f64.ln(), -1.80, -0.1575, self.ln_a_max))
            }
            RadiativeModel::None | RadiativeModel::TauberSuttonAmat => None,
        }
    }

    /// The speed below which the rate is zero, m/s.
    pub(crate) fn floor_m_s(&self) -> f64 {
        match self.model {
            RadiativeModel::None => f64::INFINITY,
            RadiativeModel::TauberSutton => TS_V_ZERO_M_S,
            RadiativeModel::TauberSuttonAmat => TAUBER_SUTTON_F_EARTH[0].0,
            RadiativeModel::BrandisJohnston => BJ_V_ZERO_M_S,
        }
    }

    /// Speeds (ascending, m/s) where the rate's slope or value jumps: the nodes of a tabulated
    /// f(V), and where a correlation starts from zero.
    pub(crate) fn kinks_m_s(&self) -> &'static [f64] {
        match self.model {
            RadiativeModel::None => &[],
            RadiativeModel::TauberSutton => &TS_KINKS_M_S,
            RadiativeModel::TauberSuttonAmat => &TS_AMAT_KINKS_M_S,
            RadiativeModel::BrandisJohnston => &[BJ_V_ZERO_M_S],
        }
    }

    /// Whether `(rho, v)` and the nose radius lie inside the correlation's fit range (where
    /// it gives no heating this does not matter, and it says true).
    #[inline]
    pub fn in_range(&self, v: f64) -> bool {
        match self.model {
            RadiativeModel::None => true,
            RadiativeModel::TauberSutton | RadiativeModel::TauberSuttonAmat => {
                self.rn_in_range && v <= TAUBER_SUTTON_F_EARTH[TAUBER_SUTTON_F_EARTH.len() - 1].0
            }
            RadiativeModel::BrandisJohnston => {
                self.rn_in_range && (BJ_V_RANGE_M_S.0..=BJ_V_RANGE_M_S.1).contains(&v)
            }
        }
    }
}

/// Node slopes of the monotone C1 cubic through [`TAUBER_SUTTON_F_EARTH`] (Fritsch–Butland:
/// the harmonic mean of the neighbouring secants inside, the end secants at the ends), so
/// that f(V) is smooth between the nodes, never overshoots them, and needs no step to end at
/// each node.
const TS_SLOPES: [f64; 19] = {
    let t = TAUBER_SUTTON_F_EARTH;
    let mut d = [0.0; 18];
    let mut i = 0;
    while i < 18 {
        d[i] = (t[i + 1].1 - t[i].1) / (t[i + 1].0 - t[i].0);
        i += 1;
    }
    let mut m = [0.0; 19];
    m[0] = d[0];
    m[18] = d[17];
    let mut k = 1;
    while k < 18 {
        m[k] = 2.0 * d[k - 1] * d[k] / (d[k - 1] + d[k]);
        k += 1;
    }
    m
};

/// Tauber–Sutton's f(V), W/cm²: the monotone cubic through their table, held at its last
/// value above 16 km/s and continued below 9 km/s along the first slope down to zero.
#[inline]
fn tauber_sutton_f(v: f64) -> f64 {
    let t = &TAUBER_SUTTON_F_EARTH;
    if v <= t[0].0 {
        return (t[0].1 + TS_SLOPES[0] * (v - t[0].0)).max(0.0);
    }
    if v >= t[t.len() - 1].0 {
        return t[t.len() - 1].1;
    }
    // The nodes are 250 m/s apart up to 11 km/s (index 8), 500 m/s apart above.
    let i = if v < 11_000.0 {
        1 + ((v - 9_000.0) / 250.0) as usize
    } else {
        9 + ((v - 11_000.0) / 500.0) as usize
    };
    let ((x0, f0), (x1, f1)) = (t[i - 1], t[i]);
    let h = x1 - x0;
    let s = (v - x0) / h;
    let (s2, s3) = (s * s, s * s * s);
    // Cubic Hermite basis.
    f0 * (2.0 * s3 - 3.0 * s2 + 1.0)
        + TS_SLOPES[i - 1] * h * (s3 - 2.0 * s2 + s)
        + f1 * (-2.0 * s3 + 3.0 * s2)
        + TS_SLOPES[i] * h * (s3 - s2)
}

/// AMAT's f(V): Tauber–Sutton's 1 km/s nodes, linear between them.
#[inline]
fn amat_f(v: f64) -> f64 {
    let node = |k: usize| TAUBER_SUTTON_F_EARTH[TS_AMAT_NODES[k]];
    let k = ((v - 9_000.0) / 1_000.0).floor();
    if k >= 7.0 {
        return node(7).1;
    }
    let k = k as usize;
    let ((x0, f0), (x1, f1)) = (node(k), node(k + 1));
    f0 + (f1 - f0) * (v - x0) / (x1 - x0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tps_fraction_hand_values() {
        // 0.091 · 10000^0.51575 = 0.091 · 10^2.063 = 0.091 · 115.612 = 10.5207
        assert!((tps_mass_fraction_pct(10_000.0) - 10.5207).abs() < 1e-3);
        assert_eq!(tps_mass_fraction_pct(0.0), 0.0);
    }

    #[test]
    fn sutton_graves_hand_value() {
        // K √(ρ/r_n) V³ with ρ = 4e-4, r_n = 4 (√1e-4 = 0.01), V = 1e4: 1.74153e-4 · 0.01 · 1e12
        let q = sutton_graves_w_m2(SUTTON_GRAVES_K_EARTH, 4e-4, 4.0, 1e4);
        assert!((q - 1.74153e6).abs() < 1e-6);
    }

    fn rad_w_cm2(model: RadiativeModel, rho: f64, v: f64, rn: f64) -> f64 {
        Radiative::new(model, rn).rate_w_m2(rho, v) / W_M2_PER_W_CM2
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn tauber_sutton_hand_values() {
        // V = 11 km/s (a table node, f = 151), ρ = 3e-4, r_n = 5.7 m:
        // a = 1.072e6 · 11000^−1.88 · (3e-4)^−0.325 = 0.377844 (under the 0.5 bound),
        // q = 4.736e4 · 5.7^a · (3e-4)^1.22 · 151 = 695.151 W/cm².
        let q = rad_w_cm2(RadiativeModel::TauberSutton, 3e-4, 11_000.0, 5.7);
        assert!(rel(q, 695.1509) < 1e-6, "{q}");
        // r_n = 0.5 m, ρ = 1e-4: a = 0.539979 (under the 1.0 bound), q = 64.8394 W/cm².
        let q = rad_w_cm2(RadiativeModel::TauberSutton, 1e-4, 11_000.0, 0.5);
        assert!(rel(q, 64.83939) < 1e-6, "{q}");
        // At the 10.5 km/s node, f = 81: a = 1.072e6 · 10500^−1.88 · (2e-4)^−0.325 = 0.470462
        // (bound 0.6), q = 4.736e4 · 1.5^a · (2e-4)^1.22 · 81 = 142.560 W/cm².
        let q = rad_w_cm2(RadiativeModel::TauberSutton, 2e-4, 10_500.0, 1.5);
        assert!(rel(q, 142.5599) < 1e-6, "{q}");
    }

    #[test]
    fn tauber_sutton_exponent_bound_gives_the_density_power() {
        // Where a sits at its bound, q ∝ ρ^1.22 exactly; a = 1.2 and 0.96 at these densities,
        // both over the 0.5 bound of 2–3 m.
        let (rho, v, rn) = (2e-5, 9_500.0, 2.5);
        let q1 = rad_w_cm2(RadiativeModel::TauberSutton, rho, v, rn);
        let q2 = rad_w_cm2(RadiativeModel::TauberSutton, 2.0 * rho, v, rn);
        assert!(rel(q2 / q1, 2f64.powf(1.22)) < 1e-12, "{}", q2 / q1);
    }

    #[test]
    fn brandis_johnston_hand_values() {
        // V = 11 km/s: f = −53.26 + 6555 / (1 + (16/11)^8.25) = 231.691; ρ = 3e-4, r_n = 5.7:
        // a = min(3.175e6 · 11000^−1.8 · (3e-4)^−0.1575, 0.49) = 0.49,
        // q = 3.416e4 · 5.7^0.49 · (3e-4)^1.261 · 231.691 = 670.589 W/cm².
        let q = rad_w_cm2(RadiativeModel::BrandisJohnston, 3e-4, 11_000.0, 5.7);
        assert!(rel(q, 670.5887) < 1e-6, "{q}");
        // V = 12 km/s, ρ = 1e-4, r_n = 1 m: a = 0.615485 (bound 1.23), f = 505.393,
        // q = 156.008 W/cm² (r_n^a = 1).
        let q = rad_w_cm2(RadiativeModel::BrandisJohnston, 1e-4, 12_000.0, 1.0);
        assert!(rel(q, 156.0081) < 1e-6, "{q}");
    }

    #[test]
    fn radiation_vanishes_below_each_correlations_floor_and_in_vacuum() {
        for m in RadiativeModel::ALL {
            assert_eq!(rad_w_cm2(m, 3e-4, 8_860.0, 3.0), 0.0, "{m}");
            assert_eq!(rad_w_cm2(m, 0.0, 11_000.0, 3.0), 0.0, "{m}");
        }
        // Tauber–Sutton's table continued to zero: f(8.95 km/s) = 1.5 − 2.8 · 50/250 = 0.94.
        let q = rad_w_cm2(RadiativeModel::TauberSutton, 3e-4, 8_950.0, 3.0);
        let a = (1.072e6 * 8_950f64.powf(-1.88) * 3e-4f64.powf(-0.325)).min(0.5);
        let by_hand = 4.736e4 * 3f64.powf(a) * 3e-4f64.powf(1.22) * 0.94;
        assert!(rel(q, by_hand) < 1e-12, "{q} {by_hand}");
        // AMAT's form cuts at 9 km/s, as AMAT does.
        assert_eq!(
            rad_w_cm2(RadiativeModel::TauberSuttonAmat, 3e-4, 8_999.0, 3.0),
            0.0
        );
        // Brandis–Johnston's fit reaches zero continuously at its floor.
        let just_above = rad_w_cm2(RadiativeModel::BrandisJohnston, 3e-4, 8_937.5, 3.0);
        assert!(just_above > 0.0 && just_above < 0.1, "{just_above}");
    }

    #[test]
    fn amat_form_interpolates_between_whole_km_s_and_holds_above_16() {
        // f(10.5 km/s) on AMAT's nodes: (35 + 151)/2 = 93 (Tauber–Sutton's table has 81).
        let rn = 2.0;
        let q = rad_w_cm2(RadiativeModel::TauberSuttonAmat, 1e-4, 10_500.0, rn);
        let by_hand = 4.736e4 * rn.powf(0.6) * 1e-4f64.powf(1.22) * 93.0;
        assert!(rel(q, by_hand) < 1e-12, "{q} {by_hand}");
        let q16 = rad_w_cm2(RadiativeModel::TauberSuttonAmat, 1e-4, 16_000.0, rn);
        let q18 = rad_w_cm2(RadiativeModel::TauberSuttonAmat, 1e-4, 18_000.0, rn);
        assert_eq!(q16, q18);
    }

    #[test]
    fn fit_ranges() {
        let ts = Radiative::new(RadiativeModel::TauberSutton, 2.5);
        assert!(ts.in_range(11_000.0) && !ts.in_range(16_500.0));
        assert!(!Radiative::new(RadiativeModel::TauberSutton, 5.7).in_range(11_000.0));
        let bj = Radiative::new(RadiativeModel::BrandisJohnston, 5.7);
        assert!(bj.in_range(11_000.0) && !bj.in_range(9_200.0) && !bj.in_range(17_500.0));
        assert!(!Radiative::new(RadiativeModel::BrandisJohnston, 12.0).in_range(11_000.0));
        assert!(Radiative::new(RadiativeModel::None, 12.0).in_range(30_000.0));
    }

    #[test]
    fn tauber_sutton_table_is_interpolated_through_its_nodes_without_overshoot() {
        let t = TAUBER_SUTTON_F_EARTH;
        for &(v, f) in &t {
            assert!((tauber_sutton_f(v) - f).abs() < 1e-12 * f, "{v}");
        }
        let mut last = 0.0;
        for k in 0..=7_500 {
            let v = 8_500.0 + k as f64;
            let f = tauber_sutton_f(v);
            assert!(f >= last, "not monotone at {v}");
            last = f;
        }
        for w in t.windows(2) {
            let mid = tauber_sutton_f(0.5 * (w[0].0 + w[1].0));
            assert!(mid > w[0].1 && mid < w[1].1, "{mid} outside {:?}", w);
        }
    }
}
