//! Figures of dispersed campaigns: histograms of heat load, `g_max_entry` and TPS mass
//! fraction per vehicle, and splashdown points with dispersion ellipses ([`super::ellipse`]).

use super::ellipse::{ellipse_coverage, wrap180, DispersionEllipse};
use super::style::*;
use super::{CampaignData, Class, Figure, PlotResult, Pt};
use crate::output::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

/// A histogrammed quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Quantity {
    HeatLoad,
    GMaxEntry,
    Tps,
}

impl Quantity {
    pub const ALL: [Quantity; 3] = [Quantity::HeatLoad, Quantity::GMaxEntry, Quantity::Tps];

    fn stem(self) -> &'static str {
        match self {
            Quantity::HeatLoad => "hist-heat-load",
            Quantity::GMaxEntry => "hist-g-max-entry",
            Quantity::Tps => "hist-tps",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Quantity::HeatLoad => "heat load (J/cm²)",
            Quantity::GMaxEntry => "g_max_entry: peak entry load (g)",
            Quantity::Tps => "TPS mass fraction (%)",
        }
    }

    fn unit(self) -> &'static str {
        match self {
            Quantity::HeatLoad => " J/cm²",
            Quantity::GMaxEntry => " g",
            Quantity::Tps => " %",
        }
    }

    fn value(self, p: &Pt) -> f64 {
        f64::from(match self {
            Quantity::HeatLoad => p.heat,
            Quantity::GMaxEntry => p.g,
            Quantity::Tps => p.tps,
        })
    }

    fn decimals(self) -> usize {
        match self {
            Quantity::HeatLoad => 0,
            Quantity::GMaxEntry => 2,
            Quantity::Tps => 2,
        }
    }
}

/// Histograms of one quantity, one panel per vehicle, over the landed cases.
pub(crate) struct HistogramFigure<'a> {
    data: &'a CampaignData,
    q: Quantity,
}

impl<'a> HistogramFigure<'a> {
    pub fn new(data: &'a CampaignData, q: Quantity) -> Self {
        Self { data, q }
    }
}

const BINS: usize = 60;
/// Room above the tallest bar.
const HEADROOM: f64 = 1.08;

