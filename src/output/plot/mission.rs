//! Figures of a mission run, drawn from its verified tables in the campaign figures' style:
//! Fig. 6 (the Earth–Moon trajectory from the lunar orbit to 100,000 km), Fig. 7 (entry γ and
//! V against the correction ΔV) and Fig. 11 (the whole return with entry and touchdown). The
//! Earth and the Moon are drawn to scale, on axes with equal scales.
//!
//! Projection: the Earth–Moon plane of the epoch — x̂ towards the Moon at the epoch, ẑ the
//! Moon's orbit normal (from the Moon's positions in the table), ŷ = ẑ × x̂.

use std::path::Path;

use crate::output::error::{OutputError, Result};
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::ellipse::wrap180;
use super::style::*;
use super::{save, Figure, Format, PlotResult, Stems, Written};
use crate::mission::flight::{CisPhase, FlightStatus};
use crate::physics::constants::EARTH_RADIUS_M;
use crate::physics::gravity::MOON_RADIUS_M;
use crate::store::columns::Table;

const EARTH: RGBColor = RGBColor(40, 100, 200);
const MOON: RGBColor = RGBColor(110, 110, 110);
const GAMMA: RGBColor = RGBColor(0, 90, 181);
const VELOCITY: RGBColor = RGBColor(220, 50, 32);
const ENTRY: RGBColor = RGBColor(0, 150, 80);
/// 1000 km per axis unit.
const MM: f64 = 1e-6;

/// The sweep of the correction burn (Fig. 7).
struct Sweep {
    dv_m_s: Vec<f64>,
    gamma_deg: Vec<Option<f64>>,
    velocity_m_s: Vec<Option<f64>>,
    missed: Vec<bool>,
    target_gamma_deg: Option<f64>,
    target_dv_m_s: Option<f64>,
}

/// The entry from 120 km to touchdown (Fig. 11).
struct Entry {
    time_s: Vec<f64>,
    latitude_deg: Vec<f64>,
    longitude_deg: Vec<f64>,
    altitude_m: Vec<f64>,
}

/// A mission's data for the figures.
struct Data {
    t: Vec<f64>,
    phase: Vec<String>,
    pos: Vec<Vector3<f64>>,
    moon: Vec<Vector3<f64>>,
    fig6_time_s: Option<f64>,
    sweep: Option<Sweep>,
    entry: Option<Entry>,
}

fn dense(t: &Table, name: &str) -> Result<Vec<f64>> {
    Ok(t.f64s(name)?
        .into_iter()
        .map(|x| x.unwrap_or(f64::NAN))
        .collect())
}

fn vectors(t: &Table, prefix: &str) -> Result<Vec<Vector3<f64>>> {
    let (x, y, z) = (
        dense(t, &format!("{prefix}x_m"))?,
        dense(t, &format!("{prefix}y_m"))?,
        dense(t, &format!("{prefix}z_m"))?,
    );
    Ok((0..x.len().min(y.len()).min(z.len()))
        .map(|i| Vector3::new(x[i], y[i], z[i]))
        .collect())
}

impl Data {
    fn load(dir: &Path) -> Result<Self> {
        let c = Table::read(&dir.join("mission/cislunar.parquet"))?;
        let t = dense(&c, "t_s")?;
        if t.len() < 2 {
            return Err(OutputError::NothingToDraw(format!(
                "the cislunar table holds {} rows; nothing to draw",
                t.len()
            )));
        }
        let summary = Table::read(&dir.join("mission/summary.parquet"))?;
        let sweep_path = dir.join("sweep/cases.parquet");
        let sweep = if sweep_path.exists() {
            let s = Table::read(&sweep_path)?;
            let missed = FlightStatus::MissedEarth.as_str();
            Some(Sweep {
                dv_m_s: dense(&s, "correction_dv_m_s")?,
                gamma_deg: s.f64s("entry_gamma_deg")?,
                velocity_m_s: s.f64s("entry_velocity_m_s")?,
                missed: s.strings("status")?.iter().map(|x| x == missed).collect(),
                target_gamma_deg: s.first_f64("target_gamma_deg")?,
                target_dv_m_s: s.first_f64("target_dv_m_s")?,
            })
        } else {
            None
        };
        let entry_path = dir.join("trajectories/entry.parquet");
        let entry = if entry_path.exists() {
            let e = Table::read(&entry_path)?;
            Some(Entry {
                time_s: dense(&e, "time_s")?,
                latitude_deg: dense(&e, "latitude_deg")?,
                longitude_deg: dense(&e, "longitude_deg")?,
                altitude_m: dense(&e, "altitude_m")?,
            })
            .filter(|e| !e.time_s.is_empty())
        } else {
            None
        };
        let (pos, moon) = (vectors(&c, "")?, vectors(&c, "moon_")?);
        if pos.len() != t.len() || moon.len() != t.len() {
            return Err(OutputError::NothingToDraw(
                "the cislunar table's columns differ in length".into(),
            ));
        }
        Ok(Self {
            phase: c.strings("phase")?,
            t,
            pos,
            moon,
            fig6_time_s: summary.first_f64("fig6_time_s")?,
            sweep,
            entry,
        })
    }

