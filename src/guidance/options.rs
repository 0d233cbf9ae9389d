//! The guidance settings a user may set, each declared once: its name, domain, unit, one-line
//! doc and where it goes. The campaign spec's `[guidance]` section, `reentry case`'s flags, the
//! Python module's keywords, their range checks and the docs all read this table, so a setting
//! exists in every front-end or in none.
//!
//! Names: `key` is the spec's (`[guidance] bank_rate_deg_s`), and the same name is the case
//! option and Python keyword (`bank_rate_deg_s`) and, in kebab case, the flag
//! (`--bank-rate-deg-s`): one name per setting everywhere. A case option that was renamed is
//! in [`RENAMED`]: the old name still works, with a message naming the new.

use super::predictor_corrector::GuidanceSettings;
use crate::kernel::control::ActuatorLimits;

/// One setting. Values are in edge units (degrees, W/cm²), the unit in the name.
pub struct Setting {
    /// The spec's key in `[guidance]`, the case option and the Python keyword.
    pub key: &'static str,
    /// Both ends included.
    pub lo: f64,
    pub hi: f64,
    /// For messages, with its leading space (" deg/s"), or empty.
    pub unit: &'static str,
    /// A whole number (the predictions a cycle).
    pub integer: bool,
    pub doc: &'static str,
    set: fn(&mut GuidanceSettings, &mut ActuatorLimits, f64),
}

impl Setting {
    /// Applies a value already checked against [`Setting::contains`].
    pub fn apply(&self, s: &mut GuidanceSettings, limits: &mut ActuatorLimits, v: f64) {
        (self.set)(s, limits, v)
    }

    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && (self.lo..=self.hi).contains(&v) && (!self.integer || v.fract() == 0.0)
    }
}

fn rad(deg: f64) -> f64 {
    deg.to_radians()
}

/// Every setting, in the order the docs and `reentry case --help` list them.
pub const SETTINGS: [Setting; 15] = [
    Setting {
        key: "cycle_s",
        lo: 0.1,
        hi: 60.0,
        unit: " s",
        integer: false,
        doc: "Guidance cycle, s (default 1; Apollo's law flies its own 2 s)",
        set: |s, _, v| s.cycle_s = v,
    },
    Setting {
        key: "activation_g",
        lo: 0.001,
        hi: 1.0,
        unit: " g",
        integer: false,
        doc: "Sensed load at which guidance starts, g (default 0.05)",
        set: |s, _, v| s.activation_g = v,
    },
    Setting {
        key: "final_bank_deg",
        lo: 0.0,
        hi: 180.0,
        unit: " deg",
        integer: false,
        doc: "Bank magnitude at the end of the guidance profile, deg (default 50)",
        set: |s, _, v| s.final_bank_rad = rad(v),
    },
    Setting {
        key: "end_speed_m_s",
        lo: 100.0,
        hi: 5000.0,
        unit: " m/s",
        integer: false,
        doc: "Speed at the end of the profile, below which the last command is held, m/s (default 800)",
        set: |s, _, v| s.end_speed_m_s = v,
    },
    Setting {
        key: "predictor_step_s",
        lo: 0.05,
        hi: 30.0,
        unit: " s",
        integer: false,
        doc: "The onboard predictor's longest step in the air, s (default 8)",
        set: |s, _, v| s.predictor_step_s = v,
    },
    Setting {
        key: "max_predictions",
        lo: 1.0,
        hi: 100.0,
        unit: "",
        integer: true,
        doc: "Predictions a guidance cycle at most (default 4)",
        set: |s, _, v| s.max_predictions = v as u32,
    },
    Setting {
        key: "deadband_high_deg",
        lo: 0.0,
        hi: 30.0,
        unit: " deg",
        integer: false,
        doc: "Crossrange deadband of the lateral logic at 11 km/s, deg of central angle (default 0.8)",
        set: |s, _, v| s.deadband_high_rad = rad(v),
    },
    Setting {
        key: "deadband_low_deg",
        lo: 0.0,
        hi: 30.0,
        unit: " deg",
        integer: false,
        doc: "Crossrange deadband at the end speed, deg (default 0.005; at most deadband_high_deg)",
        set: |s, _, v| s.deadband_low_rad = rad(v),
    },
    Setting {
        key: "estimator_gain",
        lo: 0.0,
        hi: 1.0,
        unit: "",
        integer: false,
        doc: "Weight of a new sensed-to-predicted drag ratio in the density estimate (default 0.1; 0: off)",
        set: |s, _, v| s.estimator_gain = v,
    },
    Setting {
        key: "g_limiter_fraction",
        lo: 0.0,
        hi: 1.0,
        unit: "",
        integer: false,
        doc: "Share of the g limit the load limiter holds the predicted peak to (default 0.95; 0: off)",
        set: |s, _, v| s.g_limiter_fraction = v,
    },
    Setting {
        key: "bank_rate_deg_s",
        lo: 0.1,
        hi: 360.0,
        unit: " deg/s",
        integer: false,
        doc: "Bank actuator's rate limit, deg/s (default 20)",
        set: |_, l, v| l.rate_rad_s = rad(v),
    },
    Setting {
        key: "bank_accel_deg_s2",
        lo: 0.1,
        hi: 3600.0,
        unit: " deg/s²",
        integer: false,
        doc: "Bank actuator's acceleration limit, deg/s² (default 10)",
        set: |_, l, v| l.accel_rad_s2 = rad(v),
    },
    Setting {
        key: "min_bank_deg",
        lo: 0.0,
        hi: 45.0,
        unit: " deg",
        integer: false,
        doc: "Lateral reserve: the corrector's bank stays this far from full lift up and down, deg (default 15)",
        set: |s, _, v| s.min_bank_rad = rad(v),
    },
    Setting {
        key: "heat_rate_limit_w_cm2",
        lo: 1.0,
        hi: 100_000.0,
        unit: " W/cm²",
        integer: false,
        doc: "Path limit: the predicted stagnation heat rate is held below this, W/cm² (default none)",
        set: |s, _, v| s.heat_rate_limit_w_m2 = v * crate::physics::heating::J_M2_PER_J_CM2,
    },
    Setting {
        key: "q_limit_pa",
        lo: 100.0,
        hi: 10_000_000.0,
        unit: " Pa",
        integer: false,
        doc: "Path limit: the predicted dynamic pressure is held below this, Pa (default none)",
        set: |s, _, v| s.dynamic_pressure_limit_pa = v,
    },
];

