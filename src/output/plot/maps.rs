//! The paper's Figs. 8–10: every case of a vehicle at its (α, γ), coloured by TPS mass
//! fraction when survivable, black over the g limit, hollow grey when it skips out; the
//! best survivable case ringed, and described in a box above the plotting area (where it
//! covers no case: a grid fills the whole area, so no place inside is free). One figure per
//! vehicle, and all vehicles side by side on a common colour scale.
//!
//! Titles call a map "Fig. N, reproduced" (or "varied", naming the variations) only when the
//! campaign is the paper's α–γ study ([`crate::output::study::paper_study`], the rule of
//! `reentry report`), and only then is the paper's flown entry marked.

use std::ops::Range;

use crate::output::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::style::*;
use super::{CampaignData, Class, Figure, PlotResult, VehicleData};
use crate::output::report::paper;

const BAR_W: u32 = 190;
const LEGEND_H: u32 = 70;
const X_LABEL_H: u32 = 70;
const Y_LABEL_W: u32 = 100;
const MARGIN: u32 = 18;

/// The colour scale over the survivable cases of `vehicles`.
fn tps_scale<'a>(vehicles: impl IntoIterator<Item = &'a VehicleData>) -> ColourScale {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in vehicles
        .into_iter()
        .flat_map(|v| &v.points)
        .filter(|p| p.class == Class::Survivable)
    {
        lo = lo.min(f64::from(p.tps));
        hi = hi.max(f64::from(p.tps));
    }
    if lo > hi {
        ColourScale::covering(0.0, 1.0)
    } else {
        ColourScale::covering(lo, hi)
    }
}

fn marker_radius(data: &CampaignData, n_points: usize, plot_px: (u32, u32)) -> f64 {
    let (w, h) = (f64::from(plot_px.0), f64::from(plot_px.1));
    if data.grid && data.alpha_levels.len() > 1 && data.gamma_levels.len() > 1 {
        let sx = w / data.alpha_levels.len() as f64;
        let sy = h / data.gamma_levels.len() as f64;
        (0.42 * sx.min(sy)).clamp(1.5, 9.0)
    } else {
        (0.35 * (w * h / n_points.max(1) as f64).sqrt()).clamp(1.2, 6.0)
    }
}

/// The best case's callout: one line.
fn best_line(v: &VehicleData, compact: bool) -> String {
    match &v.best {
        Some(b) if compact => format!(
            "best (ringed): TPS {:.2} % at α {}°, γ {}°",
            b.tps_fraction_pct,
            signed(b.alpha_deg, 2),
            signed(b.gamma_deg, 2)
        ),
        Some(b) => format!(
            "best survivable (ringed): TPS {:.2} % at α = {}°, γ = {}°; g_max_entry {:.3} g, case {}",
            b.tps_fraction_pct,
            signed(b.alpha_deg, 2),
            signed(b.gamma_deg, 2),
            b.g_max_entry,
            b.case_id
        ),
        None => "no survivable case".into(),
    }
}

/// Where a panel drew its plotting area and its callout, in pixels of the panel's area
/// (x0, y0, x1, y1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PanelRects {
    pub plot: (i32, i32, i32, i32),
    pub callout: (i32, i32, i32, i32),
}

fn shows_paper_flown(data: &CampaignData, v: &VehicleData, x: &Range<f64>, y: &Range<f64>) -> bool {
    data.is_paper_map()
        && v.name == paper::FLOWN_VEHICLE
        && x.contains(&paper::FLOWN_ALPHA_DEG)
        && y.contains(&paper::FLOWN_GAMMA_DEG)
}

