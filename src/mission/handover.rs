//! Hand-over at the entry interface: an inertial (GCRS) state → the entry kernel's
//! Earth-relative V, γ, ψ, h, latitude, longitude over its rotating spherical Earth.
//!
//! The GCRS state is turned Earth-fixed by [`gcrs_to_itrs`] at the epoch of the crossing
//! (Earth rotation angle, plus precession–nutation unless only the angle is asked for), the
//! velocity made Earth-relative by removing ω × r with the kernel's ω, and then, on the
//! kernel's sphere of radius R_E: h = |r| − R_E, geocentric latitude φ = asin(z/|r|),
//! longitude θ = atan2(y, x), and with the local east, north and up unit vectors
//! ê = (−sin θ, cos θ, 0), n̂ = (−sin φ cos θ, −sin φ sin θ, cos φ), û = r/|r|:
//! V = |v_rel|, γ = asin(v_rel·û / V), ψ = atan2(v_rel·n̂, v_rel·ê) (north from east).

use nalgebra::Vector3;

use crate::kernel::EntryInterface;
use crate::physics::constants::{EARTH_OMEGA_RAD_S, EARTH_RADIUS_M};
use crate::physics::time::{gcrs_to_itrs, to_earth_fixed, EarthOrientation, Epoch};

/// The entry interface of a GCRS state at `epoch` (the instant of the state).
pub fn entry_interface(
    r_gcrs: &Vector3<f64>,
    v_gcrs: &Vector3<f64>,
    epoch: Epoch,
    model: EarthOrientation,
) -> EntryInterface {
    let m = gcrs_to_itrs(epoch, model);
    let (rf, vf) = to_earth_fixed(&m, r_gcrs, v_gcrs, EARTH_OMEGA_RAD_S);
    earth_fixed_to_entry(&rf, &vf)
}

/// V, γ, ψ, h, φ, θ of an Earth-fixed position and Earth-relative velocity.
pub(crate) fn earth_fixed_to_entry(rf: &Vector3<f64>, vf: &Vector3<f64>) -> EntryInterface {
    let r = rf.norm();
    let lat = (rf.z / r).asin();
    let lon = rf.y.atan2(rf.x);
    let (slat, clat) = lat.sin_cos();
    let (slon, clon) = lon.sin_cos();
    let east = Vector3::new(-slon, clon, 0.0);
    let north = Vector3::new(-slat * clon, -slat * slon, clat);
    let up = rf / r;
    let speed = vf.norm();
    EntryInterface {
        altitude_m: r - EARTH_RADIUS_M,
        velocity_m_s: speed,
        gamma_rad: (vf.dot(&up) / speed).asin(),
        heading_rad: vf.dot(&north).atan2(vf.dot(&east)),
        latitude_rad: lat,
        longitude_rad: lon,
    }
}
