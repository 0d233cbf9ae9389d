//! Guided flights from the campaign's stored time histories: the bank the law commanded
//! against the bank the actuator flew (`bank`), and the ground track, crossrange and altitude
//! of skip entries (`ground-track`). A ground track on equal-scale latitude and longitude
//! hides the lateral motion (100 km across 8,000 km is a pixel), so the crossrange is drawn
//! on its own axis against the distance along the entry-to-target great circle.

use std::path::PathBuf;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::ellipse::wrap180;
use super::style::*;
use super::{CampaignData, Figure, PlotResult};
use crate::output::error::Result;
use crate::physics::constants::EARTH_RADIUS_M;
use crate::physics::geo::along_cross;
use crate::store::columns::Table;

/// Guided time histories read for the figures at most (the lowest case ids stored).
pub(crate) const MAX_TRACKS: usize = 12;

/// A climb of more than this after the first pull-out, km, with the load below
/// [`SKIP_LOAD_G`] at its top, is a skip (the kernel's `skip_apogee_km` in the samples).
const SKIP_RISE_KM: f64 = 10.0;
const SKIP_LOAD_G: f64 = 0.05;

const COMMAND: RGBColor = RGBColor(0, 0, 0);
const FLOWN: RGBColor = RGBColor(0, 114, 178);
const TRACK: RGBColor = RGBColor(0, 150, 80);

/// One stored time history of a guided case.
#[derive(Clone, Debug, Default)]
pub struct Track {
    pub case_id: u64,
    pub vehicle: String,
    /// The case's target (latitude, longitude), deg; None until matched with its row.
    pub target: Option<(f64, f64)>,
    pub time_s: Vec<f64>,
    pub altitude_km: Vec<f64>,
    pub latitude_deg: Vec<f64>,
    pub longitude_deg: Vec<f64>,
    pub gamma_deg: Vec<f64>,
    pub load_g: Vec<f64>,
    pub bank_deg: Vec<f64>,
    pub command_deg: Vec<f64>,
}

impl Track {
    /// The apogee of a skip in the samples, km: the highest point after the first pull-out
    /// (γ turning up under load), if it climbs more than [`SKIP_RISE_KM`] with the load
    /// below [`SKIP_LOAD_G`] there.
    pub fn skip_apogee_km(&self) -> Option<f64> {
        let n = self.time_s.len();
        let pull_out = (1..n).find(|&i| {
            self.gamma_deg[i - 1] < 0.0 && self.gamma_deg[i] >= 0.0 && self.load_g[i] > SKIP_LOAD_G
        })?;
        let (top, h) = (pull_out..n)
            .map(|i| (i, self.altitude_km[i]))
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        (h - self.altitude_km[pull_out] > SKIP_RISE_KM && self.load_g[top] < SKIP_LOAD_G)
            .then_some(h)
    }

    /// Each sample in the approach frame of the case's target: (along, across) km, along
    /// the great circle from the first sample (the entry interface) toward the target, and
    /// across it (positive right). None without a target.
    pub(crate) fn along_cross_km(&self) -> Option<Vec<(f64, f64)>> {
        let (tla, tlo) = self.target?;
        let a = (
            self.latitude_deg.first()?.to_radians(),
            self.longitude_deg.first()?.to_radians(),
        );
        let b = (tla.to_radians(), tlo.to_radians());
        let km = EARTH_RADIUS_M / 1e3;
        Some(
            self.latitude_deg
                .iter()
                .zip(&self.longitude_deg)
                .map(|(la, lo)| {
                    let (at, xt) = along_cross(a, b, (la.to_radians(), lo.to_radians()));
                    (at * km, xt * km)
                })
                .collect(),
        )
    }

    /// The target in the approach frame: (along, 0) km.
    pub(crate) fn target_along_km(&self) -> Option<f64> {
        let (tla, tlo) = self.target?;
        let a = (
            self.latitude_deg.first()?.to_radians(),
            self.longitude_deg.first()?.to_radians(),
        );
        let b = (tla.to_radians(), tlo.to_radians());
        Some(along_cross(a, b, b).0 * EARTH_RADIUS_M / 1e3)
    }
}