impl Figure for HistogramFigure<'_> {
    fn stem(&self) -> String {
        self.q.stem().into()
    }

    fn size(&self) -> (u32, u32) {
        let n = self.data.vehicles.len().max(1) as u32;
        let extra = self.legend_h().saturating_sub(HIST_LEGEND_PX);
        (1200, (200 + 240 * n).max(900) + extra)
    }

    fn what(&self) -> String {
        format!("histograms of {}", self.q.label())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).plot()?;
        let d = self.data;
        let q = self.q;
        let any_over = d
            .vehicles
            .iter()
            .flat_map(|v| &v.points)
            .any(|p| p.landed && p.class != Class::Survivable);
        let population = if any_over {
            "landed cases only (a skip-out has no complete heat load); bars stack survivable and over the g limit; each panel its own range"
        } else {
            "landed cases only (a skip-out has no complete heat load), all survivable; each panel its own range"
        };
        let head = draw_title(
            root,
            &format!("Distribution of {} per vehicle", q.label()),
            &[d.describe(), population.into()],
        )?;
        let (_, h) = root.dim_in_pixel();
        let legend_h = self.legend_h();
        let (_, body) = root.split_vertically(head);
        let (main, legend) = body.split_vertically(h - head as u32 - legend_h);

        let landed = |v: &'_ super::VehicleData| -> Vec<(f64, bool)> {
            v.points
                .iter()
                .filter(|p| p.landed)
                .map(|p| (q.value(p), p.class == Class::Survivable))
                .collect()
        };
        let n = d.vehicles.len().max(1);
        let panels = main.split_evenly((n, 1));
        for (i, (panel, v)) in panels.iter().zip(&d.vehicles).enumerate() {
            let values = landed(v);
            // Each panel its own range (the vehicles' distributions barely overlap), the g
            // limit kept in view.
            let mut lo = values.iter().map(|x| x.0).fold(f64::INFINITY, f64::min);
            let mut hi = values.iter().map(|x| x.0).fold(f64::NEG_INFINITY, f64::max);
            if lo > hi {
                (lo, hi) = (0.0, 1.0);
            }
            if q == Quantity::GMaxEntry {
                lo = lo.min(d.g_limit);
                hi = hi.max(d.g_limit);
            }
            if hi - lo < 1e-9 {
                (lo, hi) = (lo - 0.5, hi + 0.5);
            }
            let pad = 0.5 * (hi - lo) / BINS as f64;
            let (lo, hi) = (lo - pad, hi + pad);
            let width = (hi - lo) / BINS as f64;
            let mut ok = vec![0u32; BINS];
            let mut over = vec![0u32; BINS];
            for &(x, surv) in &values {
                let b = (((x - lo) / width) as usize).min(BINS - 1);
                if surv {
                    ok[b] += 1;
                } else {
                    over[b] += 1;
                }
            }
            let top = ok
                .iter()
                .zip(&over)
                .map(|(a, b)| a + b)
                .max()
                .unwrap_or(1)
                .max(1);
            // Statistics of the panel, above its plotting area (inside, they would cover bars or
            // the g limit).
            let m = values.len();
            let (mean, sd) = if m > 1 {
                let mean = values.iter().map(|x| x.0).sum::<f64>() / m as f64;
                let var = values.iter().map(|x| (x.0 - mean).powi(2)).sum::<f64>() / (m - 1) as f64;
                (mean, var.sqrt())
            } else {
                (values.first().map_or(f64::NAN, |x| x.0), f64::NAN)
            };
            let surv = values.iter().filter(|x| x.1).count();
            let dp = q.decimals();
            let text = format!(
                "{}: {m} landed ({surv} survivable); mean {mean:.dp$}{u}, σ {sd:.dp$}{u}",
                display_name(&v.name),
                u = q.unit()
            );
            let colour = group_style(i).colour;
            let last = i + 1 == n;
            let room = panel.dim_in_pixel().0 as i32 - 60;
            let mut chart = ChartBuilder::on(panel)
                .margin(10)
                .margin_right(40)
                .caption(&text, fitting(&text, LEGEND_PX, room))
                .x_label_area_size(if last { 60 } else { 30 })
                .y_label_area_size(90)
                .build_cartesian_2d(lo..hi, 0.0..f64::from(top) * HEADROOM)
                .plot()?;
            let dec = q.decimals().min(1);
            let x_fmt = |v: &f64| format!("{v:.dec$}");
            let y_fmt = |v: &f64| format!("{v:.0}");
            let mut mesh = chart.configure_mesh();
            mesh.y_desc("cases")
                .axis_desc_style(font(AXIS_DESC_PX))
                .label_style(font(TICK_PX))
                .x_labels(12)
                .y_labels(5)
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt)
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(LIGHT_GREY);
            if last {
                mesh.x_desc(q.label());
            }
            mesh.draw().plot()?;
            chart
                .draw_series((0..BINS).filter(|&b| ok[b] > 0).map(|b| {
                    let x0 = lo + b as f64 * width;
                    Rectangle::new([(x0, 0.0), (x0 + width, f64::from(ok[b]))], colour.filled())
                }))
                .plot()?;
            chart
                .draw_series((0..BINS).filter(|&b| over[b] > 0).map(|b| {
                    let x0 = lo + b as f64 * width;
                    let y0 = f64::from(ok[b]);
                    Rectangle::new(
                        [(x0, y0), (x0 + width, y0 + f64::from(over[b]))],
                        RGBColor(70, 70, 70).filled(),
                    )
                }))
                .plot()?;
            if q == Quantity::GMaxEntry {
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(d.g_limit, 0.0), (d.g_limit, f64::from(top) * HEADROOM)],
                        10,
                        6,
                        BEST.stroke_width(3),
                    ))
                    .plot()?;
            }
        }
        draw_legend_strip(&legend, &self.entries())?;
        Ok(())
    }
}

/// The legend strip's height of a histogram figure with a one-row legend.
const HIST_LEGEND_PX: u32 = 56;

impl HistogramFigure<'_> {
    fn any_over(&self) -> bool {
        self.data
            .vehicles
            .iter()
            .flat_map(|v| &v.points)
            .any(|p| p.landed && p.class != Class::Survivable)
    }

    fn legend_h(&self) -> u32 {
        legend_height(1200, &self.entries()).max(HIST_LEGEND_PX)
    }

    fn entries(&self) -> Vec<(Marker, String)> {
        let d = self.data;
        let mut entries: Vec<(Marker, String)> = d
            .vehicles
            .iter()
            .enumerate()
            .map(|(i, v)| {
                (
                    Marker::Swatch(group_style(i).colour),
                    format!("{}: survivable", display_name(&v.name)),
                )
            })
            .collect();
        if self.any_over() {
            entries.push((
                Marker::Swatch(RGBColor(70, 70, 70)),
                format!("landed over the {} g limit", d.g_limit),
            ));
        }
        if self.q == Quantity::GMaxEntry {
            entries.push((Marker::Line(BEST, true), format!("g limit {} g", d.g_limit)));
        }
        entries
    }
}

