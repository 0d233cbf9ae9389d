//! The guided footprint: every guided case's splashdown relative to its target, in the
//! target's approach frame (km across and along the entry-to-target track), on equal axes,
//! with 1, 2 and 5 km circles; and the histograms of the miss distance.
//!
//! Both are scaled to the bulk of the cases, not to the worst one ([`RobustAxis`]): the axes
//! reach Tukey's far-out fence, the upper quartile plus three interquartile ranges (at least
//! the 5 km circle in the footprint), and the cases beyond are drawn clipped at the edge, with
//! their count and the largest miss said in the figure. Unlike a high percentile, the fence
//! does not become the largest value when the group is small.

use super::style::*;
use super::{CampaignData, Figure, PlotResult};
use crate::output::error::Result;
use crate::output::guidance_report::nearest_rank;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Radii of the rings drawn about the target, km.
const RINGS_KM: [f64; 3] = [1.0, 2.0, 5.0];
/// Interquartile ranges above the upper quartile the axes reach.
pub const FENCE_IQR: f64 = 3.0;

/// An axis from 0 (or −max) to `max` over non-negative values, and what lies beyond it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobustAxis {
    pub max: f64,
    /// Values above `max` (drawn clipped at the edge).
    pub beyond: usize,
    /// The largest value.
    pub largest: f64,
}

impl RobustAxis {
    /// The upper quartile of `values` plus [`FENCE_IQR`] interquartile ranges (nearest-rank
    /// quartiles), no further than 5 % past the largest value, and at least `floor`.
    pub fn of(values: &[f64], floor: f64) -> Self {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        let largest = v.last().copied().unwrap_or(0.0);
        let q1 = nearest_rank(&v, 0.25).unwrap_or(0.0);
        let q3 = nearest_rank(&v, 0.75).unwrap_or(0.0);
        let max = (q3 + FENCE_IQR * (q3 - q1)).min(1.05 * largest).max(floor);
        let max = if max > 0.0 { max } else { 1.0 };
        Self {
            max,
            beyond: v.iter().filter(|&&x| x > max).count(),
            largest,
        }
    }

    /// "N cases beyond the axes (largest miss X km)", when there are any.
    pub fn note(&self, what: &str) -> Option<String> {
        (self.beyond > 0).then(|| {
            format!(
                "{} case{} beyond the {what}, clipped at its edge (largest miss {:.2} km)",
                self.beyond,
                if self.beyond == 1 { "" } else { "s" },
                self.largest
            )
        })
    }
}

/// The footprint's half-width (before the plot's aspect widens one axis): over every group's
/// misses in the larger of |across| and |along|, at least 1.1 times the 5 km ring.
pub fn footprint_axis(data: &CampaignData) -> RobustAxis {
    let values: Vec<f64> = data
        .misses
        .iter()
        .flat_map(|m| &m.points)
        .map(|&(c, a)| f64::from(c.abs().max(a.abs())))
        .collect();
    RobustAxis::of(&values, RINGS_KM[RINGS_KM.len() - 1] * 1.1)
}

/// Each miss group's histogram axis over its miss distances, extended to a whole number of
/// bins of a round width (about 40 bins), and that width.
pub fn miss_axes(data: &CampaignData) -> Vec<(RobustAxis, f64)> {
    data.misses
        .iter()
        .map(|m| {
            let miss = miss_distances(&m.points);
            let a = RobustAxis::of(&miss, 0.0);
            let width = nice_step(a.max / 40.0);
            let max = (a.max / width).ceil().max(1.0) * width;
            let beyond = miss.iter().filter(|&&x| x > max).count();
            (RobustAxis { max, beyond, ..a }, width)
        })
        .collect()
}

fn miss_distances(points: &[(f32, f32)]) -> Vec<f64> {
    let mut miss: Vec<f64> = points
        .iter()
        .map(|&(x, y)| f64::from(x).hypot(f64::from(y)))
        .collect();
    miss.sort_by(f64::total_cmp);
    miss
}

pub(crate) struct FootprintFigure<'a> {
    data: &'a CampaignData,
}

impl<'a> FootprintFigure<'a> {
    pub fn new(data: &'a CampaignData) -> Self {
        Self { data }
    }

    const WIDTH: u32 = 1100;

    fn entries(&self) -> Vec<(Marker, String)> {
        let mut entries: Vec<(Marker, String)> = self
            .data
            .misses
            .iter()
            .map(|m| {
                let pts = &m.points;
                let within = |r: f64| {
                    let n = pts
                        .iter()
                        .filter(|&&(x, y)| f64::from(x).hypot(f64::from(y)) <= r)
                        .count();
                    100.0 * n as f64 / pts.len().max(1) as f64
                };
                (
                    Marker::Point(group_style(m.group)),
                    format!(
                        "{}: {} landed; within 1/2/5 km: {:.1}/{:.1}/{:.1} %",
                        m.label,
                        pts.len(),
                        within(1.0),
                        within(2.0),
                        within(5.0)
                    ),
                )
            })
            .collect();
        entries.push((Marker::Cross(BLACK), "target".into()));
        entries.push((Marker::Line(GREY, false), "1 km".into()));
        entries.push((Marker::Line(GREY, true), "2 km, 5 km".into()));
        entries
    }
}