/// The time histories in `parts` (verified trajectory parts, in batch order), split by case,
/// for at most [`MAX_TRACKS`] cases.
pub(crate) fn read_tracks(parts: &[PathBuf]) -> Result<Vec<Track>> {
    let mut tracks: Vec<Track> = Vec::new();
    for part in parts {
        let t = Table::read(part)?;
        let ids = t.u64s("case_id")?;
        let vehicles = t.strings("vehicle")?;
        let col = |name: &str| -> Result<Vec<f64>> {
            Ok(t.f64s(name)?
                .into_iter()
                .map(|x| x.unwrap_or(f64::NAN))
                .collect())
        };
        let (time, h, lat, lon) = (
            col("time_s")?,
            col("altitude_m")?,
            col("latitude_deg")?,
            col("longitude_deg")?,
        );
        let (gamma, load, bank, cmd) = (
            col("gamma_deg")?,
            col("load_factor_g")?,
            col("bank_deg")?,
            col("bank_command_deg")?,
        );
        for (i, &id) in ids.iter().enumerate() {
            if tracks.last().is_none_or(|t| t.case_id != id) {
                if tracks.len() == MAX_TRACKS {
                    return Ok(tracks);
                }
                tracks.push(Track {
                    case_id: id,
                    vehicle: vehicles[i].clone(),
                    ..Track::default()
                });
            }
            let tr = tracks.last_mut().expect("pushed above");
            tr.time_s.push(time[i]);
            tr.altitude_km.push(h[i] / 1e3);
            tr.latitude_deg.push(lat[i]);
            tr.longitude_deg.push(lon[i]);
            tr.gamma_deg.push(gamma[i]);
            tr.load_g.push(load[i]);
            tr.bank_deg.push(bank[i]);
            tr.command_deg.push(cmd[i]);
        }
    }
    Ok(tracks)
}

/// Below the title (`head` pixels): a top panel of 55 % of the rest, a bottom one, and a
/// 60-pixel legend strip.
fn two_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    head: i32,
) -> (
    DrawingArea<DB, Shift>,
    DrawingArea<DB, Shift>,
    DrawingArea<DB, Shift>,
) {
    let (_, h) = root.dim_in_pixel();
    let (_, body) = root.split_vertically(head);
    let (top, rest) = body.split_vertically((h - head as u32) * 55 / 100);
    let (bottom, legend) = rest.split_vertically(rest.dim_in_pixel().1.saturating_sub(60));
    (top, bottom, legend)
}

/// The bank commanded against the bank flown, and the altitude, of one guided case (a skip
/// when one is stored, else the first).
pub(crate) struct BankFigure<'a> {
    track: &'a Track,
    campaign: String,
}

impl<'a> BankFigure<'a> {
    pub fn new(data: &'a CampaignData) -> Option<Self> {
        let track = data
            .tracks
            .iter()
            .find(|t| t.skip_apogee_km().is_some())
            .or(data.tracks.first())?;
        Some(Self {
            track,
            campaign: data.describe(),
        })
    }
}

