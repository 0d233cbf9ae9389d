//! Apollo's entry guidance as flown: the Command Module computer's entry program of Colossus 2A
//! (Comanche 055, Apollo 11; `REENTRY_CONTROL.agc`, public domain), its equations as Moseley
//! ("The Apollo Entry Guidance: A Review of the Mathematical Development and Its Operational
//! Characteristics", TRW 69-FMT-791, 1969) and Graves and Harpold ("Apollo Experience Report:
//! Mission Planning for Apollo Entry", NASA TN D-6725, 1972) explain them, in SI doubles. Each
//! constant carries its listing name and value; "NM" in the listing is an arc-minute of range
//! angle (21,600 NM = 360°), so its ranges are kept here as angles.
//!
//! Every 2 s (the accelerometers' cycle) the program runs TARGETNG and then its present phase:
//!
//! - **TARGETNG**: the target vector rotated by the Earth's rate over the predicted time to go
//!   (EARROT), the normal UNI of the (inertial) trajectory plane, the crossrange angle LATANG
//!   and the range angle THETAH to the rotated target, the drag D (the sensed aerodynamic
//!   acceleration), the switch to the Earth-relative velocity below VS/2 in the final phase
//!   (RELVELSW), and the sensed L/D (L/DCALC).
//! - **INITROLL**: the entry bank is held to 0.05 g; there the capture test
//!   V − VFINAL + K44 (ṙ/V)³ > 0 picks lift down (a shallow entry held in), else lift up, held
//!   until the drag reaches KAT; then the constant-drag controller (CONSTD) at D0, until the
//!   descent slows to ṙ > −700 ft/s (VRCONT).
//! - **HUNTEST**: the analytic range prediction of an upcontrol (a lofted exit to a vacuum
//!   arc): pull-out speed V1 and drag A0, exit speed VL and angle GAMMAL, range
//!   ASKEP + ASP1 + ASPUP + ASPDWN + ASP3 against THETAH, iterated on the upcontrol's L/D
//!   (LEWD) until within 25 NM; a target that even the constant-drag range overshoots keeps
//!   CONSTD, and an exit slower than VLMIN goes to the final phase.
//! - **UPCONTRL**: DOWNCNTL to the pull-out, then tracking of the reference exit (VREF,
//!   RDOTREF) with LEWD; to KEP2 when the drag falls below Q7, to the final phase when the
//!   capsule descends near VL.
//! - **KEP2**: the Kepler (ballistic) phase; lift up out of the air, the command held, to the
//!   final phase when the drag is back above Q7F + KDMIN.
//! - **PREDICT3**: the final phase on the CM's own 13-point reference table (VREFER…):
//!   R_p = RTOGO + F1 (D − DREFR) + F2 (ṙ − RDOTREF), L/D = LOD + 4 (THETAH − R_p)/F3; below
//!   VQUIT (1,000 ft/s) the roll command is held.
//! - **GLIMITER** (final phase): full lift up when the descent would carry the load past
//!   GMAX = 8 g; **LIMITL/D**: the lateral logic (a corridor Y = KLAT V² + LATBIAS, halved near
//!   full lift up or down, where a 15° lateral reserve L/DCMINR = LAD cos 15° is kept; K2ROLL
//!   the side; NOSWITCH; none past the target, GONEPAST) and the roll command
//!   ROLLC = K2ROLL acos(L/D / LAD).
//!
//! Pad loads: LAD, the vehicle's L/D, from the onboard (nominal) vehicle; LOD, the vertical L/D
//! the final phase's table was built for, as flown with it (0.18). The table is the CM's: for
//! another vehicle the final phase tracks the CM's drag-velocity profile with that vehicle's
//! lift (docs/guidance.md). The listing's roll angle is positive to the left of ours: σ = −ROLLC.
//!
//! The law sees the state, the sensed aerodynamic acceleration and the nominal vehicle, as on
//! board; the onboard atmosphere only serves the end-of-guidance check
//! ([`super::canopy::verdict`]).

use std::f64::consts::{PI, TAU};

use crate::dynamics::entry::{EntryState, Planet, GAMMA, H, LAT, LON, PSI, V};
use crate::kernel::control::{BankControl, Sensed};
use crate::kernel::EntryVehicle;
use crate::physics::constants::G0_M_S2;
use crate::physics::density::DensityModel;

use super::canopy::{predicted_miss_m, verdict, Correction};
use super::geo::wrap_pi;
use super::predictor_corrector::{GuidanceSettings, GuidanceStatus, Target};

/// The listing's units: feet, and its nautical mile, an arc-minute of range angle, rad.
const FT: f64 = 0.3048;
const NM: f64 = TAU / 21_600.0;

/// VSAT = VS, 25,766.1973 ft/s: circular speed, the unit of the listing's speeds.
const VSAT: f64 = 25_766.197_3 * FT;
/// 2 VS = 51,532.3946 ft/s, the scale of the table's speeds and altitude rates.
const TWO_VS: f64 = 51_532.394_6 * FT;
/// GS, 32.2 ft/s²: the g of the listing's scalings (25 g = 805 ft/s²).
const GS: f64 = 32.2 * FT;
/// HS, 28,500 ft: the atmosphere's scale height (2HS, 2C1HS, -HSCALED).
const HS: f64 = 28_500.0 * FT;
/// RE, 21,202,900 ft: the Earth radius of KT1, C12 and KC3.
const RE: f64 = 21_202_900.0 * FT;

/// The cycle, s: the accelerometers are read every 2 s.
pub(crate) const CYCLE_S: f64 = 2.0;
/// 500SEC: the time to go before the first estimate (nominal entry time), s.
const T_GO_INITIAL_S: f64 = 500.0;
/// KTETA = 1000 2π/(16384 163.84): the time to go before the final phase, 1,000 s per radian.
const KTETA_S_PER_RAD: f64 = 1_000.0;
/// VMIN = VSAT/2: below it the final phase uses the Earth-relative velocity (RELVELSW).
const VMIN: f64 = 0.5 * VSAT;
/// .05G = .002 (× 25 g): 0.05 g.
const G05: f64 = 0.05 * GS;

