//! Tabulated states, interpolated between nodes by cubic Hermite polynomials on position and
//! velocity (C1 across nodes; position error ~ h⁴ |x⁗| / 384, below 1 cm for the Moon at 1 h
//! spacing and ~10 m at 6 h), or linearly in position as the paper did.

use nalgebra::Vector3;

use super::{EphemerisState, MoonEphemeris};

/// How a table is interpolated between nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Cubic Hermite on positions and velocities (default).
    #[default]
    Hermite,
    /// Linear in position, the paper's method (velocity: the chord's slope).
    Linear,
}

/// States at increasing times (TDB seconds since J2000).
#[derive(Clone, Debug, PartialEq)]
pub struct HermiteTable {
    times: Vec<f64>,
    positions: Vec<Vector3<f64>>,
    velocities: Vec<Vector3<f64>>,
    /// Node spacing when uniform (to 1e-9 relative), for an O(1) look-up.
    uniform_step: Option<f64>,
    interpolation: Interpolation,
    source: String,
}

/// Why a table cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TableError {
    #[error("a table needs at least two nodes, got {0}")]
    TooFewNodes(usize),
    #[error("node times must increase strictly: node {index} at {t} s is not after {previous} s")]
    NotIncreasing { index: usize, t: f64, previous: f64 },
    #[error("node {0} holds a non-finite value")]
    NonFinite(usize),
}

impl HermiteTable {
    /// A table from nodes; `velocities` may be `None`, in which case they are estimated from
    /// the positions (three-point differences, second order on a non-uniform grid).
    pub fn new(
        times: Vec<f64>,
        positions: Vec<Vector3<f64>>,
        velocities: Option<Vec<Vector3<f64>>>,
        source: String,
    ) -> Result<Self, TableError> {
        let n = times.len();
        if n < 2 || positions.len() != n {
            return Err(TableError::TooFewNodes(n.min(positions.len())));
        }
        for i in 0..n {
            if !times[i].is_finite() || positions[i].iter().any(|x| !x.is_finite()) {
                return Err(TableError::NonFinite(i));
            }
            if i > 0 && times[i] <= times[i - 1] {
                return Err(TableError::NotIncreasing {
                    index: i,
                    t: times[i],
                    previous: times[i - 1],
                });
            }
        }
        let velocities = match velocities {
            Some(v) => {
                if v.len() != n {
                    return Err(TableError::TooFewNodes(v.len()));
                }
                if let Some(i) = v.iter().position(|x| x.iter().any(|c| !c.is_finite())) {
                    return Err(TableError::NonFinite(i));
                }
                v
            }
            None => estimate_velocities(&times, &positions),
        };
        let step = (times[n - 1] - times[0]) / (n - 1) as f64;
        let uniform = times
            .iter()
            .enumerate()
            .all(|(i, &t)| (t - (times[0] + step * i as f64)).abs() <= 1e-9 * step.abs().max(1.0));
        Ok(Self {
            times,
            positions,
            velocities,
            uniform_step: uniform.then_some(step),
            interpolation: Interpolation::Hermite,
            source,
        })
    }

    /// Tabulates `source` from `t0` to `t1` (TDB s) every `step_s` (the last node at or after
    /// `t1`).
    pub fn sample<E: MoonEphemeris + ?Sized>(source: &E, t0: f64, t1: f64, step_s: f64) -> Self {
        let n = (((t1 - t0) / step_s).ceil() as usize).max(1) + 1;
        let mut times = Vec::with_capacity(n);
        let mut positions = Vec::with_capacity(n);
        let mut velocities = Vec::with_capacity(n);
        for i in 0..n {
            let t = t0 + step_s * i as f64;
            let s = source.state(t);
            times.push(t);
            positions.push(s.position_m);
            velocities.push(s.velocity_m_s);
        }
        let mut table = Self::new(
            times,
            positions,
            Some(velocities),
            format!("{} (tabulated every {} s)", source.describe(), step_s),
        )
        .expect("a sampled table has increasing times and finite states");
        table.uniform_step = Some(step_s);
        table
    }

    pub fn with_interpolation(mut self, interpolation: Interpolation) -> Self {
        self.interpolation = interpolation;
        self
    }

    /// First and last node time.
    pub fn span(&self) -> (f64, f64) {
        (self.times[0], self.times[self.times.len() - 1])
    }

    pub fn len(&self) -> usize {
        self.times.len()
    }

    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Whether `t` lies within the table (no extrapolation beyond a node).
    pub fn covers(&self, t: f64) -> bool {
        let (a, b) = self.span();
        t >= a && t <= b
    }

    /// Index of the interval holding `t` (clamped to the ends).
    #[inline]
    fn interval(&self, t: f64) -> usize {
        let last = self.times.len() - 2;
        match self.uniform_step {
            Some(h) => {
                let k = ((t - self.times[0]) / h).floor();
                if k <= 0.0 {
                    0
                } else {
                    (k as usize).min(last)
                }
            }
            None => self
                .times
                .partition_point(|&x| x <= t)
                .saturating_sub(1)
                .min(last),
        }
    }

