//! Figures of a mission run, drawn from its Parquet tables (so `reentry plot DIR` can redraw
//! them): Fig. 6 (the Earth–Moon trajectory from the lunar orbit to 100,000 km), Fig. 7 (entry
//! γ and V against the correction ΔV) and Fig. 11 (the whole return with entry and
//! touchdown). The Earth and the Moon are drawn to scale (discs of radius R_E and R_M on
//! equal-aspect axes).
//!
//! Projection: the Earth–Moon plane of the epoch — x̂ towards the Moon at the epoch, ẑ the
//! Moon's orbit normal (from the Moon's positions in the table), ŷ = ẑ × x̂.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use arrow_array::{Array, Float64Array, RecordBatch, StringArray};
use nalgebra::Vector3;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::fonts::ensure_fonts;
use super::plot::Format;
use crate::physics::constants::EARTH_RADIUS_M;
use crate::physics::gravity::MOON_RADIUS_M;
use crate::store::parquet::read_parquet;

fn pe<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing: {e:?}")
}

/// A table's columns by name.
struct Table {
    batches: Vec<RecordBatch>,
}

impl Table {
    fn read(path: &Path) -> Result<Self> {
        Ok(Self {
            batches: read_parquet(path)?,
        })
    }

    fn f64(&self, name: &str) -> Result<Vec<Option<f64>>> {
        let mut out = Vec::new();
        for b in &self.batches {
            let c = b
                .column_by_name(name)
                .ok_or_else(|| anyhow!("no column {name:?}"))?;
            let a = c
                .as_any()
                .downcast_ref::<Float64Array>()
                .ok_or_else(|| anyhow!("column {name:?} is not Float64"))?;
            out.extend((0..a.len()).map(|i| (!a.is_null(i)).then(|| a.value(i))));
        }
        Ok(out)
    }

    fn f64_dense(&self, name: &str) -> Result<Vec<f64>> {
        Ok(self
            .f64(name)?
            .into_iter()
            .map(|x| x.unwrap_or(f64::NAN))
            .collect())
    }

    fn str(&self, name: &str) -> Result<Vec<Option<String>>> {
        let mut out = Vec::new();
        for b in &self.batches {
            let c = b
                .column_by_name(name)
                .ok_or_else(|| anyhow!("no column {name:?}"))?;
            let a = c
                .as_any()
                .downcast_ref::<StringArray>()
                .ok_or_else(|| anyhow!("column {name:?} is not a string"))?;
            out.extend((0..a.len()).map(|i| (!a.is_null(i)).then(|| a.value(i).to_string())));
        }
        Ok(out)
    }
}

/// The mission's data for the figures.
struct Data {
    t: Vec<f64>,
    phase: Vec<String>,
    pos: Vec<Vector3<f64>>,
    moon: Vec<Vector3<f64>>,
    summary: Table,
    sweep: Option<Table>,
    entry: Option<Table>,
}

fn load(dir: &Path) -> Result<Data> {
    let c = Table::read(&dir.join("mission/cislunar.parquet"))?;
    let t = c.f64_dense("t_s")?;
    let phase = c
        .str("phase")?
        .into_iter()
        .map(Option::unwrap_or_default)
        .collect();
    let (x, y, z) = (
        c.f64_dense("x_m")?,
        c.f64_dense("y_m")?,
        c.f64_dense("z_m")?,
    );
    let (mx, my, mz) = (
        c.f64_dense("moon_x_m")?,
        c.f64_dense("moon_y_m")?,
        c.f64_dense("moon_z_m")?,
    );
    if t.len() < 2 {
        bail!("the cislunar table holds {} rows; nothing to draw", t.len());
    }
    let pos = (0..t.len())
        .map(|i| Vector3::new(x[i], y[i], z[i]))
        .collect();
    let moon = (0..t.len())
        .map(|i| Vector3::new(mx[i], my[i], mz[i]))
        .collect();
    let sweep_path = dir.join("sweep/cases.parquet");
    let entry_path = dir.join("trajectories/entry.parquet");
    Ok(Data {
        t,
        phase,
        pos,
        moon,
        summary: Table::read(&dir.join("mission/summary.parquet"))?,
        sweep: sweep_path
            .exists()
            .then(|| Table::read(&sweep_path))
            .transpose()?,
        entry: entry_path
            .exists()
            .then(|| Table::read(&entry_path))
            .transpose()?,
    })
}