/// Fewest landed cases of one design point a dispersion ellipse is fitted to.
pub const MIN_ELLIPSE_CASES: usize = 10;
/// Most ellipses one splashdown map draws (one per design point and group).
pub const MAX_ELLIPSES: usize = 12;

/// Splashdown points drawn in one style, with their dispersion ellipse when they are the
/// cases of one design point.
#[derive(Clone, Debug, PartialEq)]
pub struct SplashGroup {
    /// Index of the group's style ([`group_style`]).
    pub style: usize,
    pub label: String,
    /// (latitude, longitude) of the landed cases, deg (longitudes continuous about the
    /// group's mean).
    pub points: Vec<(f64, f64)>,
    pub ellipse: Option<DispersionEllipse>,
}

/// What the splashdown map draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Splash {
    pub groups: Vec<SplashGroup>,
    /// Why no ellipse is drawn, when none is.
    pub note: Option<String>,
}

/// The splashdown map's groups. An ellipse is a dispersion ellipse: fitted to the cases of
/// one group (vehicle × law × target) at one design point, never to cases that differ by
/// design, whose spread would be the design's as much as the dispersions'. So: when a design
/// factor other than α, γ and the target varies, no ellipse; else one per group and design
/// point (α, γ) with at least [`MIN_ELLIPSE_CASES`] landed cases, when there are at most
/// [`MAX_ELLIPSES`] design points in all; otherwise the groups' points without ellipses, and
/// a note saying why.
pub fn splash_groups(data: &CampaignData) -> Splash {
    // Landed points by (group, α, γ).
    type Design = (u16, u64, u64);
    let mut designs: Vec<(Design, Vec<(f64, f64)>)> = Vec::new();
    let mut index: std::collections::HashMap<Design, usize> = Default::default();
    for p in data.vehicles.iter().flat_map(|v| &v.points) {
        if !(p.landed && p.lat.is_finite() && p.lon.is_finite()) {
            continue;
        }
        let key = (p.group, p.alpha.to_bits(), p.gamma.to_bits());
        let at = *index.entry(key).or_insert_with(|| {
            designs.push((key, Vec::new()));
            designs.len() - 1
        });
        designs[at].1.push((f64::from(p.lat), f64::from(p.lon)));
    }
    designs.sort_by(|a, b| {
        (a.0 .0, f64::from_bits(a.0 .1), f64::from_bits(a.0 .2))
            .partial_cmp(&(b.0 .0, f64::from_bits(b.0 .1), f64::from_bits(b.0 .2)))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let most = designs.iter().map(|d| d.1.len()).max().unwrap_or(0);
    let label = |g: u16| {
        data.groups
            .get(usize::from(g))
            .map_or_else(|| format!("group {g}"), |g| g.label.clone())
    };
    let why_not = if !data.design_varies.is_empty() {
        Some(format!(
            "the design varies {} from case to case: the spread mixes the design with the \
             dispersions, so no dispersion ellipse is drawn",
            data.design_varies.join(", ")
        ))
    } else if designs.len() > MAX_ELLIPSES || most < MIN_ELLIPSE_CASES {
        let per = if most < MIN_ELLIPSE_CASES {
            format!(
                "at most {most} landed case{} each",
                if most == 1 { "" } else { "s" }
            )
        } else {
            format!("more than the {MAX_ELLIPSES} a map can show an ellipse each")
        };
        Some(format!(
            "{} design points (α, γ), {per}: an ellipse over several would pool the design \
             with the dispersions, so none is drawn",
            designs.len()
        ))
    } else {
        None
    };
    let fit = |mut pts: Vec<(f64, f64)>, with_ellipse: bool| {
        let e = if with_ellipse && pts.len() >= MIN_ELLIPSE_CASES {
            DispersionEllipse::fit(&pts)
        } else {
            None
        };
        let lon0 = e.map_or_else(
            || pts.first().map_or(0.0, |p| p.1),
            |e| e.mean_longitude_deg,
        );
        for p in &mut pts {
            p.1 = lon0 + wrap180(p.1 - lon0);
        }
        (pts, e)
    };
    if why_not.is_some() {
        // The points by group, without ellipses.
        let mut by_group: Vec<(u16, Vec<(f64, f64)>)> = Vec::new();
        for ((g, _, _), pts) in designs {
            match by_group.last_mut() {
                Some((h, v)) if *h == g => v.extend(pts),
                _ => by_group.push((g, pts)),
            }
        }
        return Splash {
            groups: by_group
                .into_iter()
                .map(|(g, pts)| SplashGroup {
                    style: usize::from(g),
                    label: label(g),
                    points: fit(pts, false).0,
                    ellipse: None,
                })
                .collect(),
            note: why_not,
        };
    }
    // Name the design point only where the groups fly more than one.
    let several = |g: u16| designs.iter().filter(|d| d.0 .0 == g).count() > 1;
    let named: Vec<bool> = designs.iter().map(|d| several(d.0 .0)).collect();
    Splash {
        groups: designs
            .into_iter()
            .zip(named)
            .enumerate()
            .map(|(i, (((g, a, b), pts), named))| {
                let mut name = label(g);
                if named {
                    name.push_str(&format!(
                        ", α {}°, γ {}°",
                        signed(f64::from_bits(a), 2),
                        signed(f64::from_bits(b), 2)
                    ));
                }
                let (points, ellipse) = fit(pts, true);
                SplashGroup {
                    style: i,
                    label: name,
                    points,
                    ellipse,
                }
            })
            .collect(),
        note: None,
    }
}

/// A length in km to three significant figures.
fn km(x: f64) -> String {
    if x >= 100.0 {
        format!("{x:.0}")
    } else if x >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.2}")
    }
}