/// Draws one vehicle's map into `area`; returns where its plotting area and its callout are
/// (the plotting area's top and bottom line up a colour bar).
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &CampaignData,
    v: &VehicleData,
    scale: ColourScale,
    caption: Option<&str>,
    compact: bool,
) -> Result<PanelRects> {
    let (xr, yr) = data.axis_ranges();
    let line = best_line(v, compact);
    let style = if compact {
        font(NOTE_PX)
    } else {
        font(LEGEND_PX)
    };
    let (bw, bh) = text_box_size(area, std::slice::from_ref(&line), &style)?;
    // From the top: the caption, the callout, the plotting area.
    let caption_h = if let Some(c) = caption {
        area.draw(&Text::new(
            c.to_string(),
            (area.dim_in_pixel().0 as i32 / 2, 4),
            bold(AXIS_DESC_PX).pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .plot()?;
        AXIS_DESC_PX as i32 + 8
    } else {
        0
    };
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .margin_top(MARGIN as i32 + caption_h + bh + 8)
        .margin_right(MARGIN + 10)
        .x_label_area_size(X_LABEL_H)
        .y_label_area_size(Y_LABEL_W)
        .build_cartesian_2d(xr.clone(), yr.clone())
        .plot()?;
    chart
        .configure_mesh()
        .x_desc("angle of attack α (deg)")
        .y_desc("entry flight-path angle γ (deg)")
        .axis_desc_style(font(AXIS_DESC_PX))
        .label_style(font(TICK_PX))
        .x_labels(if compact { 6 } else { 11 })
        .y_labels(9)
        .x_label_formatter(&|v| signed(*v, 1))
        .y_label_formatter(&|v| signed(*v, 2))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(LIGHT_GREY)
        .draw()
        .plot()?;

    let plot_px = chart.plotting_area().dim_in_pixel();
    let r = marker_radius(data, v.points.len(), plot_px);
    let ri = r.round().max(1.0) as i32;
    let stroke = if r > 4.0 { 2 } else { 1 };
    let by = |class: Class| v.points.iter().filter(move |p| p.class == class);
    chart
        .draw_series(
            by(Class::SkipOut)
                .map(|p| Circle::new((p.alpha, p.gamma), ri, GREY.stroke_width(stroke))),
        )
        .plot()?;
    chart
        .draw_series(
            by(Class::OverLimit).map(|p| Circle::new((p.alpha, p.gamma), ri, BLACK.filled())),
        )
        .plot()?;
    chart
        .draw_series(by(Class::Survivable).map(|p| {
            Circle::new(
                (p.alpha, p.gamma),
                ri,
                scale.colour(f64::from(p.tps)).filled(),
            )
        }))
        .plot()?;
    for p in by(Class::Other) {
        let c = chart.backend_coord(&(p.alpha, p.gamma));
        draw_cross(area, rel(area, c), ri.max(3), OTHER)?;
    }

    let (px, py) = chart.plotting_area().get_pixel_range();
    let (ox, oy) = area.get_base_pixel();
    let (px, py) = (
        (px.start - ox)..(px.end - ox),
        (py.start - oy)..(py.end - oy),
    );
    if let Some(b) = &v.best {
        let c = rel(area, chart.backend_coord(&(b.alpha_deg, b.gamma_deg)));
        let ring = (r + 6.0).round() as i32;
        area.draw(&Circle::new(c, ring + 2, WHITE.stroke_width(2)))
            .plot()?;
        area.draw(&Circle::new(c, ring, BEST.stroke_width(3)))
            .plot()?;
    }
    if shows_paper_flown(data, v, &xr, &yr) {
        let c = rel(
            area,
            chart.backend_coord(&(paper::FLOWN_ALPHA_DEG, paper::FLOWN_GAMMA_DEG)),
        );
        draw_cross(area, c, 11, WHITE)?;
        draw_cross(area, c, 9, PAPER)?;
    }
    // The callout above the plotting area, at its right end.
    let x0 = (px.end - bw).max(0);
    let y0 = py.start - bh - 6;
    let border = if v.best.is_some() { BEST } else { BLACK };
    draw_text_box(area, (x0, y0), std::slice::from_ref(&line), &style, border)?;
    Ok(PanelRects {
        plot: (px.start, py.start, px.end, py.end),
        callout: (x0, y0, x0 + bw, y0 + bh),
    })
}

/// `c` (absolute backend pixels) relative to `area`.
fn rel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: (i32, i32)) -> (i32, i32) {
    let (ox, oy) = area.get_base_pixel();
    (c.0 - ox, c.1 - oy)
}

fn legend_entries(
    data: &CampaignData,
    vehicles: &[&VehicleData],
    scale: ColourScale,
) -> Vec<(Marker, String)> {
    let (xr, yr) = data.axis_ranges();
    let mut e = vec![
        (
            Marker::Gradient(scale),
            "survivable: colour = TPS mass fraction".to_string(),
        ),
        (
            Marker::Filled(BLACK),
            format!("over the limit: g_max_entry ≥ {} g", data.g_limit),
        ),
        (
            Marker::Hollow(GREY),
            "skip-out (leaves the atmosphere)".to_string(),
        ),
    ];
    if vehicles.iter().any(|v| v.count(Class::Other) > 0) {
        e.push((Marker::Cross(OTHER), "time limit or failed".into()));
    }
    e.push((
        Marker::Ring(BEST),
        "best survivable case (described above the map)".into(),
    ));
    if vehicles
        .iter()
        .any(|v| shows_paper_flown(data, v, &xr, &yr))
    {
        e.push((
            Marker::Cross(PAPER),
            format!(
                "paper's flown entry (α {}°, γ {}°)",
                signed(paper::FLOWN_ALPHA_DEG, 2),
                signed(paper::FLOWN_GAMMA_DEG, 2)
            ),
        ));
    }
    e
}

fn counts_line(v: &VehicleData, g_limit: f64) -> String {
    format!(
        "{} cases: {} survivable, {} over {} g, {} skip-out{}",
        v.points.len(),
        v.count(Class::Survivable),
        v.count(Class::OverLimit),
        g_limit,
        v.count(Class::SkipOut),
        match v.count(Class::Other) {
            0 => String::new(),
            n => format!(", {n} time limit or failed"),
        }
    )
}

/// Figs. 8–10 for one vehicle.
pub(crate) struct VehicleMap<'a> {
    data: &'a CampaignData,
    index: usize,
}

