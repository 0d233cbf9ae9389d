//! Stagnation-point convective heating (Section IV.C).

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
pub fn tps_mass_fraction_pct(heat_load_j_cm2: f64) -> f64 {
    0.091 * heat_load_j_cm2.max(0.0).powf(0.51575)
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
}