/// LODPAD: the final phase reference's vertical L/D, as loaded for the lunar returns.
pub(crate) const LODPAD: f64 = 0.18;
/// COS15 = .965: L/DCMINR = LAD COS15, the 15° lateral reserve.
const COS15: f64 = 0.965;
/// LATSLOPE = 1/12TH: KLAT = LATSLOPE LAD / 2 = LAD/24, rad of crossrange per (V/VS)².
const LATSLOPE: f64 = 1.0 / 12.0;
/// LATBIAS = .00003 (× 4 for LATANG's scaling): 1.2e-4 rad, about 0.4 NM.
const LATBIAS: f64 = 4.0 * 0.00003;

/// KA1 = 1.3, KA2 = .2 g, KALIM = 1.5 g: KAT = KA1 (LEQ/g)³ + KA2, at most KALIM.
const KA1: f64 = 1.3;
const KA2: f64 = 0.2 * GS;
const KALIM: f64 = 1.5 * GS;
/// KA3 = 90 ft/s², KA4 = 40 ft/s²: D0 = KA3 LEQ/g + KA4, the constant drag.
const KA3: f64 = 90.0 * FT;
const KA4: f64 = 40.0 * FT;
/// VFINAL1 = 27,000 ft/s: an entry slower than this goes straight to the Kepler phase.
const VFINAL1: f64 = 27_000.0 * FT;
/// VFINAL = 26,600 ft/s and K44 = 19,749,550 ft/s (1/K44 = 2VS/19749550): lift down when
/// V − VFINAL + K44 (ṙ/V)³ > 0.
const VFINAL: f64 = 26_600.0 * FT;
const K44: f64 = 19_749_550.0 * FT;
/// VRCONT = 700 ft/s: HUNTEST starts when ṙ > −VRCONT.
const VRCONT: f64 = 700.0 * FT;
/// K1D: C16 = .01 per ft/s²; K2D: C17 = .001 per ft/s (the drag controllers' gains).
const C16: f64 = 0.01 / FT;
const C17: f64 = 0.001 / FT;
/// C20 = 175 ft/s²: above it no lift down, and reversals roll over the top (LATSW = 0).
const C20: f64 = 175.0 * FT;
/// C21 = 140 ft/s²: above it in UPCONTRL no reversal this pass (NOSWITCH).
const C21: f64 = 140.0 * FT;

/// LEWD1 = .15, DLEWD0 = −.05: HUNTEST's first L/D and step.
const LEWD1: f64 = 0.15;
const DLEWD0: f64 = -0.05;
/// NEARONE: the largest LEWD (1 less a bit).
const NEARONE: f64 = 1.0 - 1.0 / (1u64 << 28) as f64;
/// Q7F = 6 ft/s²: the drag at the exit (the Kepler phase begins below Q7).
const Q7F: f64 = 6.0 * FT;
/// Q7FKDMIN = 6.5 ft/s² (Q7F + KDMIN): the Kepler phase ends above it.
const Q7F_KDMIN: f64 = 6.5 * FT;
/// Q7MIN = KA4 = 40 ft/s²: FACTOR is updated above it.
const Q7MIN: f64 = 40.0 * FT;
/// C1 = 1.25 (2C1HS): the pull-out's drag factor.
const C1: f64 = 1.25;
/// VLMIN = 18,000 ft/s: an exit slower than this is flown by the final phase instead.
const VLMIN: f64 = 18_000.0 * FT;
/// VQUIT = 1,000 ft/s: below it the roll command is held (and V1 is lowered by it when the
/// capsule flies lift down, V1LEAD).
const VQUIT: f64 = 1_000.0 * FT;
/// CHOOK = .25, CH1 = 1: the "hook" of the reference exit near circular speed.
const CHOOK: f64 = 0.25;
const CH1: f64 = 1.0;
/// Q19 = .5: GAMMAL1's filter.
const Q19: f64 = 0.5;
/// Q21 = 500 NM, Q22 = −1,152 NM: ASP1 = Q2 + Q3 VL with Q2 = Q22 + Q21 LAD.
const Q21: f64 = 500.0 * NM;
const Q22: f64 = -1_152.0 * NM;
/// Q3 = .07 NM per ft/s.
const Q3: f64 = 0.07 * NM / FT;
/// Q5 = .3 23500 NM per rad, Q6 = .0349 rad (2°): ASP3 = Q5 (Q6 − GAMMAL).
const Q5: f64 = 0.3 * 23_500.0 * NM;
const Q6: f64 = 0.0349;
/// 25NM: HUNTEST's range tolerance.
const HUNT_TOL: f64 = 25.0 * NM;
/// C18 = 500 ft/s: UPCONTRL hands over to the final phase when descending with V < VL + C18.
const C18: f64 = 500.0 * FT;
/// 1/KB1 = 1/3.4, −1/KB2 = −1/(.0034 2VS): UPCONTRL's gains (KB2 per ft/s).
const KB1: f64 = 3.4;
const KB2: f64 = 0.0034 / FT;
/// POINT1 = .1: UPCONTRL's gain above |ΔL/D| = .1 is a tenth of that below.
const POINT1: f64 = 0.1;
/// GMAX/2 = .16 (× 25 g): GMAX = 8 g.
const GMAX: f64 = 8.0 * GS;
/// K3: the final phase's overcontrol gain (the listing's SL 5 on its scalings).
const K3: f64 = 4.0;
/// HUNTEST passes within one cycle (the flight program iterated in a background job while
/// the roll command was held, SIDETRAK).
const HUNT_PASSES: usize = 10;