    /// The projection axes (x̂ to the Moon at the epoch, ẑ the Moon's orbit normal).
    fn axes(&self) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let m0 = self.moon[0];
        let m1 = self.moon[self.moon.len() - 1];
        let x = m0.normalize();
        let mut z = m0.cross(&m1);
        if z.norm() < 1e-6 * m0.norm_squared() {
            z = Vector3::z();
        }
        let z = z.normalize();
        (x, z.cross(&x), z)
    }
}

fn phase_colour(p: &str) -> RGBColor {
    match p.parse::<CisPhase>() {
        Ok(CisPhase::LunarOrbit) => RGBColor(90, 90, 90),
        Ok(CisPhase::EscapeBurn) => RGBColor(220, 50, 32),
        Ok(CisPhase::Coast) => RGBColor(0, 90, 181),
        Ok(CisPhase::CorrectionBurn) => RGBColor(230, 140, 0),
        Ok(CisPhase::Approach) | Err(_) => ENTRY,
    }
}

fn disc(cx: f64, cy: f64, r: f64) -> Vec<(f64, f64)> {
    (0..=96)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 96.0;
            (cx + r * a.cos(), cy + r * a.sin())
        })
        .collect()
}

/// "27.32° S, 152.40° E".
fn place(lat_deg: f64, lon_deg: f64) -> String {
    let lon = wrap180(lon_deg);
    format!(
        "{:.2}° {}, {:.2}° {}",
        lat_deg.abs(),
        if lat_deg < 0.0 { 'S' } else { 'N' },
        lon.abs(),
        if lon < 0.0 { 'W' } else { 'E' }
    )
}

/// Ranges about `pts`, padded, on equal scales.
fn equal_aspect(pts: &[(f64, f64)], pad: f64, plot_px: (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let x = padded(pts.iter().map(|p| p.0), pad);
    let y = padded(pts.iter().map(|p| p.1), pad);
    equal_scales(x, y, 1.0, plot_px)
}

/// Draws the trajectory through `idx` split by phase; returns the phases drawn, in order.
fn draw_phases<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    d: &Data,
    idx: &[usize],
    proj: &dyn Fn(usize) -> (f64, f64),
) -> Result<Vec<String>> {
    let mut seen: Vec<String> = Vec::new();
    let mut k = 0;
    while k < idx.len() {
        let p = &d.phase[idx[k]];
        let mut seg = vec![proj(idx[k])];
        let mut j = k + 1;
        while j < idx.len() && d.phase[idx[j]] == *p {
            seg.push(proj(idx[j]));
            j += 1;
        }
        if j < idx.len() {
            seg.push(proj(idx[j]));
        }
        chart
            .draw_series(LineSeries::new(seg, phase_colour(p).stroke_width(3)))
            .plot()?;
        if !seen.contains(p) {
            seen.push(p.clone());
        }
        k = j;
    }
    Ok(seen)
}

fn phase_entries(phases: &[String]) -> Vec<(Marker, String)> {
    phases
        .iter()
        .map(|p| (Marker::Line(phase_colour(p), false), p.replace('_', " ")))
        .collect()
}

