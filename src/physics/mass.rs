//! Mass of the two-person crew vehicle, scaled from the Orion Crew Module (paper Section V.C,
//! Eqs. 17–20).
//!
//! ```text
//! m_CM,dry = m_Orion (0.58 · 0.8545 + 0.42) − 272.52            = 9048.6 kg    (18)
//! m_CM,wet = (m_Orion,wet / m_Orion,dry) · m_CM,dry              = 9229.57 kg   (19)
//! m_total  = m_CM,wet + (m_ESM,wet / m_Orion,wet) · m_CM,wet     = 23053.8 kg   (20)
//! ```
//!
//! 58 % of Orion's mass (structure, protection, power and "other" systems) scales with the
//! vehicle's size, the remaining 42 % (payload, communications, avionics) does not, and the
//! 272.52 kg of Eq. 17 (two crew members with their supplies for 14 days) is removed because the
//! vehicle carries two people instead of Orion's four.
//!
//! The entry vehicle is the crew module alone (the service module separates before entry
//! interface), so the entry mass is [`crew_module_wet_mass_kg`]; `total_kg` is the stack before
//! separation.

/// Orion's mass as used in Eq. 18 (kg). DERIVED: the paper does not print it.
///
/// Eq. 18 solved for m_Orion with the printed dry mass:
///
/// ```text
/// m_Orion = (9048.6 + 272.52) / (0.58 · 0.8545 + 0.42) = 9321.12 / 0.91561 = 10180.2296 kg
/// ```
///
/// The dry mass is printed to 0.1 kg (±0.05 kg), which fixes m_Orion only to ±0.05 / 0.91561 =
/// ±0.055 kg, so two decimals keep all the information there is: 10180.23 kg, with which Eq. 18
/// gives 9048.6002 kg.
pub const DERIVED_ORION_MASS_KG: f64 = 10180.23;

/// Orion's wet-to-dry mass ratio m_Orion,wet / m_Orion,dry of Eq. 19. DERIVED: not printed.
///
/// ```text
/// 9229.57 / 9048.6 = 1.0199998
/// ```
///
/// The two printed masses (±0.005 kg and ±0.05 kg) bound the ratio to [1.019994, 1.020006];
/// the ratio is therefore kept as exactly 1.02, and 9048.6 · 1.02 = 9229.572 kg.
pub const DERIVED_ORION_WET_TO_DRY: f64 = 1.02;

/// Ratio of the European Service Module's wet mass to Orion's wet mass, m_ESM,wet / m_Orion,wet,
/// of Eq. 20. DERIVED: not printed.
///
/// ```text
/// m_total / m_CM,wet − 1 = 23053.8 / 9229.572 − 1 = 1.4978190
/// ```
///
/// With the printed total good to ±0.05 kg the ratio lies in [1.4978135, 1.4978244] (width
/// 1.1e-5), so the sixth decimal is the last meaningful one: 1.497819.
pub const DERIVED_ESM_TO_ORION_WET: f64 = 1.497819;

/// Inputs of the mass chain, Eqs. 17–20.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassInputs {
    /// Orion's mass m_Orion in Eq. 18 (kg); derived, see [`DERIVED_ORION_MASS_KG`].
    pub orion_mass_kg: f64,
    /// Fraction of Orion's mass that scales with the vehicle's size (0.58, from the MIT mass
    /// breakdown cited by the paper).
    pub scalable_fraction: f64,
    /// Size of the new crew vehicle relative to Orion, 0.8545 as printed.
    ///
    /// The volumes of Eq. 16 give 26.42 / 30.89 = 0.8553 (26.415 / 30.89 = 0.8551 unrounded), not
    /// 0.8545. The paper's printed value is kept because it is the one that produces the printed
    /// 9048.6 kg; the difference is worth 10180 · 0.58 · (0.8553 − 0.8545) ≈ 4.7 kg of dry mass
    /// (3.7 kg with 0.8551).
    pub size_ratio: f64,
    /// Mass of the two crew members with their supplies for the 14-day mission, Eq. 17 as given
    /// (272.52 kg); it is subtracted in Eq. 18.
    pub human_mass_kg: f64,
    /// m_Orion,wet / m_Orion,dry of Eq. 19; derived, see [`DERIVED_ORION_WET_TO_DRY`].
    pub orion_wet_to_dry: f64,
    /// m_ESM,wet / m_Orion,wet of Eq. 20; derived, see [`DERIVED_ESM_TO_ORION_WET`].
    pub esm_to_orion_wet: f64,
}

impl Default for MassInputs {
    /// The paper's values, with the three unprinted quantities back-derived from its results.
    fn default() -> Self {
        Self {
            orion_mass_kg: DERIVED_ORION_MASS_KG,
            scalable_fraction: 0.58,
            size_ratio: 0.8545,
            human_mass_kg: 272.52,
            orion_wet_to_dry: DERIVED_ORION_WET_TO_DRY,
            esm_to_orion_wet: DERIVED_ESM_TO_ORION_WET,
        }
    }
}

/// Results of the mass chain (kg).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassChain {
    /// Crew module dry mass, Eq. 18.
    pub cm_dry_kg: f64,
    /// Crew module wet mass, Eq. 19: the entry mass.
    pub cm_wet_kg: f64,
    /// Crew module plus its service module, Eq. 20: the mass before separation.
    pub total_kg: f64,
}

impl MassInputs {
    /// Evaluates Eqs. 18–20.
    pub fn chain(&self) -> MassChain {
        // Eq. 18: the scalable fraction shrinks with the vehicle, the rest is kept, two crew are removed.
        let cm_dry_kg = self.orion_mass_kg
            * (self.scalable_fraction * self.size_ratio + (1.0 - self.scalable_fraction))
            - self.human_mass_kg;
        // Eq. 19
        let cm_wet_kg = self.orion_wet_to_dry * cm_dry_kg;
        // Eq. 20
        let total_kg = cm_wet_kg + self.esm_to_orion_wet * cm_wet_kg;
        MassChain {
            cm_dry_kg,
            cm_wet_kg,
            total_kg,
        }
    }
}

/// Crew module wet mass with the paper's inputs (Eq. 19, ≈ 9229.57 kg): the mass of every
/// built-in entry vehicle.
pub fn crew_module_wet_mass_kg() -> f64 {
    MassInputs::default().chain().cm_wet_kg
}