/// The CM's reference table for the final phase (VREFER…), 13 points, as in the listing.
/// VREFER: V/(2VS).
const VREFER: [f64; 13] = [
    0.019288, 0.040809, 0.076107, 0.122156, 0.165546, 0.196012, 0.271945, 0.309533, 0.356222,
    0.404192, 0.448067, 0.456023, 0.67918,
];
/// DRANGE/DA, F1, scaled DRDA/(2700/805) (NM per ft/s²).
const DRDA: [f64; 13] = [
    -0.010337, -0.016550, -0.026935, -0.042039, -0.058974, -0.070721, -0.098538, -0.107482,
    -0.147762, -0.193289, -0.602557, -0.99999, -0.99999,
];
/// −DRANGE/DRDOT, −F2, scaled (2VS/(8 2700)) DR/DRDOT, the listing's values B-3.
const DRDRDOT: [f64; 13] = [
    -0.0478599, -0.0683663, -0.1343468, -0.2759846, -0.4731437, -0.6472087, -1.171693, -1.466382,
    -1.905171, -2.547990, -4.151220, -5.813617, -5.813617,
];
/// RDOTREF, scaled 8 RDT/2VS, the listing's values B3.
const RDOTREF: [f64; 13] = [
    -0.0134001,
    -0.013947,
    -0.013462,
    -0.011813,
    -0.0095631,
    -0.00806946,
    -0.006828,
    -0.00806946,
    -0.0109791,
    -0.0151498,
    -0.0179817,
    -0.0159061,
    -0.0159061,
];
/// RTOGO/2700 (NM).
const RTOGO: [f64; 13] = [
    0.0008067,
    0.0032963,
    0.0081852,
    0.017148,
    0.027926,
    0.037,
    0.063296,
    0.077889,
    0.098815,
    0.127519,
    0.186963,
    0.238148,
    0.294185185,
];
/// −AREF/805 (ft/s²): the reference drag DREFR.
const AREF: [f64; 13] = [
    -0.051099, -0.074534, -0.101242, -0.116646, -0.122360, -0.127081, -0.147453, -0.155528,
    -0.149565, -0.118509, -0.034907, -0.007950, -0.007950,
];
/// DRANGE/D L/D, F3, scaled Y/2700 (NM).
const DRDLD: [f64; 13] = [
    0.004491, 0.008081, 0.016030, 0.035815, 0.069422, 0.104519, 0.122, 0.172407, 0.252852,
    0.363148, 0.512963, 0.558519, 0.558519,
];

/// One point of the reference table, in SI units and radians of range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferencePoint {
    pub velocity_m_s: f64,
    /// ∂R/∂D, rad per m/s².
    pub f1: f64,
    /// ∂R/∂ṙ, rad per m/s.
    pub f2: f64,
    pub altitude_rate_m_s: f64,
    /// Range to go, rad.
    pub range_to_go_rad: f64,
    pub drag_m_s2: f64,
    /// ∂R/∂(L/D), rad.
    pub f3: f64,
}

const fn reference_table() -> [ReferencePoint; 13] {
    let mut t = [ReferencePoint {
        velocity_m_s: 0.0,
        f1: 0.0,
        f2: 0.0,
        altitude_rate_m_s: 0.0,
        range_to_go_rad: 0.0,
        drag_m_s2: 0.0,
        f3: 0.0,
    }; 13];
    let mut i = 0;
    while i < 13 {
        t[i] = ReferencePoint {
            velocity_m_s: VREFER[i] * TWO_VS,
            f1: DRDA[i] * (2_700.0 / 805.0) * NM / FT,
            // (2VS/(8 2700)) (−DR/DRDOT) = x/8: DR/DRDOT = −x 2700/2VS NM per ft/s.
            f2: -DRDRDOT[i] * 2_700.0 * NM / (51_532.394_6 * FT),
            altitude_rate_m_s: RDOTREF[i] * TWO_VS,
            range_to_go_rad: RTOGO[i] * 2_700.0 * NM,
            drag_m_s2: -AREF[i] * 805.0 * FT,
            f3: DRDLD[i] * 2_700.0 * NM,
        };
        i += 1;
    }
    t
}

/// The CM's final phase reference, in SI units.
pub const REFERENCE: [ReferencePoint; 13] = reference_table();

/// The reference at `v`, linear between the table's points (GRAD); beyond its last point the
/// last interval is extended (the listing's top point, 35,000 ft/s, is there "for safety").
pub(crate) fn reference_at(v: f64) -> ReferencePoint {
    let t = &REFERENCE;
    let mut j = 11;
    while j > 0 && t[j].velocity_m_s > v {
        j -= 1;
    }
    let (a, b) = (&t[j], &t[j + 1]);
    let g = (v - a.velocity_m_s) / (b.velocity_m_s - a.velocity_m_s);
    let l = |p: f64, q: f64| p + g * (q - p);
    ReferencePoint {
        velocity_m_s: v,
        f1: l(a.f1, b.f1),
        f2: l(a.f2, b.f2),
        altitude_rate_m_s: l(a.altitude_rate_m_s, b.altitude_rate_m_s),
        range_to_go_rad: l(a.range_to_go_rad, b.range_to_go_rad),
        drag_m_s2: l(a.drag_m_s2, b.drag_m_s2),
        f3: l(a.f3, b.f3),
    }
}

/// The program's phases (the listing's GOTOADDR), with their major modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// P63/P64 INITROLL: the entry bank, the capture test, constant drag.
    InitRoll,
    /// P64 HUNTEST: the range prediction of an upcontrol.
    Huntest,
    /// P65 UPCONTRL.
    Upcontrol,
    /// P66 KEP2: the ballistic (Kepler) phase.
    Kepler,
    /// P67 PREDICT3: the final phase.
    Final,
    /// Below VQUIT: the roll command is held.
    SteerOff,
}

