//! The guided footprint: every guided case's splashdown relative to its target, in the
//! target's approach frame (km across and along the entry-to-target track), on equal axes,
//! with 1, 2 and 5 km circles.

use super::style::*;
use super::{CampaignData, Figure, PlotResult};
use crate::output::error::Result;
use crate::output::guidance_report::nearest_rank;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Radii of the rings drawn about the target, km.
const RINGS_KM: [f64; 3] = [1.0, 2.0, 5.0];

pub struct FootprintFigure<'a> {
    data: &'a CampaignData,
}

impl<'a> FootprintFigure<'a> {
    pub fn new(data: &'a CampaignData) -> Self {
        Self { data }
    }
}

impl Figure for FootprintFigure<'_> {
    fn stem(&self) -> String {
        "footprint".into()
    }

    fn size(&self) -> (u32, u32) {
        (1100, 1000)
    }

    fn what(&self) -> String {
        "guided splashdowns about their targets (km), with 1, 2 and 5 km circles".into()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).plot()?;
        let d = self.data;
        let head = draw_title(
            root,
            "Guided footprint",
            &[
                d.describe(),
                "splashdown minus target: across the entry-to-target track (positive right) \
                 and along it (positive long)"
                    .into(),
            ],
        )?;
        let (_, h) = root.dim_in_pixel();
        let legend_h = 30 + 26 * d.misses.len().min(8) as u32;
        let (_, body) = root.split_vertically(head);
        let (main, legend) = body.split_vertically(h - head as u32 - legend_h);

        // At least the 5 km ring, and every point.
        let mut reach = RINGS_KM[RINGS_KM.len() - 1] * 1.1;
        for (_, _, pts) in &d.misses {
            for &(c, a) in pts {
                reach = reach.max(f64::from(c.abs().max(a.abs())) * 1.05);
            }
        }
        let (margin, margin_right, x_label_px, y_label_px) = (18, 40, 70, 90);
        let (w, hh) = main.dim_in_pixel();
        let plot_px = (
            f64::from(w.saturating_sub(margin + margin_right + y_label_px).max(1)),
            f64::from(hh.saturating_sub(2 * margin + x_label_px).max(1)),
        );
        let (x, y) = equal_scales((-reach, reach), (-reach, reach), 1.0, plot_px);
        let mut chart = ChartBuilder::on(&main)
            .margin(margin)
            .margin_right(margin_right)
            .x_label_area_size(x_label_px)
            .y_label_area_size(y_label_px)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .plot()?;
        let (dx, dy) = (tick_decimals(x.1 - x.0), tick_decimals(y.1 - y.0));
        chart
            .configure_mesh()
            .x_desc("miss across the track (km, positive right)")
            .y_desc("miss along the track (km, positive long)")
            .axis_desc_style(font(AXIS_DESC_PX))
            .label_style(font(TICK_PX))
            .x_labels(11)
            .y_labels(11)
            .x_label_formatter(&|v| signed(*v, dx))
            .y_label_formatter(&|v| signed(*v, dy))
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(LIGHT_GREY)
            .draw()
            .plot()?;
        for (k, r) in RINGS_KM.iter().enumerate() {
            let ring: Vec<(f64, f64)> = (0..=180)
                .map(|i| {
                    let t = i as f64 * std::f64::consts::TAU / 180.0;
                    (r * t.cos(), r * t.sin())
                })
                .collect();
            let style = GREY.stroke_width(2);
            if k == 0 {
                chart.draw_series(LineSeries::new(ring, style)).plot()?;
            } else {
                chart
                    .draw_series(DashedLineSeries::new(ring, 10, 6, style))
                    .plot()?;
            }
        }
        let mut entries = Vec::new();
        for (i, (v, label, pts)) in d.misses.iter().enumerate() {
            let c = vehicle_colour(i);
            chart
                .draw_series(pts.iter().map(|&(x, y)| {
                    Circle::new((f64::from(x), f64::from(y)), 3, c.mix(0.5).filled())
                }))
                .plot()?;
            let within = |r: f64| {
                let n = pts
                    .iter()
                    .filter(|&&(x, y)| f64::from(x).hypot(f64::from(y)) <= r)
                    .count();
                100.0 * n as f64 / pts.len().max(1) as f64
            };
            entries.push((
                Marker::Swatch(c),
                format!(
                    "{}, {label}: {} landed; within 1/2/5 km: {:.1}/{:.1}/{:.1} %",
                    display_name(v),
                    pts.len(),
                    within(1.0),
                    within(2.0),
                    within(5.0)
                ),
            ));
        }
        chart
            .draw_series([Cross::new((0.0, 0.0), 10, BLACK.stroke_width(3))])
            .plot()?;
        entries.push((Marker::Cross(BLACK), "target".into()));
        entries.push((Marker::Line(GREY, false), "1 km".into()));
        entries.push((Marker::Line(GREY, true), "2 km, 5 km".into()));
        draw_legend_strip(&legend, &entries)?;
        Ok(())
    }
}

