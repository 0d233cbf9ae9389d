//! Vehicle characterization (paper Section V): Newtonian coefficients, the mass chain, the
//! built-in vehicles, parachutes and user-defined vehicles.
//!
//! Expected values are the paper's printed numbers, the independent AMAT reference
//! (shared/reference/README.md) or hand calculations written out next to each check.

use reentry::campaign::spec::{VehicleDef, VehicleError};
use reentry::dynamics::entry::Canopy;
use reentry::kernel::{simulate, EntryCase, EntryInterface, EntryVehicle, KernelSettings, Status};
use reentry::physics::aero::{
    lift_drag, sphere_cone_axial_normal, truncated_sphere_axial_normal, AeroCoefficients,
};
use reentry::physics::atmosphere::standard_table;
use reentry::physics::mass::{crew_module_wet_mass_kg, MassInputs};
use reentry::physics::vehicle::{
    builtin, inflation_fraction, Parachutes, Shape, ShapeKind, Vehicle, BUILTIN_NAMES,
};

fn close(actual: f64, expected: f64, tol: f64) {
    assert!(
        (actual - expected).abs() <= tol,
        "expected {expected} ± {tol}, got {actual} (off by {:e})",
        actual - expected
    );
}

fn close_rel(actual: f64, expected: f64, rel: f64) {
    assert!(
        ((actual - expected) / expected).abs() <= rel,
        "expected {expected} to {rel:e} relative, got {actual} (relative error {:e})",
        (actual - expected) / expected
    );
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

// ---------------------------------------------------------------------------------------------
// Eqs. 21–22
// ---------------------------------------------------------------------------------------------

#[test]
fn lift_drag_rotation() {
    // α = 0: wind and body axes coincide.
    let (c_l, c_d) = lift_drag(1.5, 0.2, 0.0);
    close(c_l, 0.2, 1e-15);
    close(c_d, 1.5, 1e-15);
    // α = 90°: C_L = −C_A, C_D = C_N.
    let (c_l, c_d) = lift_drag(1.5, 0.2, deg(90.0));
    close(c_l, -1.5, 1e-15);
    close(c_d, 0.2, 1e-15);
    // α = 30°, C_A = 1, C_N = 0: C_L = −sin 30° = −0.5, C_D = cos 30° = 0.8660254.
    let (c_l, c_d) = lift_drag(1.0, 0.0, deg(30.0));
    close(c_l, -0.5, 1e-15);
    close(c_d, 0.866_025_403_8, 1e-10);

    let ac = AeroCoefficients::from_axial_normal(1.0, 0.0, deg(-30.0));
    close(ac.c_l, 0.5, 1e-15);
    close(ac.lift_to_drag(), 0.5 / 0.866_025_403_8, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Truncated sphere, Eqs. 25–26
// ---------------------------------------------------------------------------------------------

#[test]
fn truncated_sphere_at_zero_alpha() {
    // μ_b = 24.55°: cos μ_b = 0.909599, cos² μ_b = 0.827370, C_A(0) = 1 + cos² μ_b = 1.827370.
    let (c_a, c_n) = truncated_sphere_axial_normal(0.0, deg(24.55), 2.0);
    close(c_a, 1.8274, 1e-4);
    close(c_n, 0.0, 1e-15);
    let (c_l, c_d) = lift_drag(c_a, c_n, 0.0);
    close(c_l, 0.0, 1e-15);
    close(c_d, c_a, 1e-15);
}

#[test]
fn truncated_sphere_hemisphere_limit() {
    // μ_b = 90°: C_A = ½ sin²α + cos²α, C_N = sin α cos α.
    let (c_a, c_n) = truncated_sphere_axial_normal(0.0, deg(90.0), 2.0);
    close(c_a, 1.0, 1e-15);
    close(c_n, 0.0, 1e-15);
    // α = 30°: C_A = ½ · 0.25 + 0.75 = 0.875, C_N = 0.5 · 0.8660254 = 0.4330127.
    let (c_a, c_n) = truncated_sphere_axial_normal(deg(30.0), deg(90.0), 2.0);
    close(c_a, 0.875, 1e-12);
    close(c_n, 0.433_012_701_9, 1e-10);
}

#[test]
fn truncated_sphere_flat_plate_limit() {
    // μ_b → 0: C_A = 2 cos²α = C_p,max cos²α, C_N = 0.
    let (c_a, c_n) = truncated_sphere_axial_normal(0.0, 1e-9, 2.0);
    close(c_a, 2.0, 1e-12);
    close(c_n, 0.0, 1e-12);
    // α = 20°: 2 cos² 20° = 2 · 0.883022 = 1.766044.
    let (c_a, c_n) = truncated_sphere_axial_normal(deg(20.0), 1e-9, 2.0);
    close(c_a, 1.766_044_443, 1e-8);
    close(c_n, 0.0, 1e-12);
}

#[test]
fn truncated_sphere_scales_with_cp_max() {
    // Hemisphere with C_p,max = 1.84: C_A(0) = 1.84 / 2 = 0.92.
    let (c_a, _) = truncated_sphere_axial_normal(0.0, deg(90.0), 1.84);
    close(c_a, 0.92, 1e-12);
    // Flat plate: C_A(0) = C_p,max.
    let (c_a, _) = truncated_sphere_axial_normal(0.0, 1e-9, 1.84);
    close(c_a, 1.84, 1e-12);
}

#[test]
fn truncated_sphere_at_paper_alpha_matches_amat_reference() {
    // α = −3.52°: sin α = −0.0613970, cos α = 0.9981134; sin²α = 0.0037696, cos²α = 0.9962303.
    // μ_b = 24.55°: sin²μ_b = 0.1726296, 1 + cos²μ_b = 1.8273704.
    // C_A = ½ · 0.0037696 · 0.1726296 + 1.8273704 · 0.9962303 = 0.0003254 + 1.8204819 = 1.8208073
    // C_N = −0.0613970 · 0.9981134 · 0.1726296                                        = −0.0105789
    // C_L = C_N cos α − C_A sin α = −0.0105590 + 0.1117921 = 0.1012331
    // C_D = C_N sin α + C_A cos α =  0.0006495 + 1.8173723 = 1.8180218
    // L/D = 0.1012331 / 1.8180218 = 0.055683
    // AMAT reference: C_D = 1.818, L/D = 0.0557.
    let alpha = deg(-3.52);
    let (c_a, c_n) = truncated_sphere_axial_normal(alpha, deg(24.55), 2.0);
    close(c_a, 1.820_807_3, 1e-6);
    close(c_n, -0.010_578_9, 1e-6);
    let ac = AeroCoefficients::from_axial_normal(c_a, c_n, alpha);
    close(ac.c_l, 0.101_233_1, 1e-6);
    close_rel(ac.c_d, 1.818, 1e-3);
    close_rel(ac.lift_to_drag(), 0.0557, 1e-3);
    // Negative α gives positive lift for the blunt body.
    assert!(ac.c_l > 0.0);
    let v = builtin("truncated-sphere").unwrap();
    assert_eq!(v.coefficients(alpha), ac);
}

// ---------------------------------------------------------------------------------------------
// Sphere cone, Eqs. 23–24
// ---------------------------------------------------------------------------------------------

#[test]
fn sharp_cone_limit() {
    // r_n → 0: C_A(0) = C_p,max sin²δ_c; δ_c = 30°: 2 · 0.25 = 0.5.
    let (c_a, c_n) = sphere_cone_axial_normal(0.0, deg(30.0), 0.0, 1.0, 2.0);
    close(c_a, 0.5, 1e-12);
    close(c_n, 0.0, 1e-15);
    // At α = 10° it must agree with the classical Newtonian sharp cone,
    //   C_A = 2 sin²δ + sin²α (1 − 3 sin²δ) = 0.5 + 0.0301537 · 0.25 = 0.5075384,
    //   C_N = cos²δ sin 2α                  = 0.75 · 0.3420201       = 0.2565151.
    let (c_a, c_n) = sphere_cone_axial_normal(deg(10.0), deg(30.0), 0.0, 1.0, 2.0);
    close(c_a, 0.507_538_4, 1e-7);
    close(c_n, 0.256_515_1, 1e-7);
}

#[test]
fn sphere_cone_flat_disc_limit() {
    // δ_c = 90° (a flat disc): C_A = C_p,max cos²α, C_N = 0, whatever the nose radius.
    let (c_a, c_n) = sphere_cone_axial_normal(deg(20.0), deg(90.0), 0.5, 1.0, 2.0);
    close(c_a, 1.766_044_443, 1e-8);
    close(c_n, 0.0, 1e-12);
}

#[test]
fn sphere_cone_nose_equal_base_radius() {
    // r_n = r_b: C_A(0) = C_p,max [½(1 − sin⁴δ) + sin²δ (1 − cos²δ)] = (C_p,max/2)(1 + sin⁴δ);
    // δ_c = 45°: sin⁴δ = 0.25, C_A(0) = 1.25.
    let (c_a, c_n) = sphere_cone_axial_normal(0.0, deg(45.0), 2.0, 2.0, 2.0);
    close(c_a, 1.25, 1e-12);
    close(c_n, 0.0, 1e-15);
}

#[test]
fn sphere_cone_builtins_at_zero_alpha() {
    // 45°: r_n/r_b = 0.5, (r_n/r_b)² = 0.25, sin²δ = cos²δ = 0.5, sin⁴δ = 0.25:
    //   C_A = 2 [½ · 0.75 · 0.25 + 0.5 · (1 − 0.25 · 0.5)] = 2 [0.09375 + 0.4375] = 1.0625.
    let v45 = builtin("sphere-cone-45").unwrap();
    let ac = v45.coefficients(0.0);
    close(ac.c_d, 1.0625, 1e-12);
    close(ac.c_l, 0.0, 1e-15);
    // 60°: r_n/r_b = 1.40/2.31 = 0.606061, (r_n/r_b)² = 0.367309, sin²δ = 0.75, cos²δ = 0.25,
    //   sin⁴δ = 0.5625:
    //   C_A = 2 [½ · 0.4375 · 0.367309 + 0.75 · (1 − 0.367309 · 0.25)]
    //       = 2 [0.080349 + 0.681130] = 1.522957.
    let v60 = builtin("sphere-cone-60").unwrap();
    let ac = v60.coefficients(0.0);
    close(ac.c_d, 1.522_957, 2e-6);
    close(ac.c_l, 0.0, 1e-15);
    // Negative α gives positive lift for the cones too.
    assert!(v45.coefficients(deg(-5.0)).c_l > 0.0);
    assert!(v60.coefficients(deg(-5.0)).c_l > 0.0);
}

// ---------------------------------------------------------------------------------------------
// Mass chain, Eqs. 17–20
// ---------------------------------------------------------------------------------------------

#[test]
fn mass_chain_reproduces_printed_values() {
    let m = MassInputs::default().chain();
    close(m.cm_dry_kg, 9048.6, 0.05); // Eq. 18, printed to 0.1 kg
    close(m.cm_wet_kg, 9229.57, 0.005); // Eq. 19, printed to 0.01 kg
    close(m.total_kg, 23053.8, 0.05); // Eq. 20, printed to 0.1 kg
    assert_eq!(crew_module_wet_mass_kg(), m.cm_wet_kg);
}

#[test]
fn mass_inputs_are_the_papers() {
    let i = MassInputs::default();
    assert_eq!(i.scalable_fraction, 0.58);
    assert_eq!(i.size_ratio, 0.8545);
    assert_eq!(i.human_mass_kg, 272.52);
    // Back-derived by hand from the printed results:
    // m_Orion = (9048.6 + 272.52) / (0.58 · 0.8545 + 0.42) = 9321.12 / 0.91561 = 10180.23 kg,
    // wet/dry = 9229.57 / 9048.6 = 1.0200, ESM/Orion = 23053.8 / 9229.57 − 1 = 1.49782.
    close(i.orion_mass_kg, 10180.23, 0.06);
    close(i.orion_wet_to_dry, 1.02, 1e-5);
    close(i.esm_to_orion_wet, 1.49782, 1e-5);
}

#[test]
fn mass_chain_responds_to_inputs() {
    // Two more kilograms of crew mass remove two kilograms of dry mass, 2.04 kg of wet mass.
    let base = MassInputs::default().chain();
    let heavier = MassInputs {
        human_mass_kg: 274.52,
        ..MassInputs::default()
    }
    .chain();
    close(base.cm_dry_kg - heavier.cm_dry_kg, 2.0, 1e-9);
    close(base.cm_wet_kg - heavier.cm_wet_kg, 2.04, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Built-in vehicles
// ---------------------------------------------------------------------------------------------

#[test]
fn builtin_names_resolve() {
    for name in BUILTIN_NAMES {
        let v = builtin(name).unwrap_or_else(|| panic!("{name} is not a built-in"));
        assert_eq!(v.name, name);
        close(v.mass_kg, 9229.57, 0.005);
        assert_eq!(v.cp_max, 2.0);
        assert_eq!(v.parachutes, Parachutes::default());
    }
    assert!(builtin("orion").is_none());
}

#[test]
fn builtin_sphere_cones_match_table_1() {
    // A_ref = π r_b²: 45°: π · 2.22² = 15.4830 m²; 60°: π · 2.31² = 16.7639 m².
    let v45 = builtin("sphere-cone-45").unwrap();
    close(v45.reference_area_m2(), 15.4830, 1e-4);
    close(v45.nose_radius_m(), 1.11, 1e-15);
    let v60 = builtin("sphere-cone-60").unwrap();
    close(v60.reference_area_m2(), 16.7639, 1e-4);
    close(v60.nose_radius_m(), 1.40, 1e-15);
    match v60.shape {
        Shape::SphereCone { half_angle_rad, .. } => close(half_angle_rad, deg(60.0), 1e-15),
        other => panic!("unexpected shape {other:?}"),
    }
}

#[test]
fn builtin_truncated_sphere_scaling() {
    // Eq. 16 unrounded: V_final = 30.89 − 8.95 / 2 = 26.415 m³.
    // Scale: (26.415 / 30.89)^(1/3) = 0.855131^(1/3) = 0.949171
    //   (ln 0.855131 = −0.156498, / 3 = −0.052166, e^−0.052166 = 0.949171).
    // Diameter 5.03 · 0.949171 = 4.774330 m, r_b = 2.387165 m.
    // sin 24.55° = 0.415487, r_n = 2.387165 / 0.415487 = 5.74546 m
    //   (AMAT reference: nose radius 5.745 m).
    // A_ref = π · 2.387165² = 17.9025 m².
    let v = builtin("truncated-sphere").unwrap();
    let Shape::TruncatedSphere {
        base_latitude_rad,
        base_radius_m,
    } = v.shape
    else {
        panic!("unexpected shape {:?}", v.shape)
    };
    close(base_latitude_rad, deg(24.55), 1e-15);
    close(2.0 * base_radius_m, 4.774_33, 1e-5);
    close(v.nose_radius_m(), 5.745_46, 1e-4);
    close(v.reference_area_m2(), 17.9025, 1e-4);
    // β = m / (C_D A_ref) at α = −3.52°: 9229.57 / (1.818022 · 17.9025) = 283.575 kg/m².
    close_rel(v.ballistic_coefficient(deg(-3.52)), 283.575, 1e-5);
}

// ---------------------------------------------------------------------------------------------
// Parachutes, Eqs. 27–30
// ---------------------------------------------------------------------------------------------

#[test]
fn default_parachutes_are_the_papers() {
    let p = Parachutes::default();
    assert_eq!(p.drogue.count, 2);
    assert_eq!(p.drogue.c_d, 0.52);
    assert_eq!(p.drogue.area_m2, 36.75); // printed total, although 2 · 18.37 = 36.74
    assert_eq!(p.drogue.deploy_mach, 1.0);
    assert_eq!(p.main.count, 3);
    assert_eq!(p.main.c_d, 1.75);
    close(p.main.area_m2, 3.0 * 466.93, 1e-9);
    assert_eq!(p.main.deploy_mach, 0.5);
    assert!(p.release_drogues_at_main);
    // Full drag areas: 0.52 · 36.75 = 19.11 m², 1.75 · 1400.79 = 2451.3825 m².
    close(p.drogue.full_drag_area_m2(), 19.11, 1e-9);
    close(p.main.full_drag_area_m2(), 2451.3825, 1e-9);
    let inst = Parachutes::instantaneous();
    assert_eq!(inst.drogue.fill_time_s, 0.0);
    assert_eq!(inst.main.fill_time_s, 0.0);
}

#[test]
fn drag_area_grows_smoothly_over_the_fill() {
    // The canopy as the dynamics fly it (one parachute model: `dynamics::entry::Canopy`).
    let main = Parachutes::default().main;
    let full = main.full_drag_area_m2();
    let tf = main.fill_time_s;
    assert!(tf > 0.0);
    let t0 = 100.0;
    let canopy = Canopy {
        deploy_time_s: t0,
        cd_area_m2: full,
        fill_time_s: tf,
    };
    let at = |t: f64| canopy.drag_area_m2(t0 + t);
    close(at(-1.0), 0.0, 0.0);
    close(canopy.drag_area_m2(f64::NAN), 0.0, 0.0);
    close(at(0.0), 0.0, 0.0);
    // Smoothstep 3τ² − 2τ³: τ = ½ → ½, τ = ¼ → 3/16 − 2/64 = 0.15625.
    close(at(0.5 * tf), 0.5 * full, 1e-9);
    close(at(0.25 * tf), 0.15625 * full, 1e-9);
    close(at(tf), full, 0.0);
    close(at(10.0 * tf), full, 0.0);
    // Monotone, and with zero slope at both ends (C¹ with the constant pieces).
    let mut last = 0.0;
    for i in 0..=1000 {
        let a = at(tf * f64::from(i) / 1000.0);
        assert!(a >= last);
        last = a;
    }
    let h = 1e-6 * tf;
    assert!(inflation_fraction(h, tf) / h < 1e-5);
    assert!((1.0 - inflation_fraction(tf - h, tf)) / h < 1e-5);
    // Fill time 0: the paper's instantaneous switch.
    let inst = Canopy {
        fill_time_s: 0.0,
        cd_area_m2: Parachutes::instantaneous().drogue.full_drag_area_m2(),
        ..canopy
    };
    close(inst.drag_area_m2(t0), 19.11, 1e-9);
    close(inst.drag_area_m2(t0 - 1e-9), 0.0, 0.0);
}

#[test]
fn drogues_are_released_when_mains_deploy() {
    // At the water the capsule sinks at its terminal speed v = sqrt(2 m g / (ρ₀ Σ C_D·A)), so
    // keeping the drogues (19.11 m²) beside the capsule and the mains slows it by
    // sqrt(ΣA_released / ΣA_kept); m, g and ρ₀ cancel.
    let air = standard_table();
    let fly = |release: bool| {
        let mut v = builtin("sphere-cone-60").unwrap();
        v.parachutes.release_drogues_at_main = release;
        let case = EntryCase {
            vehicle: EntryVehicle::at_alpha(&v, (-3.0f64).to_radians()),
            entry: EntryInterface::default(),
            bank_rad: 0.0,
        };
        let r = simulate(&case, &KernelSettings::default(), air);
        assert_eq!(r.status, Status::Landed);
        (
            r.splash_speed_m_s.unwrap(),
            EntryVehicle::at_alpha(&v, (-3.0f64).to_radians()),
        )
    };
    let (released, ev) = fly(true);
    let (kept, _) = fly(false);
    let capsule = ev.c_d * ev.reference_area_m2;
    let a_released = capsule + ev.main.cd_area_m2;
    let a_kept = a_released + ev.drogue.cd_area_m2;
    let expected = (a_released / a_kept).sqrt();
    // 1.1e-6 off: the terminal state is quasi-steady, not exactly v = const (density and
    // gravity change along the last metres, and a small horizontal speed remains).
    close(kept / released, expected, 3e-6);
}

// ---------------------------------------------------------------------------------------------
// User-defined vehicles
// ---------------------------------------------------------------------------------------------

fn parse(text: &str) -> VehicleDef {
    toml::from_str(text).unwrap_or_else(|e| panic!("TOML did not parse: {e}"))
}

fn vehicle(text: &str) -> Vehicle {
    parse(text)
        .to_vehicle()
        .unwrap_or_else(|e| panic!("invalid vehicle: {e}"))
}

fn error(text: &str) -> VehicleError {
    match parse(text).to_vehicle() {
        Ok(v) => panic!("expected an error, got {v:?}"),
        Err(e) => e,
    }
}

/// The error's message names `field` (in backticks) and contains `also`.
fn assert_error_names(text: &str, field: &str, also: &str) {
    let e = error(text);
    let msg = e.to_string();
    assert!(
        msg.contains(&format!("`{field}`")),
        "message does not name `{field}`: {msg}"
    );
    assert!(msg.contains(also), "message lacks {also:?}: {msg}");
    assert_eq!(e.field(), Some(field), "{msg}");
    // Usable as a boxed std error.
    let _boxed: Box<dyn std::error::Error> = Box::new(e);
}

#[test]
fn toml_sphere_cone() {
    let v = vehicle(
        r#"
        name = "blunt-55"
        shape = "sphere-cone"
        half_angle_deg = 55.0
        nose_radius_m = 1.2
        base_radius_m = 2.4
        mass_kg = 9000.0
        cp_max = 1.84
        "#,
    );
    assert_eq!(v.name, "blunt-55");
    let Shape::SphereCone {
        half_angle_rad,
        nose_radius_m,
        base_radius_m,
    } = v.shape
    else {
        panic!("unexpected shape {:?}", v.shape)
    };
    close(half_angle_rad, deg(55.0), 1e-15);
    assert_eq!((nose_radius_m, base_radius_m), (1.2, 2.4));
    assert_eq!(v.mass_kg, 9000.0);
    assert_eq!(v.cp_max, 1.84);
    assert_eq!(v.parachutes, Parachutes::default());
    // A_ref = π · 2.4² = 18.0956 m².
    close(v.reference_area_m2(), 18.0956, 1e-4);
    // α = 0, δ = 55°: sin²δ = 0.671010, sin⁴δ = 0.450255, cos²δ = 0.328990, (r_n/r_b)² = 0.25:
    //   C_A = 1.84 [½ · 0.549745 · 0.25 + 0.671010 · (1 − 0.25 · 0.328990)]
    //       = 1.84 [0.068718 + 0.615821] = 1.84 · 0.684539 = 1.259552.
    close(v.coefficients(0.0).c_d, 1.259_552, 2e-6);
}

#[test]
fn toml_defaults_mass_and_cp_max() {
    let v = vehicle(
        r#"
        name = "cone"
        shape = "sphere-cone"
        half_angle_deg = 45.0
        nose_radius_m = 1.11
        base_radius_m = 2.22
        "#,
    );
    close(v.mass_kg, 9229.57, 0.005);
    assert_eq!(v.cp_max, 2.0);
    assert_eq!(v.shape, builtin("sphere-cone-45").unwrap().shape);
}

#[test]
fn toml_custom_vehicle() {
    // The AMAT reference vehicle: C_D = 1.818, L/D = 0.0557 → C_L = 0.1012626, A = 17.7952 m²,
    // r_n = 5.745 m.
    let v = vehicle(
        r#"
        name = "amat-reference"
        shape = "custom"
        c_d = 1.818
        c_l = 0.1012626
        area_m2 = 17.7952
        nose_radius_m = 5.745
        mass_kg = 9229.57
        "#,
    );
    assert_eq!(v.shape.kind(), ShapeKind::Custom);
    assert_eq!(v.reference_area_m2(), 17.7952);
    assert_eq!(v.nose_radius_m(), 5.745);
    // Independent of α.
    for a in [-10.0, -3.52, 0.0, 7.0] {
        let ac = v.coefficients(deg(a));
        assert_eq!((ac.c_d, ac.c_l), (1.818, 0.1012626));
    }
    close_rel(v.coefficients(0.0).lift_to_drag(), 0.0557, 1e-6);
    // β = 9229.57 / (1.818 · 17.7952) = 9229.57 / 32.351674 = 285.29 kg/m².
    close_rel(v.ballistic_coefficient(0.0), 285.29, 1e-4);

    // c_l defaults to 0 (ballistic).
    let b = vehicle(
        r#"
        name = "ballistic"
        shape = "custom"
        c_d = 1.5
        area_m2 = 10.0
        nose_radius_m = 2.0
        "#,
    );
    assert_eq!(b.coefficients(0.3).c_l, 0.0);
}

#[test]
fn toml_truncated_sphere() {
    // Orion itself: μ_b = 24.55°, r_b = 2.515 m; r_n = 2.515 / 0.415487 = 6.0531 m.
    let v = vehicle(
        r#"
        name = "orion"
        shape = "truncated-sphere"
        base_latitude_deg = 24.55
        base_radius_m = 2.515
        "#,
    );
    close(v.nose_radius_m(), 6.0531, 1e-4);
    // Same coefficients as the built-in (they depend on μ_b only).
    assert_eq!(
        v.coefficients(deg(-3.52)),
        builtin("truncated-sphere")
            .unwrap()
            .coefficients(deg(-3.52))
    );
    // A hemisphere is allowed (μ_b = 90°).
    let h = vehicle(
        r#"
        name = "hemisphere"
        shape = "truncated-sphere"
        base_latitude_deg = 90.0
        base_radius_m = 1.0
        "#,
    );
    close(h.nose_radius_m(), 1.0, 1e-15);
    close(h.coefficients(0.0).c_d, 1.0, 1e-15);
}

#[test]
fn toml_base_with_overrides() {
    let v = vehicle(
        r#"
        base = "truncated-sphere"
        mass_kg = 9500.0
        "#,
    );
    let b = builtin("truncated-sphere").unwrap();
    assert_eq!(v.name, "truncated-sphere");
    assert_eq!(v.mass_kg, 9500.0);
    assert_eq!(v.shape, b.shape);
    assert_eq!(v.parachutes, b.parachutes);

    let v = vehicle(
        r#"
        name = "bigger-cone"
        base = "sphere-cone-60"
        shape = "sphere-cone"
        base_radius_m = 2.5
        "#,
    );
    assert_eq!(v.name, "bigger-cone");
    let Shape::SphereCone {
        half_angle_rad,
        nose_radius_m,
        base_radius_m,
    } = v.shape
    else {
        panic!("unexpected shape {:?}", v.shape)
    };
    close(half_angle_rad, deg(60.0), 1e-12);
    assert_eq!((nose_radius_m, base_radius_m), (1.40, 2.5));
}

#[test]
fn toml_parachute_overrides() {
    let v = vehicle(
        r#"
        base = "sphere-cone-45"

        [parachutes]
        release_drogues_at_main = false

        [parachutes.drogue]
        fill_time_s = 0.0
        deploy_mach = 1.2

        [parachutes.main]
        count = 2
        "#,
    );
    let p = v.parachutes;
    assert!(!p.release_drogues_at_main);
    assert_eq!(p.drogue.fill_time_s, 0.0);
    assert_eq!(p.drogue.deploy_mach, 1.2);
    assert_eq!(p.drogue.area_m2, 36.75);
    // Two mains of the same canopy: 2 · 466.93 = 933.86 m².
    assert_eq!(p.main.count, 2);
    close(p.main.area_m2, 933.86, 1e-9);
    assert_eq!(p.main.c_d, 1.75);

    let v = vehicle(
        r#"
        base = "truncated-sphere"
        [parachutes.main]
        count = 4
        area_each_m2 = 500.0
        c_d = 1.6
        "#,
    );
    assert_eq!(v.parachutes.main.count, 4);
    assert_eq!(v.parachutes.main.area_m2, 2000.0);
    assert_eq!(v.parachutes.main.c_d, 1.6);
}

#[test]
fn toml_rejects_unknown_keys_and_shapes() {
    let e = toml::from_str::<VehicleDef>(
        r#"
        name = "x"
        shape = "sphere-cone"
        half_angle = 45.0
        "#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("half_angle"), "{e}");

    let e = toml::from_str::<VehicleDef>(
        r#"
        name = "x"
        shape = "cone"
        "#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("cone") && e.contains("sphere-cone"), "{e}");
    assert!(
        e.contains("truncated-sphere") && e.contains("custom"),
        "{e}"
    );

    let e = toml::from_str::<VehicleDef>(
        r#"
        base = "truncated-sphere"
        [parachutes.main]
        diameter_m = 35.0
        "#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("diameter_m"), "{e}");
}

const CONE: &str = r#"
name = "c"
shape = "sphere-cone"
"#;

#[test]
fn validation_sphere_cone() {
    for bad in ["0.0", "90.0", "95.0", "-10.0", "nan"] {
        assert_error_names(
            &format!("{CONE}half_angle_deg = {bad}\nnose_radius_m = 1.0\nbase_radius_m = 2.0"),
            "half_angle_deg",
            "between 0 and 90",
        );
    }
    assert_error_names(
        &format!("{CONE}nose_radius_m = 1.0\nbase_radius_m = 2.0"),
        "half_angle_deg",
        "required for shape = \"sphere-cone\"",
    );
    assert_error_names(
        &format!("{CONE}half_angle_deg = 45.0\nbase_radius_m = 2.0"),
        "nose_radius_m",
        "required",
    );
    assert_error_names(
        &format!("{CONE}half_angle_deg = 45.0\nnose_radius_m = 1.0"),
        "base_radius_m",
        "required",
    );
    assert_error_names(
        &format!("{CONE}half_angle_deg = 45.0\nnose_radius_m = -1.0\nbase_radius_m = 2.0"),
        "nose_radius_m",
        "> 0",
    );
    assert_error_names(
        &format!("{CONE}half_angle_deg = 45.0\nnose_radius_m = 1.0\nbase_radius_m = 0.0"),
        "base_radius_m",
        "> 0",
    );
    assert_error_names(
        &format!("{CONE}half_angle_deg = 45.0\nnose_radius_m = 2.5\nbase_radius_m = 2.0"),
        "nose_radius_m",
        "at most base_radius_m",
    );
    assert_error_names(
        &format!(
            "{CONE}half_angle_deg = 45.0\nnose_radius_m = 1.0\nbase_radius_m = 2.0\nc_d = 1.5"
        ),
        "c_d",
        "does not apply",
    );
    for bad in ["0.0", "2.5", "-1.0"] {
        assert_error_names(
            &format!(
                "{CONE}half_angle_deg = 45.0\nnose_radius_m = 1.0\nbase_radius_m = 2.0\ncp_max = {bad}"
            ),
            "cp_max",
            "at most 2",
        );
    }
    for bad in ["0.0", "-9000.0", "inf"] {
        assert_error_names(
            &format!(
                "{CONE}half_angle_deg = 45.0\nnose_radius_m = 1.0\nbase_radius_m = 2.0\nmass_kg = {bad}"
            ),
            "mass_kg",
            "> 0",
        );
    }
}

#[test]
fn validation_truncated_sphere() {
    let ts = "name = \"t\"\nshape = \"truncated-sphere\"\n";
    for bad in ["0.0", "90.5", "-5.0"] {
        assert_error_names(
            &format!("{ts}base_latitude_deg = {bad}\nbase_radius_m = 2.0"),
            "base_latitude_deg",
            "at most 90",
        );
    }
    assert_error_names(
        &format!("{ts}base_radius_m = 2.0"),
        "base_latitude_deg",
        "required for shape = \"truncated-sphere\"",
    );
    assert_error_names(
        &format!("{ts}base_latitude_deg = 24.55"),
        "base_radius_m",
        "required",
    );
    assert_error_names(
        &format!("{ts}base_latitude_deg = 24.55\nbase_radius_m = -2.0"),
        "base_radius_m",
        "> 0",
    );
    assert_error_names(
        &format!("{ts}base_latitude_deg = 24.55\nbase_radius_m = 2.0\nnose_radius_m = 5.0"),
        "nose_radius_m",
        "derived",
    );
    assert_error_names(
        &format!("{ts}base_latitude_deg = 24.55\nbase_radius_m = 2.0\nhalf_angle_deg = 45.0"),
        "half_angle_deg",
        "does not apply",
    );
}

#[test]
fn validation_custom() {
    let c = "name = \"k\"\nshape = \"custom\"\n";
    assert_error_names(
        &format!("{c}area_m2 = 10.0\nnose_radius_m = 1.0"),
        "c_d",
        "required for shape = \"custom\"",
    );
    assert_error_names(
        &format!("{c}c_d = 1.5\nnose_radius_m = 1.0"),
        "area_m2",
        "required",
    );
    assert_error_names(
        &format!("{c}c_d = 1.5\narea_m2 = 10.0"),
        "nose_radius_m",
        "required",
    );
    assert_error_names(
        &format!("{c}c_d = 0.0\narea_m2 = 10.0\nnose_radius_m = 1.0"),
        "c_d",
        "> 0",
    );
    assert_error_names(
        &format!("{c}c_d = 1.5\narea_m2 = -10.0\nnose_radius_m = 1.0"),
        "area_m2",
        "> 0",
    );
    assert_error_names(
        &format!("{c}c_d = 1.5\nc_l = nan\narea_m2 = 10.0\nnose_radius_m = 1.0"),
        "c_l",
        "finite",
    );
    assert_error_names(
        &format!("{c}c_d = 1.5\narea_m2 = 10.0\nnose_radius_m = 1.0\ncp_max = 1.8"),
        "cp_max",
        "does not apply",
    );
    assert_error_names(
        &format!("{c}c_d = 1.5\narea_m2 = 10.0\nnose_radius_m = 1.0\nbase_radius_m = 1.8"),
        "base_radius_m",
        "area_m2",
    );
}

#[test]
fn validation_name_shape_and_base() {
    assert_error_names(
        "name = \"x\"\nhalf_angle_deg = 45.0",
        "shape",
        "\"truncated-sphere\"",
    );
    assert_error_names(
        "shape = \"custom\"\nc_d = 1.0\narea_m2 = 1.0\nnose_radius_m = 1.0",
        "name",
        "required",
    );
    assert_error_names(
        "name = \"  \"\nshape = \"custom\"\nc_d = 1.0\narea_m2 = 1.0\nnose_radius_m = 1.0",
        "name",
        "empty",
    );
    assert_error_names("base = \"apollo\"", "base", "\"sphere-cone-60\"");
    assert_error_names(
        "base = \"truncated-sphere\"\nshape = \"sphere-cone\"",
        "shape",
        "truncated-sphere",
    );
    assert_error_names(
        "base = \"truncated-sphere\"\nbase_latitude_deg = 120.0",
        "base_latitude_deg",
        "at most 90",
    );
    // A base cone keeps r_n ≤ r_b checked against the overridden radius.
    assert_error_names(
        "base = \"sphere-cone-60\"\nbase_radius_m = 1.0",
        "nose_radius_m",
        "at most base_radius_m",
    );
}

#[test]
fn validation_parachutes() {
    let b = "base = \"truncated-sphere\"\n";
    assert_error_names(
        &format!("{b}[parachutes.main]\ncount = 0"),
        "parachutes.main.count",
        "at least 1",
    );
    assert_error_names(
        &format!("{b}[parachutes.main]\nc_d = -1.0"),
        "parachutes.main.c_d",
        "> 0",
    );
    assert_error_names(
        &format!("{b}[parachutes.drogue]\narea_m2 = 0.0"),
        "parachutes.drogue.area_m2",
        "> 0",
    );
    assert_error_names(
        &format!("{b}[parachutes.drogue]\narea_each_m2 = -3.0"),
        "parachutes.drogue.area_each_m2",
        "> 0",
    );
    assert_error_names(
        &format!("{b}[parachutes.drogue]\narea_m2 = 30.0\narea_each_m2 = 15.0"),
        "parachutes.drogue.area_m2",
        "parachutes.drogue.area_each_m2",
    );
    assert_error_names(
        &format!("{b}[parachutes.drogue]\ndeploy_mach = 0.0"),
        "parachutes.drogue.deploy_mach",
        "> 0",
    );
    assert_error_names(
        &format!("{b}[parachutes.main]\nfill_time_s = -1.0"),
        "parachutes.main.fill_time_s",
        "≥ 0",
    );
}