impl Mode {
    fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// What a HUNTEST pass ended with.
enum Hunt {
    /// The pass chose a phase and its command.
    Done,
    /// A new LEWD: the prediction is made again (SIDETRAK).
    Again,
}

fn sign(x: f64) -> f64 {
    if x < 0.0 {
        -1.0
    } else {
        1.0
    }
}

type Vec3 = [f64; 3];

fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: Vec3) -> Vec3 {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

/// KAT = KA1 (LEQ/g)³ + KA2, at most KALIM: the drag at which constant drag begins, for the
/// equilibrium glide's net centrifugal acceleration `leq` (V²/r − g, as GS ((V/VS)² − 1)).
fn kat(leq: f64) -> f64 {
    (KA1 * (leq / GS).powi(3) * GS + KA2).min(KALIM)
}

/// The capture test at 0.05 g: lift down when V − VFINAL + K44 (ṙ/V)³ > 0 (a shallow entry,
/// held in the atmosphere), else lift up.
fn captures_lift_down(v: f64, rdot: f64) -> bool {
    v - VFINAL + K44 * (rdot / v).powi(3) > 0.0
}

/// ASKEP: the range angle of the vacuum arc from an exit at `vbars` = (V/VS)² and flight-path
/// angle `gammal` back to the exit's radius, 2 asin(VBARS cos γ sin γ / E) with the listing's
/// cos γ = 1 − γ²/2, sin γ = γ and the conic's eccentricity E.
fn askep(vbars: f64, gammal: f64) -> f64 {
    let cosg = 1.0 - gammal * gammal / 2.0;
    let e = (1.0 + (vbars - 2.0) * cosg * cosg * vbars).sqrt();
    2.0 * (vbars * cosg * gammal / e).clamp(-1.0, 1.0).asin()
}

/// The roll DAP's command for the vehicle, whose bank is `now` (its law-frame equivalent
/// `law_now`, in (−π, π]), to reach the law's `cmd`: the shortest way, or over the top
/// (through lift up, the law's 0) when `shortest` is false (LATSW cleared by guidance).
fn dap_command(now: f64, law_now: f64, cmd: f64, shortest: bool) -> f64 {
    let delta = if shortest {
        wrap_pi(cmd - law_now)
    } else {
        cmd - law_now
    };
    now + delta
}

/// The flown law, flying one case.
pub struct Apollo<'a, D: DensityModel> {
    pub target: Target,
    vehicle: EntryVehicle,
    planet: Planet,
    air: &'a D,
    /// The vehicle's bank minus the law's: π for a negative-lift trim, else 0.
    roll: f64,
    /// Pad loads and what STARTENT derives from them.
    lad: f64,
    lod: f64,
    klat: f64,
    ld_cminr: f64,
    q2: f64,
    /// GMAX, m/s² (infinite: no limiter).
    gmax: f64,
    /// The entry bank (HEADSUP), in the law's frame.
    initial_bank: f64,
    mode: Mode,
    flown: u8,
    started: bool,
    // The listing's switches.
    inrlsw: bool,
    g05sw: bool,
    gonepast: bool,
    goneby: bool,
    relvelsw: bool,
    egsw: bool,
    hind: bool,
    noswitch: bool,
    latsw: bool,
    // TARGETNG.
    v: f64,
    vsq: f64,
    leq: f64,
    rdot: f64,
    d: f64,
    latang: f64,
    thetah: f64,
    ld_calc: f64,
    // INITROLL and the controllers.
    l_d: f64,
    kat: f64,
    d0: f64,
    // HUNTEST and UPCONTRL.
    lewd: f64,
    dlewd: f64,
    diffold: f64,
    q7: f64,
    a0: f64,
    a1: f64,
    v1: f64,
    vl: f64,
    alp: f64,
    fact1: f64,
    fact2: f64,
    vs1: f64,
    dvl: f64,
    dhook: f64,
    ahookdv: f64,
    gammal1: f64,
    factor: f64,
    // The final phase's last range error (PREDANG − THETAH), rad.
    dnrngerr: f64,
    // LIMITL/D.
    k2roll: f64,
    rollc: f64,
    reversals: u32,
    last_run: f64,
    correction: Correction,
    check_m: Option<f64>,
}

impl<'a, D: DensityModel> Apollo<'a, D> {
    /// The law for the nominal `vehicle` (LAD is its L/D), entering with the bank
    /// `initial_bank_rad`; `air` is the onboard atmosphere of the end-of-guidance check.
    pub fn new(
        target: Target,
        mut vehicle: EntryVehicle,
        planet: Planet,
        air: &'a D,
        initial_bank_rad: f64,
    ) -> Self {
        // A negative-lift trim is steered in the frame of its lift vector (0: lift up).
        let roll = if vehicle.c_l < 0.0 { PI } else { 0.0 };
        vehicle.c_l = vehicle.c_l.abs();
        let lad = vehicle.c_l / vehicle.c_d;
        let initial_bank = wrap_pi(initial_bank_rad - roll);
        Self {
            target,
            vehicle,
            planet,
            air,
            roll,
            lad,
            lod: LODPAD,
            klat: LATSLOPE * lad / 2.0,
            ld_cminr: lad * COS15,
            q2: Q22 + Q21 * lad,
            gmax: GMAX,
            initial_bank,
            mode: Mode::InitRoll,
            flown: 0,
            started: false,
            inrlsw: false,
            g05sw: false,
            gonepast: true,
            goneby: false,
            relvelsw: false,
            egsw: false,
            hind: false,
            noswitch: false,
            latsw: true,
            v: 0.0,
            vsq: 0.0,
            leq: 0.0,
            rdot: 0.0,
            d: 0.0,
            latang: 0.0,
            thetah: 0.0,
            ld_calc: f64::NAN,
            l_d: lad * initial_bank.cos(),
            kat: 0.0,
            d0: 0.0,
            lewd: LEWD1,
            dlewd: DLEWD0,
            diffold: 0.0,
            q7: Q7F,
            a0: 0.0,
            a1: 0.0,
            v1: 0.0,
            vl: 0.0,
            alp: 0.0,
            fact1: 0.0,
            fact2: 0.0,
            vs1: 0.0,
            dvl: 0.0,
            dhook: 0.0,
            ahookdv: 0.0,
            gammal1: 0.0,
            factor: NEARONE,
            dnrngerr: f64::NAN,
            k2roll: 1.0,
            rollc: initial_bank,
            reversals: 0,
            last_run: f64::NEG_INFINITY,
            correction: Correction::None,
            check_m: None,
        }
    }

    /// The law with its G limiter at GMAX = 8 g, or at `g_limiter_fraction` of the campaign's
    /// g limit where that is lower; no limiter when the share is 0.
    pub fn with_load_limit(mut self, settings: &GuidanceSettings, g_limit_g: f64) -> Self {
        let share = settings.g_limiter_fraction;
        self.gmax = if share <= 0.0 {
            f64::INFINITY
        } else if g_limit_g.is_finite() {
            GMAX.min(share * g_limit_g * G0_M_S2)
        } else {
            GMAX
        };
        self
    }

    pub fn bank_reversals(&self) -> u32 {
        self.reversals
    }

    /// How the law ended (see [`GuidanceStatus`]).
    pub fn status(&self) -> GuidanceStatus {
        verdict(self.correction, self.check_m)
    }

    /// The present phase.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Whether the law has flown phase `m`.
    pub fn flew(&self, m: Mode) -> bool {
        self.flown & m.bit() != 0
    }