fn body_disc<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    (cx, cy): (f64, f64),
    r: f64,
    colour: RGBColor,
) -> Result<()> {
    chart
        .draw_series(std::iter::once(Polygon::new(
            disc(cx, cy, r),
            colour.filled(),
        )))
        .plot()?;
    Ok(())
}

/// Splits `root` below its title into a body and a legend strip of `legend_px`.
fn body_and_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    head: i32,
    legend_px: u32,
) -> (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>) {
    let (_, h) = root.dim_in_pixel();
    let (_, below) = root.split_vertically(head);
    below.split_vertically(h.saturating_sub(head as u32 + legend_px))
}

const PLANE_X: &str = "x, towards the Moon at the epoch (1000 km)";
const PLANE_Y: &str = "y, in the Moon's orbit plane (1000 km)";

/// Fig. 6: from the lunar orbit to 100,000 km altitude.
struct Fig6<'a>(&'a Data);

impl Figure for Fig6<'_> {
    fn stem(&self) -> String {
        "lunar-fig6".into()
    }

    fn size(&self) -> (u32, u32) {
        (1600, 900)
    }

    fn what(&self) -> String {
        "Fig. 6: lunar orbit to 100,000 km altitude, and around the Moon".into()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let d = self.0;
        root.fill(&WHITE).plot()?;
        let head = draw_title(
            root,
            "Fig. 6: from the lunar orbit to 100,000 km altitude",
            &["Earth–Moon plane of the epoch; the Earth and the Moon to scale".into()],
        )?;
        let (body, legend) = body_and_legend(root, head, 70);
        let (left, right) = body.split_horizontally(930);

        let t_end = d.fig6_time_s.unwrap_or(f64::INFINITY);
        let idx: Vec<usize> = (0..d.t.len()).filter(|&i| d.t[i] <= t_end + 1e-6).collect();
        let (ex, ey, ez) = d.axes();
        let proj = |i: usize| (d.pos[i].dot(&ex) * MM, d.pos[i].dot(&ey) * MM);
        let r100 = (EARTH_RADIUS_M + 1e8) * MM;
        let moon_path: Vec<(f64, f64)> = idx
            .iter()
            .map(|&i| (d.moon[i].dot(&ex) * MM, d.moon[i].dot(&ey) * MM))
            .collect();
        let mut pts: Vec<(f64, f64)> = idx.iter().map(|&i| proj(i)).collect();
        pts.extend(disc(0.0, 0.0, r100));
        pts.extend(&moon_path);
        let (x, y) = equal_aspect(&pts, 0.06, plot_px(left.dim_in_pixel()));
        let mut chart = panel(
            &left,
            "lunar orbit to 100,000 km",
            (x, y),
            (PLANE_X, PLANE_Y),
            &signed_ticks(x.1 - x.0),
        )?;
        body_disc(&mut chart, (0.0, 0.0), EARTH_RADIUS_M * MM, EARTH)?;
        chart
            .draw_series(LineSeries::new(disc(0.0, 0.0, r100), GREY.stroke_width(1)))
            .plot()?;
        chart
            .draw_series(DashedLineSeries::new(
                moon_path.clone(),
                8,
                6,
                GREY.stroke_width(2),
            ))
            .plot()?;
        for &m in [moon_path[0], moon_path[moon_path.len() - 1]].iter() {
            body_disc(&mut chart, m, MOON_RADIUS_M * MM, MOON)?;
        }
        let phases = draw_phases(&mut chart, d, &idx, &proj)?;

        // Around the Moon, seen from the Earth (y–z plane, Moon-centred).
        let near: Vec<usize> = idx
            .iter()
            .copied()
            .filter(|&i| (d.pos[i] - d.moon[i]).norm() < 12e6)
            .collect();
        let projm = |i: usize| {
            let r = d.pos[i] - d.moon[i];
            (r.dot(&ey) * MM, r.dot(&ez) * MM)
        };
        let mut pm: Vec<(f64, f64)> = near.iter().map(|&i| projm(i)).collect();
        pm.extend(disc(0.0, 0.0, MOON_RADIUS_M * MM));
        let (x, y) = equal_aspect(&pm, 0.12, plot_px(right.dim_in_pixel()));
        let mut chart = panel(
            &right,
            "around the Moon, seen from the Earth",
            (x, y),
            (
                "along the Moon's orbit (1000 km)",
                "normal to the Moon's orbit (1000 km)",
            ),
            &signed_ticks(x.1 - x.0),
        )?;
        body_disc(&mut chart, (0.0, 0.0), MOON_RADIUS_M * MM, MOON)?;
        draw_phases(&mut chart, d, &near, &projm)?;

        let mut entries = vec![
            (Marker::Filled(EARTH), "Earth".to_string()),
            (
                Marker::Filled(MOON),
                "Moon (at the start and the end)".to_string(),
            ),
            (Marker::Line(GREY, true), "Moon's path".to_string()),
            (Marker::Line(GREY, false), "100,000 km altitude".to_string()),
        ];
        entries.extend(phase_entries(&phases));
        draw_legend_strip(&legend, &entries)
    }
}