    /// Interpolated state at `t` (beyond the ends the end polynomials are extended).
    #[inline]
    pub(crate) fn eval(&self, t: f64) -> EphemerisState {
        let i = self.interval(t);
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let h = t1 - t0;
        let s = (t - t0) / h;
        let (p0, p1) = (&self.positions[i], &self.positions[i + 1]);
        match self.interpolation {
            Interpolation::Linear => EphemerisState {
                position_m: p0 + (p1 - p0) * s,
                velocity_m_s: (p1 - p0) / h,
            },
            Interpolation::Hermite => {
                let (v0, v1) = (&self.velocities[i], &self.velocities[i + 1]);
                let s2 = s * s;
                let s3 = s2 * s;
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                let d00 = (6.0 * s2 - 6.0 * s) / h;
                let d10 = 3.0 * s2 - 4.0 * s + 1.0;
                let d01 = (-6.0 * s2 + 6.0 * s) / h;
                let d11 = 3.0 * s2 - 2.0 * s;
                EphemerisState {
                    position_m: p0 * h00 + v0 * (h10 * h) + p1 * h01 + v1 * (h11 * h),
                    velocity_m_s: p0 * d00 + v0 * d10 + p1 * d01 + v1 * d11,
                }
            }
        }
    }

    /// The nodes: (time, position, velocity).
    pub fn node(&self, i: usize) -> (f64, Vector3<f64>, Vector3<f64>) {
        (self.times[i], self.positions[i], self.velocities[i])
    }
}

impl MoonEphemeris for HermiteTable {
    fn state(&self, tdb_s: f64) -> EphemerisState {
        self.eval(tdb_s)
    }

    fn describe(&self) -> String {
        let how = match self.interpolation {
            Interpolation::Hermite => "Hermite",
            Interpolation::Linear => "linear",
        };
        format!("{}, {} interpolation", self.source, how)
    }
}

/// Three-point derivative estimates at every node (one-sided at the ends).
fn estimate_velocities(t: &[f64], p: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let n = t.len();
    if n == 2 {
        let v = (p[1] - p[0]) / (t[1] - t[0]);
        return vec![v, v];
    }
    // Derivative at t[k] of the parabola through nodes a, b, c.
    let parabola = |a: usize, b: usize, c: usize, k: usize| {
        let (ta, tb, tc, tk) = (t[a], t[b], t[c], t[k]);
        let la = (2.0 * tk - tb - tc) / ((ta - tb) * (ta - tc));
        let lb = (2.0 * tk - ta - tc) / ((tb - ta) * (tb - tc));
        let lc = (2.0 * tk - ta - tb) / ((tc - ta) * (tc - tb));
        p[a] * la + p[b] * lb + p[c] * lc
    };
    (0..n)
        .map(|k| match k {
            0 => parabola(0, 1, 2, 0),
            _ if k == n - 1 => parabola(n - 3, n - 2, n - 1, n - 1),
            _ => parabola(k - 1, k, k + 1, k),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform circular motion: x = R cos ωt, y = R sin ωt.
    fn circle(t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (r, w) = (3.844e8, 2.66e-6);
        let (s, c) = (w * t).sin_cos();
        (
            Vector3::new(r * c, r * s, 0.0),
            Vector3::new(-r * w * s, r * w * c, 0.0),
        )
    }

    #[test]
    fn hermite_is_exact_for_cubics_and_tight_on_a_circle() {
        let times: Vec<f64> = (0..50).map(|i| i as f64 * 21_600.0).collect();
        let (p, v): (Vec<_>, Vec<_>) = times.iter().map(|&t| circle(t)).unzip();
        let table = HermiteTable::new(times, p, Some(v), "circle".into()).unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..400 {
            let t = 1234.5 + k as f64 * 2_500.0;
            let e = table.eval(t);
            worst = worst.max((e.position_m - circle(t).0).norm());
        }
        // Error bound h⁴ ω⁴ R / 384 = (21600 · 2.66e-6)⁴ · 3.844e8 / 384 ≈ 11 m.
        assert!(worst < 12.0, "{worst}");

        let cubic = |t: f64| Vector3::new(t * t * t - 2.0 * t, 0.5 * t * t, 7.0);
        let dcubic = |t: f64| Vector3::new(3.0 * t * t - 2.0, t, 0.0);
        let ts = vec![0.0, 0.7, 2.0, 2.5];
        let table = HermiteTable::new(
            ts.clone(),
            ts.iter().map(|&t| cubic(t)).collect(),
            Some(ts.iter().map(|&t| dcubic(t)).collect()),
            "cubic".into(),
        )
        .unwrap();
        for t in [0.1, 1.3, 2.2, 2.49] {
            let e = table.eval(t);
            assert!((e.position_m - cubic(t)).norm() < 1e-12);
            assert!((e.velocity_m_s - dcubic(t)).norm() < 1e-12);
        }
    }

    #[test]
    fn bad_tables_are_refused() {
        let p = vec![Vector3::zeros(); 3];
        assert!(HermiteTable::new(vec![0.0, 1.0, 1.0], p.clone(), None, String::new()).is_err());
        assert!(HermiteTable::new(vec![0.0], vec![Vector3::zeros()], None, String::new()).is_err());
        assert!(HermiteTable::new(vec![0.0, 1.0, 2.0], p, None, String::new()).is_ok());
    }
}