    /// Position and velocity (inertial, or Earth-relative once RELVELSW is set) in the
    /// Earth-fixed axes of the present instant.
    fn vectors(&self, y: &EntryState) -> (Vec3, Vec3) {
        let (sf, cf) = y[LAT].sin_cos();
        let (sl, cl) = y[LON].sin_cos();
        let (sg, cg) = y[GAMMA].sin_cos();
        let (sp, cp) = y[PSI].sin_cos();
        let up = [cf * cl, cf * sl, sf];
        let east = [-sl, cl, 0.0];
        let north = [-sf * cl, -sf * sl, cf];
        let ground = if self.relvelsw {
            0.0
        } else {
            self.planet.omega_rad_s * (self.planet.radius_m + y[H]) * cf
        };
        let (ve, vn, vu) = (y[V] * cg * cp + ground, y[V] * cg * sp, y[V] * sg);
        let v = std::array::from_fn(|i| ve * east[i] + vn * north[i] + vu * up[i]);
        (up, v)
    }

    /// The target vector at the end of a flight `t_go` long, in today's Earth-fixed axes
    /// (EARROT: the Earth turns it east meanwhile).
    fn target_vector(&self, t_go: f64) -> Vec3 {
        let (sf, cf) = self.target.latitude_rad.sin_cos();
        let lon = self.target.longitude_rad + self.planet.omega_rad_s * t_go;
        [cf * lon.cos(), cf * lon.sin(), sf]
    }

    /// TARGETNG with the sensed load `sensed`.
    fn targeting(&mut self, y: &EntryState, sensed: Sensed) {
        let (r, vel) = self.vectors(y);
        self.v = dot(vel, vel).sqrt();
        self.vsq = (self.v / VSAT).powi(2);
        self.leq = (self.vsq - 1.0) * GS;
        self.rdot = dot(vel, r);
        // The accelerometers' average over the cycle extrapolated to its end (GETETA) is the
        // load now.
        self.d = sensed.drag_m_s2.hypot(sensed.lift_m_s2);
        let uni = unit(cross(vel, r));
        // The time to go: RE θ/V in the final phase (SUBETA), 1,000 s a radian before it,
        // none with the relative velocity (the target is then taken where it is now).
        let t_go = if self.relvelsw {
            0.0
        } else if self.egsw {
            RE * self.thetah / self.v
        } else {
            KTETA_S_PER_RAD * self.thetah
        };
        if self.egsw && self.v < VMIN {
            self.relvelsw = true;
        }
        let rt = self.target_vector(t_go);
        self.latang = dot(rt, uni);
        let c = cross(rt, r);
        self.goneby = dot(c, uni) < 0.0;
        self.thetah = dot(c, c).sqrt().atan2(dot(rt, r));
        self.g05sw = self.d >= G05;
        if self.g05sw && sensed.drag_m_s2 > 0.0 {
            self.ld_calc = sensed.lift_m_s2.abs() / sensed.drag_m_s2;
        }
    }

    /// STARTENT: the first target vector (500 s ahead), and the side to bank to.
    fn start(&mut self, y: &EntryState) {
        self.started = true;
        let (r, vel) = self.vectors(y);
        let rt = self.target_vector(T_GO_INITIAL_S);
        self.thetah = dot(rt, r).clamp(-1.0, 1.0).acos();
        let latang = dot(rt, unit(cross(vel, r)));
        // K2ROLL = −SGN(LATANG).
        self.k2roll = if latang > 0.0 { -1.0 } else { 1.0 };
    }

    /// One cycle: the roll command in the law's frame (ROLLC, our sign).
    fn steer(&mut self, y: &EntryState, sensed: Sensed) -> f64 {
        if !self.started {
            self.start(y);
        }
        self.targeting(y, sensed);
        if self.lad.is_nan() || self.lad <= 1e-6 {
            // No lift to steer with (α 0° on an axisymmetric capsule): the bank is held.
            if self.g05sw {
                self.correction = Correction::AtBound;
            }
            return self.rollc;
        }
        match self.mode {
            Mode::InitRoll => self.initroll(),
            Mode::Huntest => self.huntest(),
            Mode::Upcontrol => self.upcontrl(),
            Mode::Kepler => self.kep2(),
            Mode::Final => self.predict3(),
            Mode::SteerOff => {}
        }
        self.flown |= self.mode.bit();
        self.rollc
    }

    fn set_mode(&mut self, m: Mode) {
        self.mode = m;
        self.flown |= m.bit();
    }

    /// INITROLL.
    fn initroll(&mut self) {
        if !self.inrlsw {
            if !self.g05sw {
                // The entry bank, to 0.05 g.
                self.rollc = self.initial_bank;
                return;
            }
            self.kat = kat(self.leq);
            self.gonepast = false;
            self.inrlsw = true;
            if self.v < VFINAL1 {
                // Too slow for a skip's programs: idle until the Kepler phase's end.
                self.set_mode(Mode::Kepler);
                self.limit_ld();
                return;
            }
            self.d0 = KA3 * self.leq / GS + KA4;
            self.l_d = if captures_lift_down(self.v, self.rdot) {
                -self.lad
            } else {
                self.lad
            };
            self.limit_ld();
            return;
        }
        if self.rdot + VRCONT >= 0.0 {
            // FOREHUNT.
            self.diffold = 0.0;
            self.dlewd = DLEWD0;
            self.lewd = LEWD1;
            self.set_mode(Mode::Huntest);
            self.huntest();
            return;
        }
        if self.kat - self.d >= 0.0 {
            self.limit_ld();
        } else {
            self.constd();
        }
    }

    /// CONSTD: the constant-drag controller at D0.
    fn constd(&mut self) {
        let rdotref = -2.0 * HS * self.d0 / self.v;
        self.l_d = -self.leq / self.d0 + C16 * (self.d - self.d0) - C17 * (self.rdot - rdotref);
        self.negtests();
    }

    /// NEGTESTS: no lift down at high drag, where reversals roll over the top.
    fn negtests(&mut self) {
        if self.l_d.abs() >= 1.0 {
            return self.gomax(self.l_d);
        }
        if self.d >= C20 {
            self.latsw = false;
            if self.l_d < 0.0 {
                self.l_d = 0.0;
            }
        }
        self.limit_ld();
    }

    /// GOMAXL/D: full lift up or down, then the G limiter.
    fn gomax(&mut self, s: f64) {
        self.l_d = self.lad * sign(s);
        self.glimiter();
    }

