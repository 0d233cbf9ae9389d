//! The entry corridor of each vehicle in (α, γ), from the table alone.
//!
//! At a fixed angle of attack the cases order themselves by flight-path angle: the steep
//! ones exceed the g limit, the shallow ones skip out, and the survivable ones lie between.
//!
//! - Grid designs, for each α level: the **g-limit boundary** lies between the steepest
//!   survivable case and the next steeper case (which is over the limit), at the γ where
//!   `g_max_entry` reaches the limit on the straight line through the two; the **skip-out
//!   boundary** lies midway between the shallowest landed case and the next shallower case
//!   (which skips out). An α level whose neighbouring cases are not of those kinds has no
//!   point on that boundary.
//! - Sampled designs: α is binned; in each bin the boundary is the γ threshold that best
//!   separates the two kinds of case (fewest cases on the wrong side), midway between the
//!   two cases either side of it.

use crate::output::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::style::*;
use super::{CampaignData, Class, Figure, PlotResult, Pt};

/// The corridor at one α.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryPoint {
    pub alpha_deg: f64,
    /// γ of the g-limit boundary: steeper entries exceed the limit.
    pub g_limit_gamma_deg: Option<f64>,
    /// γ of the skip-out boundary: shallower entries skip out.
    pub skip_out_gamma_deg: Option<f64>,
}

/// The corridor boundaries of one vehicle's cases (see the module docs), by increasing α.
pub fn corridor_boundaries(points: &[Pt], grid: bool, g_limit: f64) -> Vec<BoundaryPoint> {
    let mut sorted: Vec<&Pt> = points.iter().collect();
    sorted.sort_by(|a, b| {
        a.alpha
            .total_cmp(&b.alpha)
            .then(a.gamma.total_cmp(&b.gamma))
    });
    if grid {
        sorted
            .chunk_by(|a, b| a.alpha == b.alpha)
            .map(|level| grid_level(level, g_limit))
            .collect()
    } else {
        binned(&sorted)
    }
}

/// One α level of a grid, sorted by γ (steep first).
fn grid_level(level: &[&Pt], g_limit: f64) -> BoundaryPoint {
    let mut g_limit_gamma_deg = None;
    if let Some(s) = level.iter().position(|p| p.class == Class::Survivable) {
        if s > 0 && level[s - 1].class == Class::OverLimit {
            let (over, ok) = (level[s - 1], level[s]);
            let (g_over, g_ok) = (f64::from(over.g), f64::from(ok.g));
            let gamma = if g_over > g_ok && (g_ok..=g_over).contains(&g_limit) {
                over.gamma + (g_limit - g_over) * (ok.gamma - over.gamma) / (g_ok - g_over)
            } else {
                0.5 * (over.gamma + ok.gamma)
            };
            g_limit_gamma_deg = Some(gamma);
        }
    }
    let mut skip_out_gamma_deg = None;
    if let Some(l) = level.iter().rposition(|p| p.landed) {
        if l + 1 < level.len() && level[l + 1].class == Class::SkipOut {
            skip_out_gamma_deg = Some(0.5 * (level[l].gamma + level[l + 1].gamma));
        }
    }
    BoundaryPoint {
        alpha_deg: level[0].alpha,
        g_limit_gamma_deg,
        skip_out_gamma_deg,
    }
}

/// Sampled designs: bins of α, a best-separating threshold in each.
fn binned(sorted: &[&Pt]) -> Vec<BoundaryPoint> {
    let (Some(first), Some(last)) = (sorted.first(), sorted.last()) else {
        return Vec::new();
    };
    let (lo, hi) = (first.alpha, last.alpha);
    let n_bins = ((sorted.len() as f64 / 25.0).sqrt().round() as usize).clamp(4, 30);
    let width = (hi - lo) / n_bins as f64;
    let mut out = Vec::new();
    for b in 0..n_bins {
        let (a0, a1) = (lo + b as f64 * width, lo + (b + 1) as f64 * width);
        let bin: Vec<&Pt> = sorted
            .iter()
            .copied()
            .filter(|p| p.alpha >= a0 && (p.alpha < a1 || (b + 1 == n_bins && p.alpha <= hi)))
            .collect();
        if bin.is_empty() {
            continue;
        }
        let g: Vec<(f64, bool)> = bin
            .iter()
            .filter_map(|p| match p.class {
                Class::OverLimit => Some((p.gamma, true)),
                Class::Survivable => Some((p.gamma, false)),
                _ => None,
            })
            .collect();
        let s: Vec<(f64, bool)> = bin
            .iter()
            .filter_map(|p| {
                if p.landed {
                    Some((p.gamma, true))
                } else if p.class == Class::SkipOut {
                    Some((p.gamma, false))
                } else {
                    None
                }
            })
            .collect();
        out.push(BoundaryPoint {
            alpha_deg: bin.iter().map(|p| p.alpha).sum::<f64>() / bin.len() as f64,
            g_limit_gamma_deg: best_split(g),
            skip_out_gamma_deg: best_split(s),
        });
    }
    out
}