impl Figure for BankFigure<'_> {
    fn stem(&self) -> String {
        "bank".into()
    }

    fn size(&self) -> (u32, u32) {
        (1500, 1000)
    }

    fn what(&self) -> String {
        format!(
            "bank commanded against bank flown, and altitude, of guided case {}",
            self.track.case_id
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).plot()?;
        let t = self.track;
        let skip = t
            .skip_apogee_km()
            .map_or("no skip".to_string(), |h| format!("skip apogee {h:.1} km"));
        let head = draw_title(
            root,
            &format!(
                "Bank angle of guided case {} ({})",
                t.case_id,
                display_name(&t.vehicle)
            ),
            &[
                self.campaign.clone(),
                format!(
                    "the law's command (dashed) and the actuator's bank (solid, within its rate \
                     and acceleration limits); {skip}"
                ),
            ],
        )?;
        let (top, bottom, legend) = two_panels(root, head);
        let x = padded(t.time_s.iter().copied(), 0.01);
        let mut c = panel(
            &top,
            "bank angle (positive: right)",
            (x, (-190.0, 190.0)),
            ("time after the entry interface (s)", "bank (deg)"),
            &signed_ticks(x.1 - x.0),
        )?;
        let pairs = |ys: &[f64]| -> Vec<(f64, f64)> {
            t.time_s
                .iter()
                .zip(ys)
                .filter(|(_, y)| y.is_finite())
                .map(|(&a, &b)| (a, b))
                .collect()
        };
        c.draw_series(DashedLineSeries::new(
            pairs(&t.command_deg),
            10,
            6,
            COMMAND.stroke_width(2),
        ))
        .plot()?;
        c.draw_series(LineSeries::new(pairs(&t.bank_deg), FLOWN.stroke_width(3)))
            .plot()?;
        let alt = padded(t.altitude_km.iter().copied(), 0.04);
        let mut c = panel(
            &bottom,
            "altitude",
            (x, (0.0_f64.min(alt.0), alt.1)),
            ("time after the entry interface (s)", "altitude (km)"),
            &signed_ticks(x.1 - x.0),
        )?;
        c.draw_series(LineSeries::new(
            pairs(&t.altitude_km),
            TRACK.stroke_width(3),
        ))
        .plot()?;
        draw_legend_strip(
            &legend,
            &[
                (Marker::Line(COMMAND, true), "bank commanded".into()),
                (Marker::Line(FLOWN, false), "bank flown".into()),
                (Marker::Line(TRACK, false), "altitude".into()),
            ],
        )
    }
}

/// The ground tracks and altitude profiles of the stored guided skip entries, with their
/// targets.
pub(crate) struct GroundTrackFigure<'a> {
    tracks: Vec<&'a Track>,
    campaign: String,
}

impl<'a> GroundTrackFigure<'a> {
    pub fn new(data: &'a CampaignData) -> Option<Self> {
        let tracks: Vec<&Track> = data
            .tracks
            .iter()
            .filter(|t| t.skip_apogee_km().is_some())
            .collect();
        (!tracks.is_empty()).then(|| Self {
            tracks,
            campaign: data.describe(),
        })
    }
}

impl GroundTrackFigure<'_> {
    const WIDTH: u32 = 1500;

    fn entries(&self) -> Vec<(Marker, String)> {
        let mut entries: Vec<(Marker, String)> = self
            .tracks
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let g = group_style(i);
                (
                    Marker::Stroke(g.colour, g.dash),
                    format!(
                        "case {} (apogee {:.0} km)",
                        t.case_id,
                        t.skip_apogee_km().unwrap_or(f64::NAN)
                    ),
                )
            })
            .collect();
        entries.push((Marker::Cross(BLACK), "target".into()));
        entries
    }
}