    /// DHOOKYQ7: the reference exit's drag at speed `x`.
    fn dhook_at(&self, x: f64) -> f64 {
        ((1.0 - x / self.fact1).powi(2) - self.alp) / self.fact2
    }

    /// HUNTEST, its passes within the cycle.
    fn huntest(&mut self) {
        for _ in 0..HUNT_PASSES {
            if let Hunt::Done = self.hunt_pass() {
                return;
            }
        }
        // Still iterating: the command is held meanwhile, and the iteration goes on next
        // cycle from where it is.
        self.correction = Correction::Unmet;
    }

    fn hunt_pass(&mut self) -> Hunt {
        let (v, rdot, d) = (self.v, self.rdot, self.d);
        self.a1 = d;
        let tem1b = if rdot < 0.0 { self.lad } else { self.lewd };
        self.v1 = v + rdot / tem1b;
        self.a0 = (self.v1 / v).powi(2) * (d + rdot * rdot / (2.0 * C1 * HS * tem1b));
        if rdot < 0.0 {
            self.a1 = self.a0;
        }
        if self.l_d < 0.0 {
            self.v1 -= VQUIT;
        }
        let v1 = self.v1;
        self.alp = 2.0 * C1 * HS * self.a0 / (self.lewd * v1 * v1);
        self.fact1 = v1 / (1.0 - self.alp);
        self.fact2 = self.alp * (self.alp - 1.0) / self.a0;
        self.vl = self.fact1 * (1.0 - (self.fact2 * self.q7 + self.alp).max(0.0).sqrt());
        self.gammal1 = self.lewd * (v1 - self.vl) / self.vl;
        if self.vl.is_nan() || self.vl < VLMIN {
            self.prefinal();
            return Hunt::Done;
        }
        if self.vl > VSAT {
            // BECONSTD.
            self.constd();
            return Hunt::Done;
        }
        self.dvl = VSAT - self.vl;
        self.vs1 = VSAT;
        if VSAT - v1 >= 0.0 {
            self.dvl = v1 - self.vl;
            self.vs1 = v1;
        }
        self.dhook = self.dhook_at(self.vs1);
        self.ahookdv = CHOOK * (self.dhook / self.q7 - 1.0);
        let hook = CH1 * GS * self.dvl * self.dvl * (1.0 + self.ahookdv) / self.dhook;
        let mut gammal = self.gammal1 - hook / (self.vl * self.vl);
        if gammal < 0.0 {
            // NEGAMA: the exit speed at which the reference exit is level, and its drag.
            let slope = (2.0 + 3.0 * self.ahookdv) * CH1 * GS * self.dvl / (self.dhook * self.vl);
            self.vl += gammal * self.vl / (self.lewd - slope);
            self.q7 = self.dhook_at(self.vl);
            gammal = 0.0;
        }
        self.gammal1 += Q19 * (gammal - self.gammal1);
        // RANGER: Kepler arc, final phase, up phase, pull-out and the exit angle's correction.
        let askep = askep((self.vl / VSAT).powi(2), gammal);
        let asp1 = self.q2 + Q3 * self.vl;
        let aspup =
            HS / RE * (self.a0 * self.vl * self.vl / (self.q7 * v1 * v1)).ln() / self.gammal1;
        let aspdwn = -rdot * v / (self.a0 * self.lad * RE);
        let asp3 = Q5 * (Q6 - gammal);
        let diff = askep + asp1 + aspup + aspdwn + asp3 - self.thetah;
        if !diff.is_finite() {
            // No prediction this cycle: constant drag, and a fresh start next cycle.
            self.q7 = Q7F;
            self.constd();
            return Hunt::Done;
        }
        if diff.abs() < HUNT_TOL {
            self.set_mode(Mode::Upcontrol);
            self.upcontrl();
            return Hunt::Done;
        }
        if !self.hind && diff >= 0.0 {
            // DCONSTD: even this exit is long; constant drag, and the test again next cycle.
            self.diffold = diff;
            self.q7 = Q7F;
            self.constd();
            return Hunt::Done;
        }
        // GETDLEWD: a secant step on LEWD.
        let den = self.diffold - diff;
        if den != 0.0 {
            self.dlewd *= diff / den;
        }
        if self.lewd + self.dlewd < 0.0 {
            self.dlewd = -self.lewd / 2.0;
        }
        self.lewd += self.dlewd;
        if self.lewd >= 1.0 {
            // LEWDOVFL.
            self.lewd = NEARONE;
            self.diffold = diff;
            self.q7 = Q7F;
            self.constd();
            return Hunt::Done;
        }
        self.hind = true;
        self.diffold = diff;
        self.q7 = Q7F;
        Hunt::Again
    }

    /// UPCONTRL.
    fn upcontrl(&mut self) {
        let (v, rdot, d) = (self.v, self.rdot, self.d);
        if d > C21 {
            self.noswitch = true;
        }
        if v > self.v1 {
            // DOWNCNTL: to the pull-out at V1 along ṙ = LAD (V1 − V).
            let rdtr = self.lad * (self.v1 - v);
            let dref = (v / self.v1).powi(2) * self.a0
                - (self.v1 - v).powi(2) * self.lad / (2.0 * C1 * HS);
            self.l_d = self.lad + C16 * (d - dref) - C17 * (rdot - rdtr);
            return self.negtests();
        }
        if d < self.q7 {
            self.set_mode(Mode::Kepler);
            return self.kep2();
        }
        if rdot < 0.0 && v - self.vl - C18 < 0.0 {
            return self.prefinal();
        }
        if d - self.a0 >= 0.0 {
            self.l_d = self.lad;
            return self.limit_ld();
        }
        let vref = self.fact1 * (1.0 - (self.fact2 * d + self.alp).max(0.0).sqrt());
        let mut rdotref = self.lewd * (self.v1 - vref);
        if self.vs1 - vref >= 0.0 {
            let dv = self.vs1 - vref;
            rdotref -=
                CH1 * GS * dv * dv * (1.0 + self.ahookdv * dv / self.dvl) / (self.dhook * vref);
        }
        if d - Q7MIN >= 0.0 {
            self.factor = (d - self.q7) / (self.a1 - self.q7);
        }
        let f = self.factor;
        let mut dld = -KB2 * f * (KB1 * f * (rdot - rdotref) + v - vref);
        if dld.abs() >= 16.0 {
            return self.gomax(dld);
        }
        if dld.abs() > POINT1 {
            dld = sign(dld) * (POINT1 + POINT1 * (dld.abs() - POINT1));
        }
        let l_d = self.lewd + dld;
        if l_d.abs() >= 1.0 {
            return self.gomax(l_d);
        }
        self.l_d = l_d;
        self.negtests();
    }