/// Splashdown points and their 1σ, 2σ, 3σ ellipses, every group on one map.
pub(crate) struct SplashFigure<'a> {
    data: &'a CampaignData,
    splash: Splash,
}

impl<'a> SplashFigure<'a> {
    pub fn new(data: &'a CampaignData) -> Self {
        Self {
            data,
            splash: splash_groups(data),
        }
    }

    const WIDTH: u32 = 1200;

    fn entries(&self) -> Vec<(Marker, String)> {
        let mut entries: Vec<(Marker, String)> = self
            .splash
            .groups
            .iter()
            .map(|g| {
                let text = match &g.ellipse {
                    Some(e) => {
                        let (a, b, _) = e.axes();
                        let inside = e.fractions_inside(&g.points).map_or(String::new(), |f| {
                            format!(
                                "; inside 1σ/2σ/3σ: {:.0}/{:.0}/{:.0} %",
                                100.0 * f[0],
                                100.0 * f[1],
                                100.0 * f[2]
                            )
                        });
                        format!(
                            "{}: n = {}, 1σ semi-axes {} km × {} km{inside}",
                            g.label,
                            e.n,
                            km(a),
                            km(b)
                        )
                    }
                    None if self.splash.note.is_none() => format!(
                        "{}: {} landed, too few for an ellipse",
                        g.label,
                        g.points.len()
                    ),
                    None => format!("{}: {} landed", g.label, g.points.len()),
                };
                (Marker::Point(group_style(g.style)), text)
            })
            .collect();
        if self.splash.groups.iter().any(|g| g.ellipse.is_some()) {
            entries.push((Marker::Line(GREY, false), "1σ".into()));
            entries.push((Marker::Line(GREY, true), "2σ, 3σ".into()));
            entries.push((Marker::Cross(BLACK), "mean".into()));
        }
        entries
    }
}