/// The cross-setting rule: the deadband at the end speed is not wider than at entry speed.
/// None when it holds; else the two widths, deg.
pub(crate) fn deadbands_crossed(s: &GuidanceSettings) -> Option<(f64, f64)> {
    (s.deadband_low_rad > s.deadband_high_rad).then(|| {
        (
            s.deadband_low_rad.to_degrees(),
            s.deadband_high_rad.to_degrees(),
        )
    })
}

/// The setting whose key is `key`.
pub(crate) fn by_key(key: &str) -> Option<usize> {
    SETTINGS.iter().position(|s| s.key == key)
}

/// Case options renamed, (old, new): each front-end still takes the old name and says the new
/// one. (The cycle was `guidance_cycle_s` among a case's options, `cycle_s` in the spec.)
pub const RENAMED: [(&str, &str); 1] = [("guidance_cycle_s", "cycle_s")];

#[cfg(test)]
mod tests {
    use super::*;

    /// Each setting lands on its own field and nowhere else (values checked by hand against the
    /// units: degrees to radians, W/cm² to W/m²).
    #[test]
    fn each_setting_sets_its_own_field() {
        let base = (GuidanceSettings::default(), ActuatorLimits::default());
        let mut seen = std::collections::HashSet::new();
        for s in &SETTINGS {
            assert!(seen.insert(s.key), "{} twice", s.key);
            assert!(s.contains(s.lo) && s.contains(s.hi) && !s.contains(f64::NAN));
            assert!(!s.contains(s.hi * 1.5 + 1.0), "{}", s.key);
            let (mut g, mut l) = base;
            s.apply(&mut g, &mut l, s.hi);
            assert!(g != base.0 || l != base.1, "{} changed nothing", s.key);
        }
        let (mut g, mut l) = base;
        SETTINGS[by_key("bank_rate_deg_s").unwrap()].apply(&mut g, &mut l, 180.0);
        assert_eq!((g, l.rate_rad_s), (base.0, std::f64::consts::PI));
        SETTINGS[by_key("heat_rate_limit_w_cm2").unwrap()].apply(&mut g, &mut l, 2.0);
        assert_eq!(g.heat_rate_limit_w_m2, 2.0e4);
        assert!(by_key("cycle_s").is_some() && by_key("guidance_cycle_s").is_none());
        assert!(!SETTINGS[by_key("max_predictions").unwrap()].contains(2.5));
    }
}