impl<'a> VehicleMap<'a> {
    pub fn new(data: &'a CampaignData, index: usize) -> Self {
        Self { data, index }
    }

    /// "Fig. 10, reproduced" (or varied) for the paper's study and vehicles, else None.
    fn figure(&self) -> Option<String> {
        let v = &self.data.vehicles[self.index];
        paper_figure(&v.name).and_then(|n| self.data.study.figure_prefix(&format!("Fig. {n}")))
    }

    /// Draws the map and says where its plotting area and callout are (for tests).
    pub(crate) fn draw_rects<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<PanelRects> {
        root.fill(&WHITE).plot()?;
        let v = &self.data.vehicles[self.index];
        let name = display_name(&v.name);
        let title = match self.figure() {
            Some(fig) => format!("{fig}: {name}, TPS mass fraction over α and γ"),
            None => format!("{name}: TPS mass fraction over α and γ"),
        };
        let head = draw_title(
            root,
            &title,
            &[self.data.describe(), counts_line(v, self.data.g_limit)],
        )?;
        let (w, h) = root.dim_in_pixel();
        let (_, body) = root.split_vertically(head);
        let scale = tps_scale([v]);
        let entries = legend_entries(self.data, &[v], scale);
        let legend_h = legend_height(w, &entries).max(LEGEND_H);
        let (main, legend) = body.split_vertically(h - head as u32 - legend_h);
        let (plot, bar) = main.split_horizontally(w - BAR_W);
        let rects = draw_panel(&plot, self.data, v, scale, None, false)?;
        draw_colour_bar(
            &bar,
            scale,
            "TPS mass fraction (%)",
            rects.plot.1.max(0) as u32,
            rects.plot.3.max(0) as u32,
        )?;
        draw_legend_strip(&legend, &entries)?;
        // In the root's pixels.
        let (ox, oy) = plot.get_base_pixel();
        let shift = |(a, b, c, d): (i32, i32, i32, i32)| (a + ox, b + oy, c + ox, d + oy);
        Ok(PanelRects {
            plot: shift(rects.plot),
            callout: shift(rects.callout),
        })
    }
}