/// The projection axes (x̂ to the Moon at the epoch, ẑ the Moon's orbit normal).
fn axes(d: &Data) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let m0 = d.moon[0];
    let m1 = d.moon[d.moon.len() - 1];
    let x = m0.normalize();
    let mut z = m0.cross(&m1);
    if z.norm() < 1e-6 * m0.norm_squared() {
        z = Vector3::z();
    }
    let z = z.normalize();
    (x, z.cross(&x), z)
}

fn disc(cx: f64, cy: f64, r: f64) -> Vec<(f64, f64)> {
    (0..=96)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 96.0;
            (cx + r * a.cos(), cy + r * a.sin())
        })
        .collect()
}

/// Ranges around points, padded and widened so that one unit spans as many pixels in x as in y
/// for a plot area of `w_px` × `h_px`.
fn equal_aspect(pts: &[(f64, f64)], pad: f64, w_px: f64, h_px: f64) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (mut hw, mut hh) = (0.5 * (x1 - x0) * (1.0 + pad), 0.5 * (y1 - y0) * (1.0 + pad));
    hw = hw.max(1e-9);
    hh = hh.max(1e-9);
    if hw / w_px > hh / h_px {
        hh = hw * h_px / w_px;
    } else {
        hw = hh * w_px / h_px;
    }
    ((cx - hw, cx + hw), (cy - hh, cy + hh))
}

fn phase_color(p: &str) -> RGBColor {
    match p {
        "lunar_orbit" => RGBColor(90, 90, 90),
        "escape_burn" => RGBColor(220, 50, 32),
        "coast" => RGBColor(0, 90, 181),
        "correction_burn" => RGBColor(230, 140, 0),
        _ => RGBColor(0, 150, 80),
    }
}

/// Draws the trajectory split by phase, with a legend entry per phase present.
fn draw_phases<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    d: &Data,
    idx: &[usize],
    proj: &dyn Fn(usize) -> (f64, f64),
) -> Result<()> {
    let mut k = 0;
    let mut seen: Vec<String> = Vec::new();
    while k < idx.len() {
        let p = d.phase[idx[k]].clone();
        let mut seg = vec![proj(idx[k])];
        let mut j = k + 1;
        while j < idx.len() && d.phase[idx[j]] == p {
            seg.push(proj(idx[j]));
            j += 1;
        }
        if j < idx.len() {
            seg.push(proj(idx[j]));
        }
        let color = phase_color(&p);
        let s = chart
            .draw_series(LineSeries::new(seg, color.stroke_width(2)))
            .map_err(pe)?;
        if !seen.contains(&p) {
            s.label(p.replace('_', " ")).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
            });
            seen.push(p);
        }
        k = j;
    }
    Ok(())
}

/// Axes of the Earth–Moon plane in thousands of km, shared by Figs. 6 and 11.
fn plane_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(pe)?;
    chart
        .configure_mesh()
        .x_desc("x, towards the Moon at the epoch (1000 km)")
        .y_desc("y (1000 km)")
        .light_line_style(WHITE)
        .draw()
        .map_err(pe)?;
    Ok(chart)
}