impl Figure for FootprintFigure<'_> {
    fn stem(&self) -> String {
        "footprint".into()
    }

    fn size(&self) -> (u32, u32) {
        let legend = legend_height(Self::WIDTH, &self.entries());
        (Self::WIDTH, 880 + legend)
    }

    fn what(&self) -> String {
        "guided splashdowns about their targets (km), with 1, 2 and 5 km circles".into()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).plot()?;
        let d = self.data;
        let axis = footprint_axis(d);
        let (w, h) = root.dim_in_pixel();
        let entries = self.entries();
        let legend_h = legend_height(w, &entries);
        // The title's height does not depend on its text: the axes can be fixed first.
        let head = TITLE_HEAD_PX[3];
        let (margin, margin_right, x_label_px, y_label_px) = (18, 40, 70, 90);
        let plot_px = (
            f64::from(w.saturating_sub(margin + margin_right + y_label_px).max(1)),
            f64::from(
                (h - head as u32 - legend_h)
                    .saturating_sub(2 * margin + x_label_px)
                    .max(1),
            ),
        );
        let reach = axis.max;
        let (x, y) = equal_scales((-reach, reach), (-reach, reach), 1.0, plot_px);
        let inside = |(px, py): (f64, f64)| px.abs() <= x.1 && py.abs() <= y.1;
        let outside: Vec<f64> = d
            .misses
            .iter()
            .flat_map(|m| &m.points)
            .map(|&(c, a)| (f64::from(c), f64::from(a)))
            .filter(|&p| !inside(p))
            .map(|(c, a)| c.hypot(a))
            .collect();
        let beyond = RobustAxis {
            max: reach,
            beyond: outside.len(),
            largest: outside.iter().copied().fold(0.0, f64::max),
        };
        let head_used = draw_title(
            root,
            "Guided footprint",
            &[
                d.describe(),
                "splashdown minus target: across the entry-to-target track (positive right) \
                 and along it (positive long)"
                    .into(),
                beyond.note("axes").unwrap_or_else(|| {
                    "axes to the far-out fence (upper quartile + 3 interquartile ranges) of the \
                     larger of |across| and |along|, at least the 5 km circle: every case inside"
                        .into()
                }),
            ],
        )?;
        debug_assert_eq!(head_used, head);
        let (_, body) = root.split_vertically(head);
        let (main, legend) = body.split_vertically(h - head as u32 - legend_h);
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
        // Cases beyond the axes: on the edge, along the ray from the target.
        let (xr, yr) = (x, y);
        let clip = |(px, py): (f64, f64)| {
            let k = (xr.1 / px.abs().max(1e-12)).min(yr.1 / py.abs().max(1e-12));
            (px * k, py * k)
        };
        for m in &d.misses {
            let g = group_style(m.group);
            let pts = m.points.iter().map(|&(x, y)| (f64::from(x), f64::from(y)));
            draw_points(
                &mut chart,
                pts.clone().filter(|&p| inside(p)),
                g.shape,
                3,
                g.colour.mix(0.5).filled(),
            )?;
            for p in pts.filter(|&p| !inside(p)) {
                let c = chart.backend_coord(&clip(p));
                let (ox, oy) = main.get_base_pixel();
                let c = (c.0 - ox, c.1 - oy);
                // A triangle on the edge pointing out, in the group's colour.
                let (ux, uy) = {
                    let n = p.0.hypot(p.1).max(1e-12);
                    (p.0 / n, -p.1 / n)
                };
                let tip = (c.0 as f64, c.1 as f64);
                let base = (tip.0 - 13.0 * ux, tip.1 - 13.0 * uy);
                let side = (-uy * 7.0, ux * 7.0);
                let tri = vec![
                    (tip.0 as i32, tip.1 as i32),
                    ((base.0 + side.0) as i32, (base.1 + side.1) as i32),
                    ((base.0 - side.0) as i32, (base.1 - side.1) as i32),
                ];
                main.draw(&Polygon::new(tri.clone(), g.colour.filled()))
                    .plot()?;
                let mut closed = tri;
                closed.push(closed[0]);
                main.draw(&PathElement::new(closed, BLACK.stroke_width(1)))
                    .plot()?;
            }
        }
        chart
            .draw_series([Cross::new((0.0, 0.0), 10, BLACK.stroke_width(3))])
            .plot()?;
        draw_legend_strip(&legend, &entries)?;
        Ok(())
    }
}

