//! Hypersonic aerodynamic coefficients from Newtonian flow (paper Section V.D, Eqs. 21–26).
//!
//! Everything here is dimensionless or SI; angles are in radians.
//!
//! # Body axes and sign convention
//!
//! `C_A` is the force coefficient along the axis of rotational symmetry (positive pushing the body
//! backwards, i.e. drag-like at α = 0) and `C_N` the coefficient perpendicular to it. The paper
//! rotates them into wind axes with Eqs. 21–22:
//!
//! ```text
//! C_L = C_N cos α − C_A sin α        (21)
//! C_D = C_N sin α + C_A cos α        (22)
//! ```
//!
//! For the blunt bodies of the paper `C_N` is small and `C_A` large, so the lift is dominated by
//! `−C_A sin α`: a **negative** angle of attack gives **positive** lift (the paper flies the
//! truncated sphere at α = −3.52°, giving L/D ≈ +0.056). This is the usual behaviour of capsules,
//! whose lift comes from tilting the heat shield, not from the normal force.
//!
//! # Validity
//!
//! The closed forms assume that the whole forebody is wetted (no Newtonian "shadow"):
//! for a sphere cone the leeward cone generator must face the flow, |α| ≤ δ_c; for a truncated
//! sphere (a spherical cap of half-angle μ_b) the leeward rim must, |α| ≤ 90° − μ_b. Outside these
//! ranges the formulas are still evaluated as printed, but they are no longer Newtonian results.

/// Lift and drag coefficients of a vehicle at one angle of attack.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroCoefficients {
    /// Lift coefficient C_L (positive = lift "up", towards the local vertical at zero bank).
    pub c_l: f64,
    /// Drag coefficient C_D.
    pub c_d: f64,
}

impl AeroCoefficients {
    /// Rotates body-axis coefficients into wind axes with Eqs. 21–22.
    pub fn from_axial_normal(c_a: f64, c_n: f64, alpha_rad: f64) -> Self {
        let (c_l, c_d) = lift_drag(c_a, c_n, alpha_rad);
        Self { c_l, c_d }
    }

    /// Lift-to-drag ratio L/D = C_L / C_D.
    pub fn lift_to_drag(&self) -> f64 {
        self.c_l / self.c_d
    }
}

/// Eqs. 21–22: lift and drag coefficients `(C_L, C_D)` from the axial and normal coefficients.
pub fn lift_drag(c_a: f64, c_n: f64, alpha_rad: f64) -> (f64, f64) {
    let (s, c) = alpha_rad.sin_cos();
    let c_l = c_n * c - c_a * s; // Eq. 21
    let c_d = c_n * s + c_a * c; // Eq. 22
    (c_l, c_d)
}

/// Eqs. 23–24: axial and normal coefficients `(C_A, C_N)` of a sphere-capped (blunted) cone,
/// exactly as printed in the paper.
///
/// * `half_angle_rad` — cone half angle δ_c,
/// * `nose_radius_m`, `base_radius_m` — r_n and r_b (only their ratio matters),
/// * `cp_max` — stagnation pressure coefficient C_p,max (2 for classical Newtonian flow).
///
/// ```text
/// C_A = C_p,max [ ½ (1 − sin⁴δ_c)(r_n/r_b)²
///               + (sin²δ_c cos²α + ½ cos²δ_c sin²α)(1 − (r_n/r_b)² cos²δ_c) ]      (23)
/// C_N = C_p,max (1 − (r_n/r_b)² cos²δ_c) cos²δ_c sin α cos α                         (24)
/// ```
///
/// Limits: a sharp cone (r_n → 0) gives C_A(0) = C_p,max sin²δ_c; δ_c → 90° (a flat disc) gives
/// C_A = C_p,max cos²α and C_N = 0.
pub fn sphere_cone_axial_normal(
    alpha_rad: f64,
    half_angle_rad: f64,
    nose_radius_m: f64,
    base_radius_m: f64,
    cp_max: f64,
) -> (f64, f64) {
    let (sa, ca) = alpha_rad.sin_cos();
    let (sd, cd) = half_angle_rad.sin_cos();
    let ratio = nose_radius_m / base_radius_m;
    let ratio2 = ratio * ratio;
    let (sa2, ca2) = (sa * sa, ca * ca);
    let (sd2, cd2) = (sd * sd, cd * cd);
    // Fraction of the base area covered by the conical frustum, 1 − (r_n/r_b)² cos²δ_c.
    let cone_fraction = 1.0 - ratio2 * cd2;
    // Eq. 23
    let c_a =
        cp_max * (0.5 * (1.0 - sd2 * sd2) * ratio2 + (sd2 * ca2 + 0.5 * cd2 * sa2) * cone_fraction);
    // Eq. 24
    let c_n = cp_max * cone_fraction * (cd2 * sa * ca);
    (c_a, c_n)
}

/// Eqs. 25–26: axial and normal coefficients `(C_A, C_N)` of a truncated sphere (a spherical cap
/// whose rim is at the angle μ_b from the symmetry axis, `base_latitude_rad`).
///
/// As printed, Eqs. 25–26 carry no C_p,max: they are the Newtonian result for C_p,max = 2
/// (a hemisphere, μ_b = 90°, gives C_A(0) = 1, and a flat plate, μ_b → 0, gives
/// C_A(0) = 2 = C_p,max). Newtonian pressure is proportional to C_p,max, so the printed
/// expressions are multiplied by `cp_max / 2`; with `cp_max = 2` they are the paper's equations.
///
/// ```text
/// C_A = (C_p,max/2) [ ½ sin²α sin²μ_b + (1 + cos²μ_b) cos²α ]     (25)
/// C_N = (C_p,max/2) sin α cos α sin²μ_b                            (26)
/// ```
pub fn truncated_sphere_axial_normal(
    alpha_rad: f64,
    base_latitude_rad: f64,
    cp_max: f64,
) -> (f64, f64) {
    let (sa, ca) = alpha_rad.sin_cos();
    let (sm, cm) = base_latitude_rad.sin_cos();
    let (sa2, ca2) = (sa * sa, ca * ca);
    let (sm2, cm2) = (sm * sm, cm * cm);
    let scale = 0.5 * cp_max;
    let c_a = scale * (0.5 * sa2 * sm2 + (1.0 + cm2) * ca2); // Eq. 25
    let c_n = scale * (sa * ca * sm2); // Eq. 26
    (c_a, c_n)
}