/// Fig. 7: the entry interface against the correction ΔV.
struct Fig7<'a>(&'a Sweep);

impl Figure for Fig7<'_> {
    fn stem(&self) -> String {
        "lunar-fig7".into()
    }

    fn size(&self) -> (u32, u32) {
        (1200, 1000)
    }

    fn what(&self) -> String {
        "Fig. 7: entry flight-path angle and velocity against the correction ΔV".into()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let s = self.0;
        root.fill(&WHITE).plot()?;
        let mut sub = format!(
            "{} correction burns swept; {} reach the entry interface",
            s.dv_m_s.len(),
            s.gamma_deg.iter().filter(|g| g.is_some()).count()
        );
        if let (Some(g), Some(dv)) = (s.target_gamma_deg, s.target_dv_m_s) {
            sub.push_str(&format!(
                "; γ = {}° is reached at ΔV = {} m/s",
                signed(g, 2),
                signed(dv, 2)
            ));
        }
        let head = draw_title(
            root,
            "Fig. 7: the entry interface (120 km) against the correction ΔV",
            &[sub],
        )?;
        let (body, legend) = body_and_legend(root, head, 70);
        // Cases that miss the Earth have no entry values: they are marked in a strip of
        // their own above the γ panel, outside its data axis.
        let strip_px = if s.missed.iter().any(|&m| m) { 64 } else { 0 };
        let (strip, panels) = body.split_vertically(strip_px);
        let (_, h) = panels.dim_in_pixel();
        let (top, bottom) = panels.split_vertically(h / 2);
        let x = padded(s.dv_m_s.iter().copied(), 0.03);
        let ticks = signed_ticks(x.1 - x.0);

        let gamma: Vec<(f64, f64)> = s
            .dv_m_s
            .iter()
            .zip(&s.gamma_deg)
            .filter_map(|(&x, y)| y.map(|y| (x, y)))
            .collect();
        if gamma.is_empty() {
            return Err(OutputError::NothingToDraw(
                "no sweep case reached the entry interface".into(),
            ));
        }
        let y = padded(gamma.iter().map(|p| p.1).chain(s.target_gamma_deg), 0.08);
        let mut chart = panel(
            &top,
            "entry flight-path angle",
            (x, y),
            ("correction ΔV (m/s)", "entry flight-path angle γ (deg)"),
            &ticks,
        )?;
        chart
            .draw_series(LineSeries::new(gamma.clone(), GAMMA.stroke_width(2)))
            .plot()?;
        chart
            .draw_series(gamma.iter().map(|&p| Circle::new(p, 5, GAMMA.filled())))
            .plot()?;
        if let Some(g) = s.target_gamma_deg {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(x.0, g), (x.1, g)],
                    10,
                    6,
                    GREY.stroke_width(2),
                ))
                .plot()?;
            if let Some(dv) = s.target_dv_m_s {
                let c = chart.backend_coord(&(dv, g));
                draw_cross(root, c, 9, BLACK)?;
            }
        }
        if strip_px > 0 {
            let (_, strip_y) = strip.get_base_pixel();
            let cy = strip_y + 44;
            let x0 = chart.backend_coord(&(x.0, y.0)).0;
            root.draw(&Text::new(
                "correction burns that miss the Earth (no entry values):",
                (x0, strip_y + 16),
                font(LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center)),
            ))
            .plot()?;
            for (&dv, _) in s.dv_m_s.iter().zip(&s.missed).filter(|(_, &m)| m) {
                let (px, _) = chart.backend_coord(&(dv, y.0));
                draw_marker(root, (px, cy), Marker::Triangle(GREY))?;
            }
        }

        let vel: Vec<(f64, f64)> = s
            .dv_m_s
            .iter()
            .zip(&s.velocity_m_s)
            .filter_map(|(&x, y)| y.map(|y| (x, y)))
            .collect();
        let y = padded(vel.iter().map(|p| p.1), 0.08);
        let mut chart = panel(
            &bottom,
            "entry velocity",
            (x, y),
            (
                "correction ΔV (m/s)",
                "entry velocity V (m/s, Earth-relative)",
            ),
            &ticks,
        )?;
        chart
            .draw_series(LineSeries::new(vel.clone(), VELOCITY.stroke_width(2)))
            .plot()?;
        chart
            .draw_series(vel.iter().map(|&p| Circle::new(p, 5, VELOCITY.filled())))
            .plot()?;

        let mut entries = vec![
            (Marker::Filled(GAMMA), "γ at 120 km".to_string()),
            (Marker::Filled(VELOCITY), "V at 120 km".to_string()),
        ];
        if let Some(g) = s.target_gamma_deg {
            entries.push((
                Marker::Line(GREY, true),
                format!("target γ = {}°", signed(g, 2)),
            ));
        }
        if s.target_dv_m_s.is_some() {
            entries.push((Marker::Cross(BLACK), "root of the sweep".to_string()));
        }
        if strip_px > 0 {
            entries.push((
                Marker::Triangle(GREY),
                "misses the Earth (no entry)".to_string(),
            ));
        }
        draw_legend_strip(&legend, &entries)
    }
}