fn fig6<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, d: &Data) -> Result<()> {
    root.fill(&WHITE).map_err(pe)?;
    let fig6_t = d.summary.f64("fig6_time_s")?.first().copied().flatten();
    let t_end = fig6_t.unwrap_or(f64::INFINITY);
    let idx: Vec<usize> = (0..d.t.len()).filter(|&i| d.t[i] <= t_end + 1e-6).collect();
    let (ex, ey, ez) = axes(d);
    let km = 1e-3;
    let proj = |i: usize| (d.pos[i].dot(&ex) * km / 1e3, d.pos[i].dot(&ey) * km / 1e3);
    let (left, right) = root.split_horizontally(900);

    // Left: the Earth–Moon plane, thousands of km.
    let mut pts: Vec<(f64, f64)> = idx.iter().map(|&i| proj(i)).collect();
    pts.extend(disc(0.0, 0.0, (EARTH_RADIUS_M + 1e8) * 1e-6));
    let ((x0, x1), (y0, y1)) = equal_aspect(&pts, 0.08, 790.0, 690.0);
    let mut chart = plane_chart(
        &left,
        "Fig. 6: lunar orbit to 100,000 km altitude (Earth–Moon plane)",
        (x0, x1),
        (y0, y1),
    )?;
    let s = 1e-6;
    chart
        .draw_series(std::iter::once(Polygon::new(
            disc(0.0, 0.0, EARTH_RADIUS_M * s),
            RGBColor(40, 100, 200).filled(),
        )))
        .map_err(pe)?
        .label("Earth (to scale)")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, RGBColor(40, 100, 200).filled()));
    let r100 = (EARTH_RADIUS_M + 1e8) * s;
    chart
        .draw_series(LineSeries::new(
            disc(0.0, 0.0, r100),
            RGBColor(150, 150, 150).stroke_width(1),
        ))
        .map_err(pe)?
        .label("100,000 km altitude")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(150, 150, 150)));
    let moon_path: Vec<(f64, f64)> = idx
        .iter()
        .map(|&i| (d.moon[i].dot(&ex) * s, d.moon[i].dot(&ey) * s))
        .collect();
    chart
        .draw_series(LineSeries::new(
            moon_path.clone(),
            RGBColor(160, 160, 160).stroke_width(1),
        ))
        .map_err(pe)?
        .label("Moon's path")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(160, 160, 160)));
    for &(mx, my) in [moon_path[0], moon_path[moon_path.len() - 1]].iter() {
        chart
            .draw_series(std::iter::once(Polygon::new(
                disc(mx, my, MOON_RADIUS_M * s),
                RGBColor(110, 110, 110).filled(),
            )))
            .map_err(pe)?;
    }
    draw_phases(&mut chart, d, &idx, &proj)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(pe)?;

    // Right: around the Moon, seen from the Earth (y–z plane, Moon-centred), 1000 km.
    let near: Vec<usize> = idx
        .iter()
        .copied()
        .filter(|&i| (d.pos[i] - d.moon[i]).norm() < 12e6)
        .collect();
    let projm = |i: usize| {
        let r = d.pos[i] - d.moon[i];
        (r.dot(&ey) * s, r.dot(&ez) * s)
    };
    let mut pm: Vec<(f64, f64)> = near.iter().map(|&i| projm(i)).collect();
    pm.push((0.0, 0.0));
    let ((a0, a1), (b0, b1)) = equal_aspect(&pm, 0.15, 590.0, 690.0);
    let mut chart = ChartBuilder::on(&right)
        .caption("around the Moon, seen from the Earth", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(a0..a1, b0..b1)
        .map_err(pe)?;
    chart
        .configure_mesh()
        .x_desc("along the Moon's orbit (1000 km)")
        .y_desc("normal to the Moon's orbit (1000 km)")
        .light_line_style(WHITE)
        .draw()
        .map_err(pe)?;
    chart
        .draw_series(std::iter::once(Polygon::new(
            disc(0.0, 0.0, MOON_RADIUS_M * s),
            RGBColor(110, 110, 110).filled(),
        )))
        .map_err(pe)?;
    draw_phases(&mut chart, d, &near, &projm)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(pe)?;
    root.present().map_err(pe)?;
    Ok(())
}