/// Histograms of the miss distance, one panel per vehicle and target.
pub struct MissHistogram<'a> {
    data: &'a CampaignData,
}

impl<'a> MissHistogram<'a> {
    pub fn new(data: &'a CampaignData) -> Self {
        Self { data }
    }
}

impl Figure for MissHistogram<'_> {
    fn stem(&self) -> String {
        "hist-miss".into()
    }

    fn size(&self) -> (u32, u32) {
        let n = self.data.misses.len().max(1) as u32;
        (1200, (200 + 260 * n).max(700))
    }

    fn what(&self) -> String {
        "histograms of the guided miss distance (km)".into()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).plot()?;
        let d = self.data;
        let head = draw_title(
            root,
            "Miss distance of the guided cases",
            &[
                d.describe(),
                "great-circle distance splashdown–target of the landed cases; dashed: 1, 2 and 5 km"
                    .into(),
            ],
        )?;
        let (_, body) = root.split_vertically(head);
        let panels = body.split_evenly((d.misses.len().max(1), 1));
        for (panel, (vehicle, label, pts)) in panels.iter().zip(&d.misses) {
            let mut miss: Vec<f64> = pts
                .iter()
                .map(|&(x, y)| f64::from(x).hypot(f64::from(y)))
                .collect();
            miss.sort_by(f64::total_cmp);
            let top = miss.last().copied().unwrap_or(1.0).max(1.0) * 1.05;
            let width = nice_step(top / 40.0);
            let bins = (top / width).ceil().max(1.0) as usize;
            let mut counts = vec![0u32; bins];
            for m in &miss {
                counts[((m / width) as usize).min(bins - 1)] += 1;
            }
            let peak = f64::from(counts.iter().copied().max().unwrap_or(1).max(1));
            let x_max = bins as f64 * width;
            let mut chart = ChartBuilder::on(panel)
                .margin(16)
                .margin_right(40)
                .x_label_area_size(56)
                .y_label_area_size(90)
                .caption(
                    format!(
                        "{}, {label}: {} landed, median {:.2} km, 99th percentile {:.2} km",
                        display_name(vehicle),
                        miss.len(),
                        nearest_rank(&miss, 0.5).unwrap_or(0.0),
                        nearest_rank(&miss, 0.99).unwrap_or(0.0)
                    ),
                    font(TICK_PX),
                )
                .build_cartesian_2d(0.0..x_max, 0.0..peak * 1.15)
                .plot()?;
            chart
                .configure_mesh()
                .x_desc("miss (km)")
                .y_desc("cases")
                .axis_desc_style(font(AXIS_DESC_PX))
                .label_style(font(TICK_PX))
                .x_label_formatter(&|v| signed(*v, tick_decimals(x_max)))
                .y_label_formatter(&|v| format!("{v:.0}"))
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(LIGHT_GREY)
                .draw()
                .plot()?;
            let c = vehicle_colour(0);
            chart
                .draw_series(counts.iter().enumerate().map(|(i, &n)| {
                    let x0 = i as f64 * width;
                    Rectangle::new([(x0, 0.0), (x0 + width, f64::from(n))], c.mix(0.7).filled())
                }))
                .plot()?;
            for r in RINGS_KM.iter().filter(|&&r| r < x_max) {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(*r, 0.0), (*r, peak * 1.15)],
                        8,
                        5,
                        GREY.stroke_width(2),
                    ))
                    .plot()?;
            }
        }
        Ok(())
    }
}