/// Fig. 11: the whole return, with the entry and touchdown.
struct Fig11<'a>(&'a Data);

impl Figure for Fig11<'_> {
    fn stem(&self) -> String {
        "lunar-fig11".into()
    }

    fn size(&self) -> (u32, u32) {
        (1700, 900)
    }

    fn what(&self) -> String {
        "Fig. 11: the whole return, the entry ground track and altitude".into()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let d = self.0;
        root.fill(&WHITE).plot()?;
        let track = d.entry.as_ref().map(|e| {
            // Longitudes continuous about the entry interface's.
            let lon0 = e.longitude_deg[0];
            let pts: Vec<(f64, f64)> = e
                .longitude_deg
                .iter()
                .zip(&e.latitude_deg)
                .map(|(&lo, &la)| (lon0 + wrap180(lo - lon0), la))
                .collect();
            (e, pts)
        });
        let sub = match &track {
            Some((_, pts)) => {
                let (a, b) = (pts[0], pts[pts.len() - 1]);
                format!(
                    "entry interface {}; touchdown {}",
                    place(a.1, a.0),
                    place(b.1, b.0)
                )
            }
            None => "the entry was not flown".to_string(),
        };
        let head = draw_title(root, "Fig. 11: the whole return", &[sub])?;
        let (body, legend) = body_and_legend(root, head, 70);
        let (left, right) = body.split_horizontally(860);

        let (ex, ey, _) = d.axes();
        let all: Vec<usize> = (0..d.t.len()).collect();
        let proj = |i: usize| (d.pos[i].dot(&ex) * MM, d.pos[i].dot(&ey) * MM);
        let m0 = (d.moon[0].dot(&ex) * MM, d.moon[0].dot(&ey) * MM);
        let mut pts: Vec<(f64, f64)> = all.iter().map(|&i| proj(i)).collect();
        pts.extend(disc(0.0, 0.0, EARTH_RADIUS_M * MM));
        pts.extend(disc(m0.0, m0.1, MOON_RADIUS_M * MM));
        let (x, y) = equal_aspect(&pts, 0.06, plot_px(left.dim_in_pixel()));
        let mut chart = panel(
            &left,
            "Earth–Moon plane of the epoch",
            (x, y),
            (PLANE_X, PLANE_Y),
            &signed_ticks(x.1 - x.0),
        )?;
        body_disc(&mut chart, (0.0, 0.0), EARTH_RADIUS_M * MM, EARTH)?;
        body_disc(&mut chart, m0, MOON_RADIUS_M * MM, MOON)?;
        let phases = draw_phases(&mut chart, d, &all, &proj)?;

        let mut entries = vec![
            (Marker::Filled(EARTH), "Earth".to_string()),
            (Marker::Filled(MOON), "Moon at the epoch".to_string()),
        ];
        entries.extend(phase_entries(&phases));
        if let Some((e, track)) = &track {
            let (_, h) = right.dim_in_pixel();
            let (rt, rb) = right.split_vertically(h / 2);
            let (lon, lat) = equal_km_scales(
                padded(track.iter().map(|p| p.0), 0.15),
                padded(track.iter().map(|p| p.1), 0.15),
                plot_px(rt.dim_in_pixel()),
            );
            let dx = tick_decimals(lon.1 - lon.0);
            let mut c = panel(
                &rt,
                "entry ground track: 120 km to touchdown",
                (lon, lat),
                ("longitude (deg E)", "latitude (deg N)"),
                &move |v| signed(wrap180(v), dx),
            )?;
            c.draw_series(LineSeries::new(track.clone(), ENTRY.stroke_width(3)))
                .plot()?;
            let (first, last) = (track[0], track[track.len() - 1]);
            c.draw_series(std::iter::once(Circle::new(first, 7, VELOCITY.filled())))
                .plot()?;
            draw_cross(root, c.backend_coord(&last), 9, BLACK)?;

            let tmax = e.time_s.iter().copied().fold(0.0, f64::max);
            let x = (0.0, tmax.max(1.0) * 1.02);
            let hmax = e.altitude_m.iter().copied().fold(0.0, f64::max) / 1e3;
            let mut c = panel(
                &rb,
                "altitude during entry and descent",
                (x, (0.0, hmax.max(1.0) * 1.04)),
                ("time after the entry interface (s)", "altitude (km)"),
                &signed_ticks(x.1 - x.0),
            )?;
            let profile: Vec<(f64, f64)> = e
                .time_s
                .iter()
                .zip(&e.altitude_m)
                .map(|(&t, &h)| (t, h / 1e3))
                .collect();
            c.draw_series(LineSeries::new(profile, ENTRY.stroke_width(3)))
                .plot()?;
            entries.push((Marker::Line(ENTRY, false), "entry and descent".to_string()));
            entries.push((Marker::Filled(VELOCITY), "entry interface".to_string()));
            entries.push((Marker::Cross(BLACK), "touchdown".to_string()));
        }
        draw_legend_strip(&legend, &entries)
    }
}