fn fig7<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, d: &Data) -> Result<()> {
    root.fill(&WHITE).map_err(pe)?;
    let sw = d.sweep.as_ref().ok_or_else(|| anyhow!("no sweep table"))?;
    let dv = sw.f64_dense("correction_dv_m_s")?;
    let gamma = sw.f64("entry_gamma_deg")?;
    let vel = sw.f64("entry_velocity_m_s")?;
    let target_g = sw.f64("target_gamma_deg")?.first().copied().flatten();
    let target_dv = sw.f64("target_dv_m_s")?.first().copied().flatten();
    let status = sw.str("status")?;
    let misses: Vec<f64> = dv
        .iter()
        .zip(status.iter())
        .filter(|(_, s)| s.as_deref() == Some("missed_earth"))
        .map(|(&x, _)| x)
        .collect();
    let (top, bottom) = root.split_vertically(450);
    let xr = (
        dv.iter().cloned().fold(f64::INFINITY, f64::min),
        dv.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    );
    let pad = 0.03 * (xr.1 - xr.0).max(1e-9);
    for (area, vals, label, color, is_gamma) in [
        (
            &top,
            &gamma,
            "entry flight-path angle γ (deg)",
            RGBColor(0, 90, 181),
            true,
        ),
        (
            &bottom,
            &vel,
            "entry velocity V (m/s, Earth-relative)",
            RGBColor(220, 50, 32),
            false,
        ),
    ] {
        let pts: Vec<(f64, f64)> = dv
            .iter()
            .zip(vals.iter())
            .filter_map(|(&x, y)| y.map(|y| (x, y)))
            .collect();
        if pts.is_empty() {
            bail!("no sweep case reached the entry interface");
        }
        let mut y0 = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let mut y1 = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        if is_gamma {
            if let Some(g) = target_g {
                y0 = y0.min(g);
                y1 = y1.max(g);
            }
        }
        let yp = 0.08 * (y1 - y0).max(1e-6);
        let mut chart = ChartBuilder::on(area)
            .caption(
                if is_gamma {
                    "Fig. 7: entry interface (120 km) against the correction ΔV"
                } else {
                    ""
                },
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((xr.0 - pad)..(xr.1 + pad), (y0 - yp)..(y1 + yp))
            .map_err(pe)?;
        chart
            .configure_mesh()
            .x_desc("correction ΔV (m/s)")
            .y_desc(label)
            .draw()
            .map_err(pe)?;
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
            .map_err(pe)?;
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
            .map_err(pe)?
            .label("sweep cases reaching 120 km")
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
        if is_gamma && !misses.is_empty() {
            let ym = y1 + 0.5 * yp;
            chart
                .draw_series(misses.iter().map(|&x| {
                    TriangleMarker::new((x, ym), 5, RGBColor(120, 120, 120).stroke_width(1))
                }))
                .map_err(pe)?
                .label("misses the Earth (no entry)")
                .legend(|(x, y)| TriangleMarker::new((x + 10, y), 5, RGBColor(120, 120, 120)));
        }
        if is_gamma {
            if let Some(g) = target_g {
                chart
                    .draw_series(LineSeries::new(
                        vec![(xr.0 - pad, g), (xr.1 + pad, g)],
                        RGBColor(120, 120, 120).stroke_width(1),
                    ))
                    .map_err(pe)?
                    .label(format!("target γ = {g:.2}°"))
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(120, 120, 120))
                    });
                if let Some(x) = target_dv {
                    chart
                        .draw_series(std::iter::once(Cross::new(
                            (x, g),
                            8,
                            BLACK.stroke_width(2),
                        )))
                        .map_err(pe)?
                        .label(format!("root: ΔV = {x:.2} m/s"))
                        .legend(|(x, y)| Cross::new((x + 10, y), 6, BLACK.stroke_width(2)));
                }
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(pe)?;
    }
    root.present().map_err(pe)?;
    Ok(())
}