    /// KEP2: lift up out of the air, the command held in it, to the final phase when the
    /// drag is back.
    fn kep2(&mut self) {
        if self.d > Q7F_KDMIN {
            return self.prefinal();
        }
        if !self.g05sw {
            self.rollc = 0.0;
        }
    }

    /// PREFINAL.
    fn prefinal(&mut self) {
        self.set_mode(Mode::Final);
        self.egsw = true;
        self.predict3();
    }

    /// PREDICT3: the final phase on the reference table.
    fn predict3(&mut self) {
        if self.v < VQUIT {
            self.set_mode(Mode::SteerOff);
            return;
        }
        let r = reference_at(self.v);
        let predang = r.range_to_go_rad
            + r.f1 * (self.d - r.drag_m_s2)
            + r.f2 * (self.rdot - r.altitude_rate_m_s);
        if self.gonepast {
            return self.gomax(-1.0);
        }
        if self.goneby {
            self.gonepast = true;
            return self.gomax(-1.0);
        }
        self.dnrngerr = predang - self.thetah;
        let x = K3 * (self.thetah - predang) / r.f3;
        if x.abs() >= 1.0 {
            return self.gomax(x);
        }
        let l_d = self.lod + x;
        if l_d.abs() >= 1.0 {
            return self.gomax(l_d);
        }
        self.l_d = l_d;
        self.glimiter();
    }

    /// GLIMITER: full lift up when the descent would carry the load past GMAX.
    fn glimiter(&mut self) {
        let (d, g) = (self.d, self.gmax);
        if g / 2.0 - d > 0.0 {
            return self.limit_ld();
        }
        if g - d < 0.0 {
            self.l_d = self.lad;
            return self.limit_ld();
        }
        let x2 = 2.0 * HS * (g - d) * (self.leq / g + self.lad) + (2.0 * HS * g / self.v).powi(2);
        if self.rdot + x2.max(0.0).sqrt() < 0.0 {
            self.l_d = self.lad;
        }
        self.limit_ld();
    }

    /// LIMITL/D: the lateral logic, and the roll command.
    fn limit_ld(&mut self) {
        let mut l_d1 = self.l_d;
        if !self.gonepast {
            let mut y = self.klat * self.vsq + LATBIAS;
            let side = self.latang * sign(self.k2roll);
            let test = if self.l_d.abs() < self.ld_cminr {
                true
            } else if side < 0.0 {
                // L357: banked toward the target near full lift up or down: keep 15° of
                // lateral lift.
                l_d1 = self.ld_cminr * sign(self.l_d);
                false
            } else {
                y /= 2.0;
                true
            };
            if test && side - y > 0.0 {
                if self.noswitch {
                    self.noswitch = false;
                } else {
                    self.k2roll = -self.k2roll;
                    self.reversals += 1;
                }
            }
        }
        let c = l_d1 / self.lad;
        // The listing's roll is positive to the left: ours is −ROLLC.
        self.rollc = -self.k2roll * c.clamp(-1.0, 1.0).acos();
        self.noswitch = false;
        // At a bound when the L/D asked for is full lift up or down or beyond (the lateral
        // reserve then takes its 15° from a command already at the bound).
        self.correction = if self.l_d.abs() >= self.lad {
            Correction::AtBound
        } else {
            Correction::Met
        };
    }
}