/// Histograms of the miss distance, one panel per vehicle and target.
pub(crate) struct MissHistogram<'a> {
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
                "great-circle distance splashdown–target of the landed cases, to the far-out \
                 fence (upper quartile + 3 interquartile ranges); dashed: 1, 2 and 5 km"
                    .into(),
            ],
        )?;
        let (_, body) = root.split_vertically(head);
        let panels = body.split_evenly((d.misses.len().max(1), 1));
        for ((panel, m), (axis, width)) in panels.iter().zip(&d.misses).zip(miss_axes(d)) {
            let miss = miss_distances(&m.points);
            let bins = (axis.max / width).round().max(1.0) as usize;
            let mut counts = vec![0u32; bins];
            for x in miss.iter().filter(|&&x| x <= axis.max) {
                counts[((x / width) as usize).min(bins - 1)] += 1;
            }
            let peak = f64::from(counts.iter().copied().max().unwrap_or(1).max(1));
            let x_max = axis.max;
            let beyond = if axis.beyond > 0 {
                format!(
                    "; {} beyond the axis, counted at the arrow (largest {:.2} km)",
                    axis.beyond, axis.largest
                )
            } else {
                String::new()
            };
            let caption = format!(
                "{}: {} landed, median {:.2} km, 99th percentile {:.2} km{beyond}",
                m.label,
                miss.len(),
                nearest_rank(&miss, 0.5).unwrap_or(0.0),
                nearest_rank(&miss, 0.99).unwrap_or(0.0)
            );
            let room = panel.dim_in_pixel().0 as i32 - 40;
            let mut chart = ChartBuilder::on(panel)
                .margin(16)
                .margin_right(40)
                .x_label_area_size(56)
                .y_label_area_size(90)
                .caption(&caption, fitting(&caption, TICK_PX, room))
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
            let c = group_style(m.group).colour;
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
            if axis.beyond > 0 {
                // The count of the cases beyond, at the right edge, with an arrow out.
                let at = chart.backend_coord(&(x_max, peak * 0.5));
                let (ox, oy) = panel.get_base_pixel();
                let at = (at.0 - ox, at.1 - oy);
                panel
                    .draw(&Polygon::new(
                        vec![
                            (at.0 + 2, at.1 - 9),
                            (at.0 + 16, at.1),
                            (at.0 + 2, at.1 + 9),
                        ],
                        BLACK.filled(),
                    ))
                    .plot()?;
                panel
                    .draw(&Text::new(
                        format!("{}", axis.beyond),
                        (at.0 + 9, at.1 + 12),
                        bold(NOTE_PX).pos(Pos::new(HPos::Center, VPos::Top)),
                    ))
                    .plot()?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_reach_the_bulk_and_count_the_rest() {
        // 0.01, 0.02, ..., 1.00 km and one case at 50 km: 101 values. Nearest-rank quartiles:
        // ranks ceil(0.25 · 101) = 26 and ceil(0.75 · 101) = 76, so 0.26 and 0.76 km; the
        // fence is 0.76 + 3 · 0.50 = 2.26 km, past the 99th percentile (rank 100: 1.00 km),
        // short of the outlier.
        let mut v: Vec<f64> = (1..=100).map(|i| f64::from(i) / 100.0).collect();
        v.push(50.0);
        let a = RobustAxis::of(&v, 0.0);
        assert!((a.max - 2.26).abs() < 1e-12, "{a:?}");
        assert!(a.max >= 1.00);
        assert_eq!(a.beyond, 1);
        assert_eq!(a.largest, 50.0);
        assert!(a.note("axes").unwrap().contains("largest miss 50.00 km"));
        // Without the outlier the fence (0.75 + 1.5) lies past the largest: 5 % past it.
        let a = RobustAxis::of(&v[..100], 0.0);
        assert!((a.max - 1.05).abs() < 1e-12, "{a:?}");
        assert_eq!(a.beyond, 0);
        assert_eq!(a.note("axes"), None);
        // Ten cases, one at 300 km: the fence (quartiles 0.3 and 0.8 of 0.1..0.9) is 2.3 km;
        // a 99th percentile would have been the outlier itself.
        let mut small: Vec<f64> = (1..=9).map(|i| f64::from(i) / 10.0).collect();
        small.push(300.0);
        let a = RobustAxis::of(&small, 0.0);
        assert!((a.max - 2.3).abs() < 1e-12, "{a:?}");
        assert_eq!(a.beyond, 1);
        // A floor holds: the 5 km ring stays in view.
        assert_eq!(RobustAxis::of(&v[..100], 5.5).max, 5.5);
        assert_eq!(RobustAxis::of(&[], 0.0).max, 1.0);
    }
}
