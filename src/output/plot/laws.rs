//! The guidance laws side by side: for each target, the distribution (share of cases at or
//! below a value) of the miss, the peak entry load, the heat load and the TPS fraction under
//! each law, on the same dispersed cases. Drawn when a campaign flies more than one law.

use super::style::*;
use super::{CampaignData, Figure, PlotResult};
use crate::guidance::GuidanceLaw;
use crate::output::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One law's landed cases to one target of one vehicle.
#[derive(Clone, Debug, Default)]
pub struct LawGroup {
    pub vehicle: String,
    pub target: String,
    pub law: GuidanceLaw,
    pub miss_km: Vec<f32>,
    pub g_max_entry: Vec<f32>,
    pub heat_load_j_cm2: Vec<f32>,
    pub tps_fraction_pct: Vec<f32>,
}

/// The quantities compared, one panel each.
const PANELS: [(&str, &str); 4] = [
    ("miss", "miss (km)"),
    ("peak entry load", "g_max_entry (g)"),
    ("heat load", "heat load (J/cm²)"),
    ("TPS mass fraction", "TPS fraction (%)"),
];

pub(crate) struct LawsFigure<'a> {
    data: &'a CampaignData,
}

impl<'a> LawsFigure<'a> {
    /// The figure, when the campaign compares laws.
    pub fn new(data: &'a CampaignData) -> Option<Self> {
        let first = data.law_groups.first()?.law;
        data.law_groups
            .iter()
            .any(|g| g.law != first)
            .then_some(Self { data })
    }
}

impl Figure for LawsFigure<'_> {
    fn stem(&self) -> String {
        "laws".into()
    }

    fn size(&self) -> (u32, u32) {
        (1600, 1100 + legend_height(1600, &self.entries()))
    }

    fn what(&self) -> String {
        "the guidance laws side by side: miss, load, heat load and TPS fraction distributions"
            .into()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).plot()?;
        let d = self.data;
        let head = draw_title(
            root,
            "Guidance laws on the same dispersed cases",
            &[
                d.describe(),
                "share of each law's landed cases at or below a value, per target (solid: \
                 first law, dashed: second)"
                    .into(),
            ],
        )?;
        let (_, h) = root.dim_in_pixel();
        let entries = self.entries();
        let legend_h = legend_height(root.dim_in_pixel().0, &entries);
        let (_, body) = root.split_vertically(head);
        let (main, legend) = body.split_vertically(h - head as u32 - legend_h);
        let panels = main.split_evenly((2, 2));
        let (laws, targets) = self.laws_and_targets();
        let values = |g: &LawGroup, k: usize| -> Vec<f64> {
            let xs = match k {
                0 => &g.miss_km,
                1 => &g.g_max_entry,
                2 => &g.heat_load_j_cm2,
                _ => &g.tps_fraction_pct,
            };
            let mut v: Vec<f64> = xs.iter().map(|&x| f64::from(x)).collect();
            v.sort_by(f64::total_cmp);
            v
        };
        for (k, (area, (title, x_desc))) in panels.iter().zip(PANELS).enumerate() {
            let all: Vec<f64> = d.law_groups.iter().flat_map(|g| values(g, k)).collect();
            let x = padded(all.iter().copied(), 0.03);
            let x = if k == 0 { (0.0, x.1) } else { x };
            let mut chart = panel(
                area,
                title,
                (x, (0.0, 100.0)),
                (x_desc, "cases at or below (%)"),
                &signed_ticks(x.1 - x.0),
            )?;
            for g in &d.law_groups {
                let v = values(g, k);
                if v.is_empty() {
                    continue;
                }
                let t = targets.iter().position(|t| *t == g.target).unwrap_or(0);
                let st = group_style(t);
                let c = st.colour;
                let n = v.len() as f64;
                let pts: Vec<(f64, f64)> = v
                    .iter()
                    .enumerate()
                    .flat_map(|(i, &x)| {
                        [(x, 100.0 * i as f64 / n), (x, 100.0 * (i + 1) as f64 / n)]
                    })
                    .collect();
                let style = c.stroke_width(3);
                // Past the palette's colours, targets are told apart by their marker too.
                if targets.len() > PALETTE.len() {
                    let every = (pts.len() / 6).max(1);
                    draw_points(
                        &mut chart,
                        pts.iter().copied().step_by(every),
                        st.shape,
                        6,
                        c.filled(),
                    )?;
                }
                if laws.iter().position(|l| *l == g.law) == Some(0) {
                    chart.draw_series(LineSeries::new(pts, style)).plot()?;
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(pts, 12, 6, style))
                        .plot()?;
                }
            }
        }
        draw_legend_strip(&legend, &entries)?;
        Ok(())
    }
}

impl LawsFigure<'_> {
    /// The laws (sorted) and the targets (in the order first met).
    fn laws_and_targets(&self) -> (Vec<GuidanceLaw>, Vec<&str>) {
        let d = self.data;
        let mut laws: Vec<GuidanceLaw> = d.law_groups.iter().map(|g| g.law).collect();
        laws.sort();
        laws.dedup();
        let mut targets: Vec<&str> = Vec::new();
        for g in &d.law_groups {
            if !targets.contains(&g.target.as_str()) {
                targets.push(&g.target);
            }
        }
        (laws, targets)
    }

    fn entries(&self) -> Vec<(Marker, String)> {
        let d = self.data;
        let (laws, targets) = self.laws_and_targets();
        d.law_groups
            .iter()
            .map(|g| {
                let t = targets.iter().position(|t| *t == g.target).unwrap_or(0);
                let first = laws.iter().position(|l| *l == g.law) == Some(0);
                let mut miss: Vec<f32> = g.miss_km.clone();
                miss.sort_by(f32::total_cmp);
                let median = miss.get(miss.len() / 2).copied().unwrap_or(f32::NAN);
                let st = group_style(t);
                let dash = if first {
                    Dash(None)
                } else {
                    Dash(Some((12, 6)))
                };
                (
                    if targets.len() > PALETTE.len() {
                        Marker::Point(st)
                    } else {
                        Marker::Stroke(st.colour, dash)
                    },
                    format!(
                        "{}, {}: {}, {} landed, median miss {:.2} km",
                        display_name(&g.vehicle),
                        g.target,
                        g.law,
                        g.miss_km.len(),
                        median
                    ),
                )
            })
            .collect()
    }
}