/// The threshold on the first value that best puts the `true` cases below it and the `false`
/// cases above (fewest on the wrong side; the middle of equally good splits), midway between
/// the neighbouring values. None unless both kinds are present at least twice.
pub(crate) fn best_split(mut v: Vec<(f64, bool)>) -> Option<f64> {
    let lows = v.iter().filter(|x| x.1).count();
    if lows < 2 || v.len() - lows < 2 {
        return None;
    }
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    // errors(k) with the first k below the threshold: highs among them + lows above.
    let mut errors = lows; // k = 0
    let mut best = (errors, vec![0usize]);
    for k in 1..=v.len() {
        if v[k - 1].1 {
            errors -= 1;
        } else {
            errors += 1;
        }
        if errors < best.0 {
            best = (errors, vec![k]);
        } else if errors == best.0 {
            best.1.push(k);
        }
    }
    let k = best.1[best.1.len() / 2];
    if k == 0 || k == v.len() {
        return None;
    }
    Some(0.5 * (v[k - 1].0 + v[k].0))
}

/// The corridor figure.
pub(crate) struct CorridorFigure<'a> {
    data: &'a CampaignData,
}

impl<'a> CorridorFigure<'a> {
    pub fn new(data: &'a CampaignData) -> Self {
        Self { data }
    }
}

impl Figure for CorridorFigure<'_> {
    fn stem(&self) -> String {
        "corridor".into()
    }

    fn size(&self) -> (u32, u32) {
        (1200, 800 + self.legend_h())
    }

    fn what(&self) -> String {
        "entry corridor: g-limit and skip-out boundaries per vehicle".into()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).plot()?;
        let d = self.data;
        let how = if d.grid {
            "per α level: g boundary interpolated in g_max_entry between neighbouring cases, skip-out boundary midway"
        } else {
            "per α bin: the γ threshold that best separates the two kinds of case"
        };
        let head = draw_title(
            root,
            "Entry corridor per vehicle: below the g limit, without skipping out",
            &[d.describe(), how.to_string()],
        )?;
        let (_, h) = root.dim_in_pixel();
        let legend_h = self.legend_h();
        let (_, body) = root.split_vertically(head);
        let (main, legend) = body.split_vertically(h - head as u32 - legend_h);
        let (xr, yr) = d.axis_ranges();
        let mut chart = ChartBuilder::on(&main)
            .margin(18)
            .margin_right(40)
            .x_label_area_size(70)
            .y_label_area_size(100)
            .build_cartesian_2d(xr, yr)
            .plot()?;
        chart
            .configure_mesh()
            .x_desc("angle of attack α (deg)")
            .y_desc("entry flight-path angle γ (deg)")
            .axis_desc_style(font(AXIS_DESC_PX))
            .label_style(font(TICK_PX))
            .x_labels(11)
            .y_labels(9)
            .x_label_formatter(&|v| signed(*v, 1))
            .y_label_formatter(&|v| signed(*v, 2))
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(LIGHT_GREY)
            .draw()
            .plot()?;

        for (i, v) in d.vehicles.iter().enumerate() {
            let st = group_style(i);
            let colour = st.colour;
            let b = corridor_boundaries(&v.points, d.grid, d.g_limit);
            let g: Vec<(f64, f64)> = b
                .iter()
                .filter_map(|p| p.g_limit_gamma_deg.map(|y| (p.alpha_deg, y)))
                .collect();
            let s: Vec<(f64, f64)> = b
                .iter()
                .filter_map(|p| p.skip_out_gamma_deg.map(|y| (p.alpha_deg, y)))
                .collect();
            let both: Vec<&BoundaryPoint> = b
                .iter()
                .filter(|p| p.g_limit_gamma_deg.is_some() && p.skip_out_gamma_deg.is_some())
                .collect();
            if both.len() >= 2 {
                let mut poly: Vec<(f64, f64)> = both
                    .iter()
                    .map(|p| (p.alpha_deg, p.g_limit_gamma_deg.unwrap()))
                    .collect();
                poly.extend(
                    both.iter()
                        .rev()
                        .map(|p| (p.alpha_deg, p.skip_out_gamma_deg.unwrap())),
                );
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        poly,
                        colour.mix(0.13).filled(),
                    )))
                    .plot()?;
            }
            chart
                .draw_series(LineSeries::new(g.clone(), colour.stroke_width(3)))
                .plot()?;
            draw_points(&mut chart, g.iter().copied(), st.shape, 3, colour.filled())?;
            chart
                .draw_series(DashedLineSeries::new(
                    s.clone(),
                    12,
                    7,
                    colour.stroke_width(3),
                ))
                .plot()?;
            draw_points(&mut chart, s.iter().copied(), st.shape, 3, colour.filled())?;
            if let Some(best) = &v.best {
                let c = (best.alpha_deg, best.gamma_deg);
                draw_points(&mut chart, [c], st.shape, 10, BLACK.filled())?;
                draw_points(&mut chart, [c], st.shape, 8, colour.filled())?;
            }
        }
        draw_legend_strip(&legend, &self.entries())?;
        Ok(())
    }
}