impl Figure for GroundTrackFigure<'_> {
    fn stem(&self) -> String {
        "ground-track".into()
    }

    fn size(&self) -> (u32, u32) {
        (
            Self::WIDTH,
            1560 + legend_height(Self::WIDTH, &self.entries()),
        )
    }

    fn what(&self) -> String {
        format!(
            "ground track, crossrange and altitude of {} guided skip entries",
            self.tracks.len()
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).plot()?;
        let head = draw_title(
            root,
            "Guided skip entries",
            &[
                self.campaign.clone(),
                format!(
                    "{} stored time histories that skip: entry interface to touchdown; \
                     crossrange and altitude against the distance along the entry-to-target \
                     great circle",
                    self.tracks.len()
                ),
            ],
        )?;
        let (w, h) = root.dim_in_pixel();
        let entries = self.entries();
        let legend_h = legend_height(w, &entries);
        let (_, body) = root.split_vertically(head);
        let rest = h - head as u32 - legend_h;
        let (top, body) = body.split_vertically(rest * 30 / 100);
        let (middle, body) = body.split_vertically(rest * 35 / 100);
        let (bottom, legend) = body.split_vertically(body.dim_in_pixel().1 - legend_h);

        // Longitudes continuous about the first entry interface's.
        let lon0 = self.tracks[0].longitude_deg[0];
        let unwrap = |lo: f64| lon0 + wrap180(lo - lon0);
        let mut lons: Vec<f64> = Vec::new();
        let mut lats: Vec<f64> = Vec::new();
        for t in &self.tracks {
            lons.extend(t.longitude_deg.iter().map(|&l| unwrap(l)));
            lats.extend(t.latitude_deg.iter().copied());
            if let Some((la, lo)) = t.target {
                lons.push(unwrap(lo));
                lats.push(la);
            }
        }
        let (lon, lat) = equal_km_scales(
            padded(lons, 0.04),
            padded(lats, 0.08),
            plot_px(top.dim_in_pixel()),
        );
        let dx = tick_decimals(lon.1 - lon.0);
        let mut c = panel(
            &top,
            "ground track (equal scales)",
            (lon, lat),
            ("longitude (deg E)", "latitude (deg N)"),
            &move |v| signed(wrap180(v), dx),
        )?;
        for (i, t) in self.tracks.iter().enumerate() {
            let g = group_style(i);
            let pts: Vec<(f64, f64)> = t
                .longitude_deg
                .iter()
                .zip(&t.latitude_deg)
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .map(|(&lo, &la)| (unwrap(lo), la))
                .collect();
            if let Some(&first) = pts.first() {
                c.draw_series(std::iter::once(Circle::new(first, 6, g.colour.filled())))
                    .plot()?;
            }
            draw_line(&mut c, pts, g.dash, g.colour.stroke_width(2))?;
            if let Some((la, lo)) = t.target {
                draw_cross(root, c.backend_coord(&(unwrap(lo), la)), 10, BLACK)?;
            }
        }

        // The approach frame: along and across the entry-to-target great circle.
        let frames: Vec<Vec<(f64, f64)>> = self
            .tracks
            .iter()
            .map(|t| {
                t.along_cross_km()
                    .unwrap_or_default()
                    .into_iter()
                    .filter(|(a, b)| a.is_finite() && b.is_finite())
                    .collect()
            })
            .collect();
        let targets: Vec<f64> = self
            .tracks
            .iter()
            .filter_map(|t| t.target_along_km())
            .collect();
        let x = padded(
            frames
                .iter()
                .flatten()
                .map(|p| p.0)
                .chain(targets.iter().copied()),
            0.01,
        );
        let y = padded(frames.iter().flatten().map(|p| p.1).chain([0.0]), 0.08);
        let mut c = panel(
            &middle,
            "crossrange: across the entry-to-target great circle (positive right)",
            (x, y),
            (
                "distance along the entry-to-target great circle (km)",
                "crossrange (km)",
            ),
            &signed_ticks(x.1 - x.0),
        )?;
        c.draw_series(std::iter::once(PathElement::new(
            vec![(x.0, 0.0), (x.1, 0.0)],
            GREY.stroke_width(1),
        )))
        .plot()?;
        for (i, f) in frames.iter().enumerate() {
            let g = group_style(i);
            draw_line(&mut c, f.clone(), g.dash, g.colour.stroke_width(2))?;
        }
        for &a in &targets {
            draw_cross(root, c.backend_coord(&(a, 0.0)), 10, BLACK)?;
        }

        let profiles: Vec<Vec<(f64, f64)>> = self
            .tracks
            .iter()
            .zip(&frames)
            .map(|(t, f)| {
                f.iter()
                    .zip(&t.altitude_km)
                    .map(|(p, &h)| (p.0, h))
                    .filter(|(a, b)| a.is_finite() && b.is_finite())
                    .collect()
            })
            .collect();
        let y = padded(profiles.iter().flatten().map(|p| p.1), 0.04);
        let mut c = panel(
            &bottom,
            "altitude",
            (x, (0.0_f64.min(y.0), y.1)),
            (
                "distance along the entry-to-target great circle (km)",
                "altitude (km)",
            ),
            &signed_ticks(x.1 - x.0),
        )?;
        for (i, p) in profiles.into_iter().enumerate() {
            let g = group_style(i);
            draw_line(&mut c, p, g.dash, g.colour.stroke_width(2))?;
        }
        draw_legend_strip(&legend, &entries)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A track through the altitudes `h` (km) with the loads `g`, one sample a second; γ
    /// from the altitude's slope.
    fn track(h: &[f64], g: &[f64]) -> Track {
        let n = h.len();
        Track {
            time_s: (0..n).map(|i| i as f64).collect(),
            altitude_km: h.to_vec(),
            gamma_deg: (0..n)
                .map(|i| h[(i + 1).min(n - 1)] - h[i.saturating_sub(1)])
                .collect(),
            load_g: g.to_vec(),
            latitude_deg: vec![0.0; n],
            longitude_deg: vec![0.0; n],
            bank_deg: vec![0.0; n],
            command_deg: vec![0.0; n],
            ..Track::default()
        }
    }

    #[test]
    fn crossrange_is_the_distance_from_the_entry_to_target_great_circle() {
        // Entry at (0, 0), target due east at (0°, 10°E): the track is the equator. A sample
        // at 0.5° N, 5° E lies 0.5° of arc to the left (north of an eastbound track) and,
        // along the track, at 5°: cos(along) = cos(distance) / cos(cross) =
        // cos 0.5° cos 5° / cos 0.5°.
        let t = Track {
            target: Some((0.0, 10.0)),
            latitude_deg: vec![0.0, 0.5, -0.25],
            longitude_deg: vec![0.0, 5.0, 9.0],
            ..Track::default()
        };
        let km = EARTH_RADIUS_M / 1e3 * std::f64::consts::PI / 180.0;
        let f = t.along_cross_km().unwrap();
        assert!(f[0].0.abs() < 1e-9 && f[0].1.abs() < 1e-9, "{f:?}");
        assert!((f[1].0 - 5.0 * km).abs() < 1e-6, "{f:?}");
        assert!((f[1].1 + 0.5 * km).abs() < 1e-6, "{f:?}");
        // South of the track is to its right.
        assert!((f[2].1 - 0.25 * km).abs() < 1e-6, "{f:?}");
        assert!((t.target_along_km().unwrap() - 10.0 * km).abs() < 1e-6);
        assert_eq!(Track::default().along_cross_km(), None);
    }

    #[test]
    fn a_skip_climbs_out_of_the_air_after_its_first_pull_out() {
        // Down to 60 km under load, up to 110 km out of the air, and down again.
        let h = [120.0, 90.0, 60.0, 70.0, 110.0, 80.0, 0.0];
        let g = [0.0, 1.0, 6.0, 3.0, 0.01, 1.0, 0.0];
        assert_eq!(track(&h, &g).skip_apogee_km(), Some(110.0));
        // A climb of 8 km, still in the air at its top (a loft, not a skip).
        let h = [120.0, 90.0, 60.0, 68.0, 40.0, 0.0];
        let g = [0.0, 1.0, 6.0, 2.0, 4.0, 0.0];
        assert_eq!(track(&h, &g).skip_apogee_km(), None);
        // High, but under load at the top.
        let h = [120.0, 90.0, 60.0, 75.0, 40.0, 0.0];
        let g = [0.0, 1.0, 6.0, 0.5, 4.0, 0.0];
        assert_eq!(track(&h, &g).skip_apogee_km(), None);
    }
}