impl Figure for VehicleMap<'_> {
    fn stem(&self) -> String {
        format!("tps-map-{}", self.data.vehicles[self.index].name)
    }

    fn size(&self) -> (u32, u32) {
        (1200, 900)
    }

    fn what(&self) -> String {
        let v = &self.data.vehicles[self.index];
        match self.figure() {
            Some(fig) => format!("{fig}: TPS map of {}", display_name(&v.name)),
            None => format!("TPS map of {}", v.name),
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        self.draw_rects(root).map(|_| ())
    }
}

/// All vehicles side by side, one colour scale.
pub(crate) struct CombinedMap<'a> {
    data: &'a CampaignData,
}

impl<'a> CombinedMap<'a> {
    pub fn new(data: &'a CampaignData) -> Self {
        Self { data }
    }
}

impl Figure for CombinedMap<'_> {
    fn stem(&self) -> String {
        "tps-map-combined".into()
    }

    fn size(&self) -> (u32, u32) {
        let n = self.data.vehicles.len().max(1) as u32;
        (BAR_W + 640 * n, 860)
    }

    fn what(&self) -> String {
        "TPS maps of every vehicle on one colour scale".into()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).plot()?;
        let names: Vec<String> = self
            .data
            .vehicles
            .iter()
            .map(|v| display_name(&v.name))
            .collect();
        let figs: Vec<u32> = self
            .data
            .vehicles
            .iter()
            .filter_map(|v| paper_figure(&v.name))
            .collect();
        let title = match self.data.study.figure_prefix("Figs. 8–10") {
            Some(fig) if figs == [8, 9, 10] => {
                format!("{fig}: TPS mass fraction of the three vehicles on one colour scale")
            }
            _ => format!("TPS mass fraction over α and γ: {}", names.join(", ")),
        };
        let head = draw_title(
            root,
            &title,
            &[format!(
                "{}; survivable = landed with g_max_entry < {} g",
                self.data.describe(),
                self.data.g_limit
            )],
        )?;
        let (w, h) = root.dim_in_pixel();
        let (_, body) = root.split_vertically(head);
        let scale = tps_scale(&self.data.vehicles);
        let refs: Vec<&VehicleData> = self.data.vehicles.iter().collect();
        let entries = legend_entries(self.data, &refs, scale);
        let legend_h = legend_height(w, &entries).max(LEGEND_H);
        let (main, legend) = body.split_vertically(h - head as u32 - legend_h);
        let (plots, bar) = main.split_horizontally(w - BAR_W);
        let n = self.data.vehicles.len().max(1);
        let panels = plots.split_evenly((1, n));
        let mut span = (0, 0);
        for (i, (panel, v)) in panels.iter().zip(&self.data.vehicles).enumerate() {
            let caption = match paper_figure(&v.name) {
                Some(f) if self.data.is_paper_map() => {
                    format!("Fig. {f}: {}", display_name(&v.name))
                }
                _ => display_name(&v.name),
            };
            let s = draw_panel(panel, self.data, v, scale, Some(&caption), true)?;
            if i == 0 {
                span = (s.plot.1.max(0) as u32, s.plot.3.max(0) as u32);
            }
        }
        draw_colour_bar(&bar, scale, "TPS mass fraction (%)", span.0, span.1)?;
        draw_legend_strip(&legend, &entries)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::plot::{Group, Pt};
    use crate::output::study::PaperStudy;

    /// A 40 × 40 grid filling the plotting area: steep cases over the limit, shallow ones
    /// skipping out, a band of survivable ones between (the paper's maps' layout).
    fn grid() -> CampaignData {
        let levels = |lo: f64, hi: f64| -> Vec<f64> {
            (0..40)
                .map(|i| lo + (hi - lo) * f64::from(i) / 39.0)
                .collect()
        };
        let (alpha, gamma) = (levels(-10.0, 0.0), levels(-7.5, -5.5));
        let mut points = Vec::new();
        for &a in &alpha {
            for &g in &gamma {
                let over = g < -6.6 + 0.03 * a;
                let skip = g > -6.0 + 0.03 * a;
                let class = if over {
                    Class::OverLimit
                } else if skip {
                    Class::SkipOut
                } else {
                    Class::Survivable
                };
                points.push(Pt {
                    alpha: a,
                    gamma: g,
                    tps: (12.0 - 0.1 * a) as f32,
                    g: if over { 10.0 } else { 8.0 },
                    heat: 1.0,
                    class,
                    landed: !skip,
                    lat: f32::NAN,
                    lon: f32::NAN,
                    group: 0,
                });
            }
        }
        let best = crate::store::cases::CaseRecord {
            case_id: 7,
            vehicle: 0,
            alpha_deg: 0.0,
            gamma_deg: -6.59,
            entry_gamma_deg: -6.59,
            status: crate::kernel::Status::Landed,
            survivable: true,
            g_max_entry: 8.9,
            peak_heat_rate_w_cm2: 100.0,
            heat_load_j_cm2: 1e4,
            tps_fraction_pct: 12.0,
            splash_latitude_deg: None,
            splash_longitude_deg: None,
            guided: None,
        };
        CampaignData {
            name: "grid".into(),
            g_limit: 9.0,
            grid: true,
            dispersed: false,
            alpha_levels: alpha,
            gamma_levels: gamma,
            entry_velocity_m_s: Some(11_000.0),
            rows: 1600,
            vehicles: vec![VehicleData {
                name: "truncated-sphere".into(),
                points,
                best: Some(best),
            }],
            groups: vec![Group {
                vehicle: "truncated-sphere".into(),
                law: Default::default(),
                target: None,
                label: "truncated sphere".into(),
            }],
            misses: Vec::new(),
            design_varies: Vec::new(),
            study: PaperStudy::Map { variations: vec![] },
            tracks: Vec::new(),
            law_groups: Vec::new(),
            missing: None,
        }
    }

    #[test]
    fn the_best_case_callout_covers_no_case() {
        crate::output::fonts::ensure_fonts();
        let data = grid();
        let map = VehicleMap::new(&data, 0);
        let (w, h) = map.size();
        let mut buf = vec![0u8; (w * h * 3) as usize];
        let rects = {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            map.draw_rects(&root).unwrap()
        };
        let (p, c) = (rects.plot, rects.callout);
        // Inside the image, and beside the plotting area, not over it.
        assert!(
            c.0 >= 0 && c.1 >= 0 && c.2 <= w as i32 && c.3 <= h as i32,
            "{rects:?}"
        );
        let overlap = c.0 < p.2 && p.0 < c.2 && c.1 < p.3 && p.1 < c.3;
        assert!(!overlap, "{rects:?}");
        // And the plotting area is full of cases up to its edges, so no place inside it
        // would have been free: its top row of pixels, in the skip-out band, has grey.
        let px = |x: i32, y: i32| {
            let i = 3 * (y as usize * w as usize + x as usize);
            (buf[i], buf[i + 1], buf[i + 2])
        };
        let y = p.1 + 6;
        assert!((p.0..p.2).any(|x| px(x, y) == (GREY.0, GREY.1, GREY.2)));
        // The box's text is black on white inside the box's frame.
        assert!((c.0..c.2).any(|x| px(x, (c.1 + c.3) / 2) == (0, 0, 0)));
    }
}