fn fig11<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, d: &Data) -> Result<()> {
    root.fill(&WHITE).map_err(pe)?;
    let (left, right) = root.split_horizontally(800);
    let (ex, ey, _) = axes(d);
    let s = 1e-6;
    let all: Vec<usize> = (0..d.t.len()).collect();
    let proj = |i: usize| (d.pos[i].dot(&ex) * s, d.pos[i].dot(&ey) * s);
    let mut pts: Vec<(f64, f64)> = all.iter().map(|&i| proj(i)).collect();
    pts.push((0.0, 0.0));
    let ((x0, x1), (y0, y1)) = equal_aspect(&pts, 0.1, 700.0, 690.0);
    let mut chart = plane_chart(
        &left,
        "Fig. 11: the whole return (Earth–Moon plane)",
        (x0, x1),
        (y0, y1),
    )?;
    chart
        .draw_series(std::iter::once(Polygon::new(
            disc(0.0, 0.0, EARTH_RADIUS_M * s),
            RGBColor(40, 100, 200).filled(),
        )))
        .map_err(pe)?;
    let m0 = (d.moon[0].dot(&ex) * s, d.moon[0].dot(&ey) * s);
    chart
        .draw_series(std::iter::once(Polygon::new(
            disc(m0.0, m0.1, MOON_RADIUS_M * s),
            RGBColor(110, 110, 110).filled(),
        )))
        .map_err(pe)?;
    draw_phases(&mut chart, d, &all, &proj)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(pe)?;

    // Right: the entry, altitude against the ground track, with touchdown.
    let (rt, rb) = right.split_vertically(400);
    if let Some(e) = &d.entry {
        let lat = e.f64_dense("latitude_deg")?;
        let lon = e.f64_dense("longitude_deg")?;
        let alt = e.f64_dense("altitude_m")?;
        let time = e.f64_dense("time_s")?;
        if !lat.is_empty() {
            let track: Vec<(f64, f64)> = lon.iter().cloned().zip(lat.iter().cloned()).collect();
            let ((a0, a1), (b0, b1)) = equal_aspect(&track, 0.25, 700.0, 300.0);
            let mut c = ChartBuilder::on(&rt)
                .caption(
                    "entry ground track: 120 km to touchdown",
                    ("sans-serif", 18),
                )
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(a0..a1, b0..b1)
                .map_err(pe)?;
            c.configure_mesh()
                .x_desc("longitude (deg E)")
                .y_desc("latitude (deg N)")
                .draw()
                .map_err(pe)?;
            c.draw_series(LineSeries::new(
                track.clone(),
                RGBColor(0, 150, 80).stroke_width(2),
            ))
            .map_err(pe)?;
            let first = track[0];
            let last = track[track.len() - 1];
            c.draw_series(std::iter::once(Circle::new(
                first,
                6,
                RGBColor(220, 50, 32).filled(),
            )))
            .map_err(pe)?
            .label(format!("entry interface {:.2}°, {:.2}°", first.1, first.0))
            .legend(|(x, y)| Circle::new((x + 10, y), 5, RGBColor(220, 50, 32).filled()));
            c.draw_series(std::iter::once(Cross::new(last, 8, BLACK.stroke_width(2))))
                .map_err(pe)?
                .label(format!("touchdown {:.2}°, {:.2}°", last.1, last.0))
                .legend(|(x, y)| Cross::new((x + 10, y), 6, BLACK.stroke_width(2)));
            c.configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(pe)?;

            let prof: Vec<(f64, f64)> = time
                .iter()
                .cloned()
                .zip(alt.iter().map(|h| h / 1e3))
                .collect();
            let tmax = time.iter().cloned().fold(0.0, f64::max);
            let mut c = ChartBuilder::on(&rb)
                .caption("altitude during entry and descent", ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..tmax * 1.02, 0.0..125.0)
                .map_err(pe)?;
            c.configure_mesh()
                .x_desc("time after the entry interface (s)")
                .y_desc("altitude (km)")
                .draw()
                .map_err(pe)?;
            c.draw_series(LineSeries::new(prof, RGBColor(0, 150, 80).stroke_width(2)))
                .map_err(pe)?;
        }
    }
    root.present().map_err(pe)?;
    Ok(())
}

/// Draws Figs. 6, 7 and 11 of the mission in `dir` (a `reentry mission` output directory) into
/// `out` as `lunar-fig6.png` (or `.svg`), …; Fig. 7 only when the run has a sweep. Returns the
/// files written.
pub fn draw_mission_figures(dir: &Path, out: &Path, format: Format) -> Result<Vec<PathBuf>> {
    ensure_fonts();
    let d =
        load(dir).with_context(|| format!("reading the mission tables in {}", dir.display()))?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut written = Vec::new();
    let figs: [(&str, (u32, u32), bool); 3] = [
        ("lunar-fig6", (1500, 760), true),
        ("lunar-fig7", (1000, 900), d.sweep.is_some()),
        ("lunar-fig11", (1600, 760), true),
    ];
    for (name, size, wanted) in figs {
        if !wanted {
            continue;
        }
        let path = out.join(format!("{name}.{}", format.extension()));
        let draw = |name: &str, d: &Data| -> Result<()> {
            match format {
                Format::Png => {
                    let root = BitMapBackend::new(&path, size).into_drawing_area();
                    match name {
                        "lunar-fig6" => fig6(root, d),
                        "lunar-fig7" => fig7(root, d),
                        _ => fig11(root, d),
                    }
                }
                Format::Svg => {
                    let root = SVGBackend::new(&path, size).into_drawing_area();
                    match name {
                        "lunar-fig6" => fig6(root, d),
                        "lunar-fig7" => fig7(root, d),
                        _ => fig11(root, d),
                    }
                }
            }
        };
        draw(name, &d).with_context(|| format!("drawing {}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}