impl Figure for SplashFigure<'_> {
    fn stem(&self) -> String {
        "splash".into()
    }

    fn size(&self) -> (u32, u32) {
        (
            Self::WIDTH,
            800 + legend_height(Self::WIDTH, &self.entries()),
        )
    }

    fn what(&self) -> String {
        if self.splash.note.is_some() {
            "splashdown points (no dispersion ellipse: the design varies)".into()
        } else {
            "splashdown points with 1σ, 2σ, 3σ dispersion ellipses per group and design point"
                .into()
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).plot()?;
        let d = self.data;
        let second = match &self.splash.note {
            Some(n) => n.clone(),
            None => format!(
                "ellipses per group and design point: Mahalanobis distance 1, 2, 3 from the sample covariance in local km; a 2-D normal puts {:.0} %, {:.0} %, {:.0} % inside",
                100.0 * ellipse_coverage(1.0),
                100.0 * ellipse_coverage(2.0),
                100.0 * ellipse_coverage(3.0)
            ),
        };
        let title = if self.splash.note.is_some() {
            "Splashdown points"
        } else {
            "Splashdown points and dispersion ellipses"
        };
        let head = draw_title(root, title, &[d.describe(), second])?;
        let (w, h) = root.dim_in_pixel();
        let entries = self.entries();
        let legend_h = legend_height(w, &entries);
        let (_, body) = root.split_vertically(head);
        let (main, legend) = body.split_vertically(h - head as u32 - legend_h);

        let groups = &self.splash.groups;
        let outlines: Vec<Vec<Vec<(f64, f64)>>> = groups
            .iter()
            .map(|g| {
                g.ellipse.as_ref().map_or_else(Vec::new, |e| {
                    [1.0, 2.0, 3.0].iter().map(|&k| e.outline(k, 180)).collect()
                })
            })
            .collect();
        let mut lat = (f64::INFINITY, f64::NEG_INFINITY);
        let mut lon = (f64::INFINITY, f64::NEG_INFINITY);
        // Longitudes continuous about the first group's.
        let lon0 = groups
            .first()
            .and_then(|g| g.points.first())
            .map_or(0.0, |p| p.1);
        let un = |x: f64| lon0 + wrap180(x - lon0);
        for (la, lo) in groups
            .iter()
            .flat_map(|g| g.points.iter())
            .chain(outlines.iter().flatten().flatten())
        {
            lat = (lat.0.min(*la), lat.1.max(*la));
            lon = (lon.0.min(un(*lo)), lon.1.max(un(*lo)));
        }
        if lat.0 > lat.1 {
            (lat, lon) = ((-1.0, 1.0), (-1.0, 1.0));
        }
        let pad = |(a, b): (f64, f64)| {
            let s = (b - a).max(0.02);
            (a - 0.05 * s, b + 0.05 * s)
        };
        let (margin, margin_right, x_label_px, y_label_px) = (18, 40, 70, 100);
        let (w, h) = main.dim_in_pixel();
        let plot_px = (
            f64::from(w.saturating_sub(margin + margin_right + y_label_px).max(1)),
            f64::from(h.saturating_sub(2 * margin + x_label_px).max(1)),
        );
        let (lon, lat) = equal_km_scales(pad(lon), pad(lat), plot_px);
        let mut chart = ChartBuilder::on(&main)
            .margin(margin)
            .margin_right(margin_right)
            .x_label_area_size(x_label_px)
            .y_label_area_size(y_label_px)
            .build_cartesian_2d(lon.0..lon.1, lat.0..lat.1)
            .plot()?;
        let (dx, dy) = (tick_decimals(lon.1 - lon.0), tick_decimals(lat.1 - lat.0));
        chart
            .configure_mesh()
            .x_desc("splashdown longitude (deg E)")
            .y_desc("splashdown latitude (deg N)")
            .axis_desc_style(font(AXIS_DESC_PX))
            .label_style(font(TICK_PX))
            .x_labels(11)
            .y_labels(9)
            .x_label_formatter(&|v| signed(wrap180(*v), dx))
            .y_label_formatter(&|v| signed(*v, dy))
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(LIGHT_GREY)
            .draw()
            .plot()?;
        let n_all: usize = groups.iter().map(|g| g.points.len()).sum();
        let r = if n_all > 20_000 {
            1
        } else if n_all > 3_000 {
            2
        } else {
            3
        };
        for g in groups {
            let st = group_style(g.style);
            draw_points(
                &mut chart,
                g.points.iter().map(|&(la, lo)| (un(lo), la)),
                st.shape,
                r,
                st.colour.mix(0.45).filled(),
            )?;
        }
        for (g, rings) in groups.iter().zip(&outlines) {
            let c = group_style(g.style).colour;
            for (k, ring) in rings.iter().enumerate() {
                let pts: Vec<(f64, f64)> = ring.iter().map(|&(la, lo)| (un(lo), la)).collect();
                let style = c.stroke_width(3 - k as u32 / 2);
                if k == 0 {
                    chart.draw_series(LineSeries::new(pts, style)).plot()?;
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(pts, 10 - 3 * k as i32, 6, style))
                        .plot()?;
                }
            }
            if let Some(e) = &g.ellipse {
                let m = (un(e.mean_longitude_deg), e.mean_latitude_deg);
                chart
                    .draw_series([
                        Cross::new(m, 9, BLACK.stroke_width(4)),
                        Cross::new(m, 8, c.stroke_width(2)),
                    ])
                    .plot()?;
            }
        }
        draw_legend_strip(&legend, &entries)?;
        Ok(())
    }
}
