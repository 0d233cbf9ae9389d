//! Guided flights from the campaign's stored time histories: the bank the law commanded
//! against the bank the actuator flew (`bank`), and the ground track and altitude of skip
//! entries (`ground-track`).

use std::path::PathBuf;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::ellipse::wrap180;
use super::style::*;
use super::{CampaignData, Figure, PlotResult};
use crate::output::error::Result;
use crate::physics::constants::EARTH_RADIUS_M;
use crate::physics::geo::central_angle;
use crate::store::columns::Table;

/// Guided time histories read for the figures at most (the lowest case ids stored).
pub const MAX_TRACKS: usize = 12;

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

    /// Great-circle distance from the first sample, km.
    fn downrange_km(&self) -> Vec<f64> {
        let (la0, lo0) = (
            self.latitude_deg[0].to_radians(),
            self.longitude_deg[0].to_radians(),
        );
        self.latitude_deg
            .iter()
            .zip(&self.longitude_deg)
            .map(|(la, lo)| {
                central_angle(la0, lo0, la.to_radians(), lo.to_radians()) * EARTH_RADIUS_M / 1e3
            })
            .collect()
    }
}

/// The time histories in `parts` (verified trajectory parts, in batch order), split by case,
/// for at most [`MAX_TRACKS`] cases.
pub fn read_tracks(parts: &[PathBuf]) -> Result<Vec<Track>> {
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
pub struct BankFigure<'a> {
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
pub struct GroundTrackFigure<'a> {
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

impl Figure for GroundTrackFigure<'_> {
    fn stem(&self) -> String {
        "ground-track".into()
    }

    fn size(&self) -> (u32, u32) {
        (1500, 1200)
    }

    fn what(&self) -> String {
        format!(
            "ground track and altitude of {} guided skip entries",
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
                    "{} stored time histories that skip: entry interface to touchdown",
                    self.tracks.len()
                ),
            ],
        )?;
        let (top, bottom, legend) = two_panels(root, head);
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
            padded(lons, 0.08),
            padded(lats, 0.08),
            plot_px(top.dim_in_pixel()),
        );
        let dx = tick_decimals(lon.1 - lon.0);
        let mut c = panel(
            &top,
            "ground track",
            (lon, lat),
            ("longitude (deg E)", "latitude (deg N)"),
            &move |v| signed(wrap180(v), dx),
        )?;
        for (i, t) in self.tracks.iter().enumerate() {
            let colour = vehicle_colour(i);
            let pts: Vec<(f64, f64)> = t
                .longitude_deg
                .iter()
                .zip(&t.latitude_deg)
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .map(|(&lo, &la)| (unwrap(lo), la))
                .collect();
            c.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                .plot()?;
            if let Some(&first) = pts.first() {
                c.draw_series(std::iter::once(Circle::new(first, 6, colour.filled())))
                    .plot()?;
            }
            if let Some((la, lo)) = t.target {
                draw_cross(root, c.backend_coord(&(unwrap(lo), la)), 10, BLACK)?;
            }
        }
        let mut profiles = Vec::new();
        for t in &self.tracks {
            let d = t.downrange_km();
            profiles.push(
                d.into_iter()
                    .zip(t.altitude_km.iter().copied())
                    .filter(|(a, b)| a.is_finite() && b.is_finite())
                    .collect::<Vec<(f64, f64)>>(),
            );
        }
        let x = padded(profiles.iter().flatten().map(|p| p.0), 0.01);
        let y = padded(profiles.iter().flatten().map(|p| p.1), 0.04);
        let mut c = panel(
            &bottom,
            "altitude against the distance flown from the entry interface",
            (x, (0.0_f64.min(y.0), y.1)),
            (
                "great-circle distance from the entry interface (km)",
                "altitude (km)",
            ),
            &signed_ticks(x.1 - x.0),
        )?;
        for (i, p) in profiles.into_iter().enumerate() {
            c.draw_series(LineSeries::new(p, vehicle_colour(i).stroke_width(2)))
                .plot()?;
        }
        let mut entries: Vec<(Marker, String)> = self
            .tracks
            .iter()
            .take(6)
            .enumerate()
            .map(|(i, t)| {
                (
                    Marker::Line(vehicle_colour(i), false),
                    format!(
                        "case {} (apogee {:.0} km)",
                        t.case_id,
                        t.skip_apogee_km().unwrap_or(f64::NAN)
                    ),
                )
            })
            .collect();
        if self.tracks.len() > 6 {
            entries.push((
                Marker::Line(GREY, false),
                format!("{} more", self.tracks.len() - 6),
            ));
        }
        entries.push((Marker::Cross(BLACK), "target".into()));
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