impl CorridorFigure<'_> {
    fn legend_h(&self) -> u32 {
        legend_height(1200, &self.entries()).max(100)
    }

    fn entries(&self) -> Vec<(Marker, String)> {
        let d = self.data;
        let mut entries: Vec<(Marker, String)> = d
            .vehicles
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let best = v.best.as_ref().map_or(String::new(), |b| {
                    format!(
                        " (best {:.2} % at α {}°, γ {}°)",
                        b.tps_fraction_pct,
                        signed(b.alpha_deg, 2),
                        signed(b.gamma_deg, 2)
                    )
                });
                (
                    Marker::Point(group_style(i)),
                    format!("{}{best}", display_name(&v.name)),
                )
            })
            .collect();
        entries.push((
            Marker::Line(GREY, false),
            format!(
                "g-limit boundary (g_max_entry = {} g; steeper is over)",
                d.g_limit
            ),
        ));
        entries.push((
            Marker::Line(GREY, true),
            "skip-out boundary (shallower skips out)".into(),
        ));
        entries.push((
            Marker::Filled(GREY),
            "best survivable case (large marker)".into(),
        ));
        entries
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(alpha: f64, gamma: f64, g: f64, class: Class) -> Pt {
        Pt {
            alpha,
            gamma,
            tps: 10.0,
            g: g as f32,
            heat: 1.0,
            class,
            landed: class != Class::SkipOut,
            lat: f32::NAN,
            lon: f32::NAN,
            group: 0,
        }
    }

    /// A grid where g_max_entry = 9 + 10 (−6.5 − γ) (so it crosses 9 g at γ = −6.5° exactly),
    /// cases with γ > −6.05° skip out.
    fn synthetic_level(alpha: f64) -> Vec<Pt> {
        (0..21)
            .map(|i| {
                let gamma = -7.0 + 0.1 * i as f64;
                let g = 9.0 + 10.0 * (-6.5 - gamma) + 0.03; // a hair above 9 at −6.5
                let class = if gamma > -6.05 {
                    Class::SkipOut
                } else if g >= 9.0 {
                    Class::OverLimit
                } else {
                    Class::Survivable
                };
                pt(alpha, gamma, g, class)
            })
            .collect()
    }

    #[test]
    fn grid_boundaries_by_hand() {
        let mut points = synthetic_level(-2.0);
        points.extend(synthetic_level(-1.0));
        let b = corridor_boundaries(&points, true, 9.0);
        assert_eq!(b.len(), 2);
        for (p, alpha) in b.iter().zip([-2.0, -1.0]) {
            assert_eq!(p.alpha_deg, alpha);
            // g = 9.03 at γ = −6.5 (over), 8.03 at −6.4 (survivable): the line reaches 9 g at
            // γ = −6.5 + 0.03 · 0.1 / 1.0 = −6.497.
            assert!(
                (p.g_limit_gamma_deg.unwrap() - (-6.497)).abs() < 1e-6,
                "{p:?}"
            );
            // Shallowest landed −6.1, next −6.0 skips: midway −6.05.
            assert!(
                (p.skip_out_gamma_deg.unwrap() - (-6.05)).abs() < 1e-9,
                "{p:?}"
            );
        }
    }

    #[test]
    fn closed_corridor_has_no_g_boundary() {
        // Every landed case over the limit: no survivable case, so no g boundary, but the
        // skip-out boundary is still there.
        let points = vec![
            pt(0.0, -7.0, 12.0, Class::OverLimit),
            pt(0.0, -6.5, 10.0, Class::OverLimit),
            pt(0.0, -6.0, 2.0, Class::SkipOut),
        ];
        let b = corridor_boundaries(&points, true, 9.0);
        assert_eq!(b[0].g_limit_gamma_deg, None);
        assert_eq!(b[0].skip_out_gamma_deg, Some(-6.25));
    }

    #[test]
    fn best_split_by_hand() {
        // Clean separation between 2 and 3.
        let v = vec![(1.0, true), (2.0, true), (3.0, false), (4.0, false)];
        assert_eq!(best_split(v), Some(2.5));
        // One low case on the high side: the best split still falls between 2 and 3
        // (1 error), not elsewhere (≥ 2 errors).
        let v = vec![
            (1.0, true),
            (2.0, true),
            (3.0, false),
            (4.0, false),
            (5.0, true),
            (6.0, false),
            (7.0, false),
        ];
        assert_eq!(best_split(v), Some(2.5));
        // One kind missing: nothing to separate.
        assert_eq!(best_split(vec![(1.0, true), (2.0, true)]), None);
    }
}
