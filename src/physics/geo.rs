//! Great-circle geometry on the sphere: downranges, targets and misses (angles in radians).

/// Central angle between two points (haversine, well-conditioned for short arcs).
pub(crate) fn central_angle(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let s_lat = ((lat2 - lat1) / 2.0).sin();
    let s_lon = ((lon2 - lon1) / 2.0).sin();
    let a = s_lat * s_lat + lat1.cos() * lat2.cos() * s_lon * s_lon;
    2.0 * a.sqrt().min(1.0).asin()
}

/// Initial bearing (clockwise from north) of the great circle from point 1 to point 2.
pub(crate) fn bearing(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let dlon = lon2 - lon1;
    let y = dlon.sin() * lat2.cos();
    let x = lat1.cos() * lat2.sin() - lat1.sin() * lat2.cos() * dlon.cos();
    y.atan2(x)
}

/// The point reached from `(lat, lon)` along `bearing` through the central angle `angle`.
pub fn destination(lat: f64, lon: f64, bearing: f64, angle: f64) -> (f64, f64) {
    let (sl, cl) = lat.sin_cos();
    let (sa, ca) = angle.sin_cos();
    let lat2 = (sl * ca + cl * sa * bearing.cos()).clamp(-1.0, 1.0).asin();
    let lon2 = lon + (bearing.sin() * sa * cl).atan2(ca - sl * lat2.sin());
    (lat2, lon2)
}

/// Where `p` lies against the great circle from `a` toward `b`: (along-track angle from `a`,
/// cross-track angle, positive to the right of the track).
pub(crate) fn along_cross(a: (f64, f64), b: (f64, f64), p: (f64, f64)) -> (f64, f64) {
    let d_ap = central_angle(a.0, a.1, p.0, p.1);
    let dtheta = bearing(a.0, a.1, p.0, p.1) - bearing(a.0, a.1, b.0, b.1);
    let xt = (d_ap.sin() * dtheta.sin()).clamp(-1.0, 1.0).asin();
    let at = (d_ap.cos() / xt.cos()).clamp(-1.0, 1.0).acos();
    (if dtheta.cos() < 0.0 { -at } else { at }, xt)
}

/// An angle wrapped into (−π, π].
pub(crate) fn wrap_pi(x: f64) -> f64 {
    let w = (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    if w == -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn along_the_equator() {
        // Due east along the equator: bearing 90°, a quarter circle reaches 90° E.
        let (lat, lon) = destination(0.0, 0.0, FRAC_PI_2, FRAC_PI_2);
        assert!(lat.abs() < 1e-15 && (lon - FRAC_PI_2).abs() < 1e-15);
        assert!((bearing(0.0, 0.0, 0.0, 0.3) - FRAC_PI_2).abs() < 1e-15);
        assert!((central_angle(0.0, 0.0, 0.0, 0.3) - 0.3).abs() < 1e-15);
        // A point 0.01 rad south of the track (to the right going east) at 0.2 rad along.
        let (at, xt) = along_cross((0.0, 0.0), (0.0, 0.5), (-0.01, 0.2));
        assert!(
            (at - 0.2).abs() < 1e-4 && (xt - 0.01).abs() < 1e-6,
            "{at} {xt}"
        );
        // Behind the start: negative along-track.
        let (at, _) = along_cross((0.0, 0.0), (0.0, 0.5), (0.0, -0.1));
        assert!((at + 0.1).abs() < 1e-12);
    }

    #[test]
    fn destination_and_back() {
        let (lat, lon) = destination(0.3, -1.0, 0.7, 0.4);
        assert!((central_angle(0.3, -1.0, lat, lon) - 0.4).abs() < 1e-12);
        assert!((bearing(0.3, -1.0, lat, lon) - 0.7).abs() < 1e-12);
    }
}