/// Draws Figs. 6, 7 and 11 of the mission in `dir` (a verified `reentry mission` output
/// directory) into `out` as `lunar-fig6.png` (or `.svg`), …; Fig. 7 only when the run has a
/// sweep.
pub fn plot_mission(dir: &Path, out: &Path, format: Format) -> Result<Vec<Written>> {
    super::super::fonts::ensure_fonts();
    let d = Data::load(dir)
        .map_err(|e| e.context(format!("reading the mission tables in {}", dir.display())))?;
    std::fs::create_dir_all(out).map_err(|e| OutputError::io("creating", out, e))?;
    let mut stems = Stems::default();
    let mut written = vec![save(&Fig6(&d), out, format, &mut stems, true)?];
    if let Some(s) = &d.sweep {
        written.push(save(&Fig7(s), out, format, &mut stems, true)?);
    }
    written.push(save(&Fig11(&d), out, format, &mut stems, true)?);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn places_are_written_with_hemispheres() {
        assert_eq!(place(-27.3235, 152.4029), "27.32° S, 152.40° E");
        assert_eq!(place(28.5, 279.4), "28.50° N, 80.60° W");
    }

    #[test]
    fn equal_aspect_keeps_the_data_and_the_scale() {
        let pts = [(0.0, 0.0), (10.0, 1.0)];
        let ((x0, x1), (y0, y1)) = equal_aspect(&pts, 0.0, (400.0, 300.0));
        assert!(((x1 - x0) / 400.0 - (y1 - y0) / 300.0).abs() < 1e-12);
        assert!(x0 <= 0.0 && x1 >= 10.0 && y0 <= 0.0 && y1 >= 1.0);
    }
}