impl<D: DensityModel> BankControl for Apollo<'_, D> {
    fn next_time(&self, t: f64) -> f64 {
        if self.last_run.is_finite() {
            (self.last_run + CYCLE_S).max(t)
        } else {
            t + CYCLE_S
        }
    }

    fn update(&mut self, t: f64, y: &EntryState, sensed: Sensed) -> f64 {
        self.last_run = t;
        let now = sensed.bank_rad;
        let law_now = wrap_pi(now - self.roll);
        let cmd = self.steer(
            y,
            Sensed {
                bank_rad: law_now,
                ..sensed
            },
        );
        let c = dap_command(now, law_now, cmd, self.latsw);
        // The DAP sets LATSW again once it has used it.
        self.latsw = true;
        c
    }

    fn finish(&mut self, t: f64, y: &EntryState) {
        if self.correction != Correction::None {
            let (v, p) = (&self.vehicle, self.planet);
            self.check_m = predicted_miss_m(v, p, self.air, &self.target, t, y);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table's units, by hand from the listing's scalings (2VS = 51,532.3946 ft/s, 25 g =
    /// 805 ft/s², ranges in units of 2,700 NM), and against the RTCC's entry simulation in
    /// Project Apollo (NASSP), whose table for a later program revision states the same points
    /// in ft/s, ft/s² and NM (its low-speed ranges were revised: compared above 2 km/s only).
    #[test]
    fn the_reference_table_in_si_units() {
        let (ft, nm) = (0.3048, 1.0 / 3_437.746_77);
        let t = &REFERENCE;
        // 0.019288 × 51,532.3946 = 993.957 ft/s; 0.456023 × 51,532.3946 = 23,499.96 ft/s.
        assert!((t[0].velocity_m_s - 993.957 * ft).abs() < 1e-3);
        assert!((t[11].velocity_m_s - 23_499.96 * ft).abs() < 1e-2);
        // F1: −0.010337 × 2700/805 = −0.0346707 NM per ft/s² (NASSP: −0.0346).
        assert!((t[0].f1 - (-0.034_670_7 * nm / ft)).abs() < 1e-6 * t[0].f1.abs());
        // F2: 0.0478599 × 2700 / 51,532.3946 = 0.00250758 NM per ft/s (NASSP: 0.002507).
        assert!((t[0].f2 - 0.002_507_58 * nm / ft).abs() < 1e-5 * t[0].f2);
        // ṙ: −0.0134001 × 51,532.3946 = −690.539 ft/s (NASSP: −690.9).
        assert!((t[0].altitude_rate_m_s - (-690.539 * ft)).abs() < 1e-3);
        // DREFR: 0.051099 × 805 = 41.1347 ft/s² (NASSP: 41.15).
        assert!((t[0].drag_m_s2 - 41.1347 * ft).abs() < 1e-4);
        // RTOGO: 0.0008067 × 2700 = 2.17809 NM; 0.294185185 × 2700 = 794.300 NM (NASSP: 794.3).
        assert!((t[0].range_to_go_rad - 2.178_09 * nm).abs() < 1e-9);
        assert!((t[12].range_to_go_rad - 794.3 * nm).abs() < 1e-7);
        // F3: 0.558519 × 2700 = 1,508.00 NM (NASSP: 1,508.0).
        assert!((t[12].f3 - 1_508.0 * nm).abs() < 1e-6);
        // The third-party table where the revisions agree: F1, F2, DREFR to its rounding.
        let nassp: [(usize, f64, f64, f64); 4] = [
            (6, -0.3305, 0.06139, 118.7),
            (8, -0.4956, 0.09982, 120.4),
            (9, -0.6483, 0.1335, 95.4),
            (11, -3.354, 0.3046, 6.4),
        ];
        for (i, f1, f2, d) in nassp {
            let r = &t[i];
            assert!(
                (r.f1 * ft / nm / f1 - 1.0).abs() < 2e-3,
                "F1 at {i}: {}",
                r.f1
            );
            assert!(
                (r.f2 * ft / nm / f2 - 1.0).abs() < 2e-3,
                "F2 at {i}: {}",
                r.f2
            );
            assert!((r.drag_m_s2 / ft / d - 1.0).abs() < 5e-3, "DREFR at {i}");
        }
        // Between two points the reference is linear in V (GRAD): halfway, the mean.
        let mid = reference_at(0.5 * (t[5].velocity_m_s + t[6].velocity_m_s));
        let mean = 0.5 * (t[5].range_to_go_rad + t[6].range_to_go_rad);
        assert!((mid.range_to_go_rad - mean).abs() < 1e-12);
    }

    /// ASKEP against a two-body flight integrated from the exit back to its radius: the
    /// listing's series (sin γ = γ) leaves a relative error of about γ²/6.
    #[test]
    fn askep_is_the_vacuum_arc() {
        let mu = crate::physics::constants::EARTH_MU_M3_S2;
        let r0 = 6.5e6;
        for (nu, gamma) in [(0.85, 0.035), (0.9, 0.05), (0.7, 0.08), (0.95, 0.02)] {
            let v = (nu * mu / r0).sqrt();
            let (mut r, mut rdot, mut theta) = (r0, v * f64::sin(gamma), 0.0);
            let h = r0 * v * f64::cos(gamma);
            let f = |r: f64| (h * h / r.powi(3) - mu / (r * r), h / (r * r));
            let dt = 0.05;
            loop {
                // RK4 on (r, ṙ, θ).
                let (a1, c1) = f(r);
                let (k1r, k1v) = (rdot, a1);
                let (a2, c2) = f(r + 0.5 * dt * k1r);
                let (k2r, k2v) = (rdot + 0.5 * dt * k1v, a2);
                let (a3, c3) = f(r + 0.5 * dt * k2r);
                let (k3r, k3v) = (rdot + 0.5 * dt * k2v, a3);
                let (a4, c4) = f(r + dt * k3r);
                let (k4r, k4v) = (rdot + dt * k3v, a4);
                let rn = r + dt / 6.0 * (k1r + 2.0 * k2r + 2.0 * k3r + k4r);
                let tn = theta + dt / 6.0 * (c1 + 2.0 * c2 + 2.0 * c3 + c4);
                let vn = rdot + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
                if rn < r0 && vn < 0.0 {
                    theta += (r - r0) / (r - rn) * (tn - theta);
                    break;
                }
                (r, rdot, theta) = (rn, vn, tn);
            }
            let rel = (askep(nu, gamma) - theta) / theta;
            assert!(
                rel.abs() < gamma * gamma / 4.0,
                "ν {nu}, γ {gamma}: {} against {theta} ({rel:e})",
                askep(nu, gamma)
            );
        }
    }

    /// The capture test and KAT by hand: V − 26,600 ft/s + 19,749,550 ft/s (ṙ/V)³.
    #[test]
    fn the_capture_test_and_kat() {
        let ft = 0.3048;
        let v = 36_000.0 * ft;
        // ṙ/V = −0.06: 36,000 − 26,600 − 4,265.9 = 5,134 > 0: lift down (shallow).
        assert!(captures_lift_down(v, -0.06 * v));
        // ṙ/V = −0.10: 36,000 − 26,600 − 19,749.6 < 0: lift up (steep).
        assert!(!captures_lift_down(v, -0.10 * v));
        // The boundary at V = 36,000 ft/s: (ṙ/V)³ = −9,400/19,749,550, ṙ/V = −0.078077.
        assert!(captures_lift_down(v, -0.0780 * v));
        assert!(!captures_lift_down(v, -0.0782 * v));
        // KAT: LEQ = 0.5 g gives 1.3/8 + 0.2 = 0.3625 g; LEQ = 1 g gives 1.5 g, KALIM.
        let g = 32.2 * ft;
        assert!((kat(0.5 * g) - 0.3625 * g).abs() < 1e-12);
        assert!((kat(1.2 * g) - 1.5 * g).abs() < 1e-12);
    }

    /// The DAP's two ways from 170° to −170°: the shortest through 180° (20°), or over the
    /// top through 0° (340°).
    #[test]
    fn a_reversal_rolls_the_short_way_unless_guidance_asks_for_over_the_top() {
        let (now, cmd) = (170f64.to_radians(), (-170f64).to_radians());
        let short = dap_command(now, now, cmd, true);
        assert!((short - 190f64.to_radians()).abs() < 1e-12, "{short}");
        let top = dap_command(now, now, cmd, false);
        assert!((top - cmd).abs() < 1e-12, "{top}");
        // A vehicle already past 180° (at 190°, the law's −170°) rolling over the top to 30°
        // goes on through 360° (lift up) to 390°, not back through 180°.
        let now = 190f64.to_radians();
        let top = dap_command(now, wrap_pi(now), 30f64.to_radians(), false);
        assert!((top - 30f64.to_radians() - TAU).abs() < 1e-12, "{top}");
    }
}
