//! Fonts, colours, names and small drawing helpers shared by the figures.

use crate::output::error::Result;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::PlotResult;

/// The embedded font's family (registered by `ensure_fonts`).
pub(crate) const FAMILY: &str = "sans-serif";

pub(crate) const TITLE_PX: u32 = 30;
pub(crate) const SUBTITLE_PX: u32 = 19;
pub(crate) const AXIS_DESC_PX: u32 = 23;
pub(crate) const TICK_PX: u32 = 19;
pub(crate) const LEGEND_PX: u32 = 18;
pub(crate) const NOTE_PX: u32 = 17;

pub fn font(px: u32) -> TextStyle<'static> {
    (FAMILY, px).into_font().color(&BLACK)
}

pub(crate) fn bold(px: u32) -> TextStyle<'static> {
    (FAMILY, px, FontStyle::Bold).into_font().color(&BLACK)
}

pub(crate) const GREY: RGBColor = RGBColor(140, 140, 140);
pub(crate) const LIGHT_GREY: RGBColor = RGBColor(225, 225, 225);
/// Marks the best survivable case.
pub(crate) const BEST: RGBColor = RGBColor(220, 20, 60);
/// Marks the paper's flown entry.
pub(crate) const PAPER: RGBColor = RGBColor(255, 0, 255);
/// Time-limit and failed cases.
pub(crate) const OTHER: RGBColor = RGBColor(230, 0, 0);

/// Eight colours told apart on white, from each other and from the black and greys the
/// figures use for targets, means and rings: Okabe–Ito's seven (yellow darkened to olive,
/// which white would swallow) and Tol's indigo. The colour-vision-deficiency-safe part is the
/// first seven.
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 0),
    RGBColor(51, 34, 136),
];

/// A point marker's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Circle,
    Triangle,
    Square,
    Diamond,
}

/// A line's dash pattern: (dash, gap) pixels, None for solid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Dash(pub Option<(u32, u32)>);

const SHAPES: [Shape; 4] = [
    Shape::Circle,
    Shape::Triangle,
    Shape::Square,
    Shape::Diamond,
];
const DASHES: [Dash; 4] = [
    Dash(None),
    Dash(Some((14, 6))),
    Dash(Some((3, 5))),
    Dash(Some((7, 4))),
];

/// Groups a figure can tell apart: every colour with every shape (points) and every dash
/// (lines). A figure with more groups draws the rest in [`GREY`] as one "more" entry.
pub(crate) const DISTINCT_GROUPS: usize = PALETTE.len() * SHAPES.len();

/// How group `i` of a figure is drawn: a colour, a point shape and a line dash, the colour
/// cycling fastest, so the first eight groups differ by colour alone and no two of the first
/// [`DISTINCT_GROUPS`] look the same.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct GroupStyle {
    pub colour: RGBColor,
    pub shape: Shape,
    pub dash: Dash,
}

pub fn group_style(i: usize) -> GroupStyle {
    if i >= DISTINCT_GROUPS {
        return GroupStyle {
            colour: GREY,
            shape: Shape::Circle,
            dash: Dash(None),
        };
    }
    GroupStyle {
        colour: PALETTE[i % PALETTE.len()],
        shape: SHAPES[i / PALETTE.len()],
        dash: DASHES[i / PALETTE.len()],
    }
}

impl Shape {
    /// The outline of a marker of radius `r` pixels about (0, 0) (none for a circle).
    pub(crate) fn vertices(self, r: i32) -> Vec<(i32, i32)> {
        match self {
            Shape::Circle => Vec::new(),
            Shape::Triangle => vec![(0, -r - 1), (r + 1, r), (-r - 1, r)],
            Shape::Square => vec![(-r, -r), (r, -r), (r, r), (-r, r)],
            Shape::Diamond => vec![(0, -r - 1), (r + 1, 0), (0, r + 1), (-r - 1, 0)],
        }
    }
}

/// Draws `points` (chart coordinates) as filled markers of `shape`, radius `r` pixels.
pub(crate) fn draw_points<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    points: impl IntoIterator<Item = (f64, f64)>,
    shape: Shape,
    r: i32,
    style: ShapeStyle,
) -> Result<()> {
    if shape == Shape::Circle {
        chart
            .draw_series(points.into_iter().map(|p| Circle::new(p, r, style)))
            .plot()?;
    } else {
        let v = shape.vertices(r);
        chart
            .draw_series(
                points
                    .into_iter()
                    .map(|p| EmptyElement::at(p) + Polygon::new(v.clone(), style)),
            )
            .plot()?;
    }
    Ok(())
}

/// Draws a line through `points` (chart coordinates) with `dash`.
pub(crate) fn draw_line<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    points: Vec<(f64, f64)>,
    dash: Dash,
    style: ShapeStyle,
) -> Result<()> {
    match dash.0 {
        None => chart.draw_series(LineSeries::new(points, style)).plot()?,
        Some((on, off)) => chart
            .draw_series(DashedLineSeries::new(points, on, off, style))
            .plot()?,
    };
    Ok(())
}

/// How a built-in vehicle is called in titles.
pub(crate) fn display_name(vehicle: &str) -> String {
    match vehicle {
        "sphere-cone-45" => "45° sphere-cone".into(),
        "sphere-cone-60" => "60° sphere-cone".into(),
        "truncated-sphere" => "truncated sphere".into(),
        other => other.into(),
    }
}

/// The paper's figure of a built-in vehicle's α–γ map.
pub(crate) fn paper_figure(vehicle: &str) -> Option<u32> {
    match vehicle {
        "sphere-cone-45" => Some(8),
        "sphere-cone-60" => Some(9),
        "truncated-sphere" => Some(10),
        _ => None,
    }
}

/// A signed number with a real minus sign.
pub fn signed(v: f64, decimals: usize) -> String {
    let s = format!("{:.*}", decimals, v.abs());
    if v < 0.0 && s.chars().any(|c| c.is_ascii_digit() && c != '0') {
        format!("−{s}")
    } else {
        s
    }
}

/// A continuous colour scale for TPS mass fraction: viridis, without its darkest end (which
/// would be hard to tell from the black of the cases over the g limit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ColourScale {
    pub lo: f64,
    pub hi: f64,
}

impl ColourScale {
    const START: f64 = 0.12;

    /// A scale covering `lo..=hi`, widened to multiples of a round step.
    pub fn covering(lo: f64, hi: f64) -> Self {
        let (lo, hi) = if hi - lo < 1e-9 {
            (lo - 0.5, hi + 0.5)
        } else {
            (lo, hi)
        };
        let step = nice_step((hi - lo) / 8.0) / 2.0;
        Self {
            lo: (lo / step).floor() * step,
            hi: (hi / step).ceil() * step,
        }
    }

    pub fn colour(&self, v: f64) -> RGBColor {
        let t = ((v - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0);
        ViridisRGB::get_color(Self::START + (1.0 - Self::START) * t)
    }
}

/// 1, 2 or 5 times a power of ten, at least `x`.
pub(crate) fn nice_step(x: f64) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * p >= x * (1.0 - 1e-9) {
            return m * p;
        }
    }
    10.0 * p
}

/// The font at `px` pixels, or smaller (down to 11) if `text` would not fit in `width` pixels:
/// a line too long for its figure is set smaller rather than cut at the edges.
pub(crate) fn fitting(text: &str, px: u32, width: i32) -> TextStyle<'static> {
    let mut px = px;
    while px > 11 && measure(text, &font(px)) > width {
        px -= 1;
    }
    font(px)
}

/// The height [`draw_title`] uses with 0, 1, 2, 3 subtitle lines.
pub(crate) const TITLE_HEAD_PX: [i32; 4] = [
    12 + TITLE_PX as i32 + 14,
    12 + TITLE_PX as i32 + 14 + (SUBTITLE_PX as i32 + 7),
    12 + TITLE_PX as i32 + 14 + 2 * (SUBTITLE_PX as i32 + 7),
    12 + TITLE_PX as i32 + 14 + 3 * (SUBTITLE_PX as i32 + 7),
];

/// Title (bold) and subtitle lines centred at the top of `area`; returns the height used.
pub(crate) fn draw_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    subtitles: &[String],
) -> Result<i32> {
    let (w, _) = area.dim_in_pixel();
    let centre = Pos::new(HPos::Center, VPos::Top);
    let mut px = TITLE_PX;
    while px > 16 && measure(title, &bold(px)) > w as i32 - 24 {
        px -= 1;
    }
    area.draw(&Text::new(
        title.to_string(),
        (w as i32 / 2, 12 + (TITLE_PX - px) as i32 / 2),
        bold(px).pos(centre),
    ))
    .plot()?;
    let mut y = 12 + TITLE_PX as i32 + 10;
    for s in subtitles {
        area.draw(&Text::new(
            s.clone(),
            (w as i32 / 2, y),
            fitting(s, SUBTITLE_PX, w as i32 - 24)
                .color(&RGBColor(60, 60, 60))
                .pos(centre),
        ))
        .plot()?;
        y += SUBTITLE_PX as i32 + 7;
    }
    Ok(y + 4)
}

/// A text box with a white background and a thin border, its top-left corner at `at`
/// (pixels of `area`), one line per element of `lines`.
pub(crate) fn draw_text_box<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    lines: &[String],
    style: &TextStyle<'_>,
    border: RGBColor,
) -> Result<()> {
    let (w, h) = text_box_size(area, lines, style)?;
    area.draw(&Rectangle::new(
        [at, (at.0 + w, at.1 + h)],
        WHITE.mix(0.92).filled(),
    ))
    .plot()?;
    area.draw(&Rectangle::new(
        [at, (at.0 + w, at.1 + h)],
        border.stroke_width(2),
    ))
    .plot()?;
    let line_h = style.font.get_size() as i32 + 6;
    for (i, line) in lines.iter().enumerate() {
        area.draw(&Text::new(
            line.clone(),
            (at.0 + 8, at.1 + 6 + i as i32 * line_h),
            style.clone(),
        ))
        .plot()?;
    }
    Ok(())
}

/// Size in pixels of [`draw_text_box`]'s box.
pub(crate) fn text_box_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lines: &[String],
    style: &TextStyle<'_>,
) -> Result<(i32, i32)> {
    let mut w = 0;
    for line in lines {
        let (lw, _) = area.estimate_text_size(line, style).plot()?;
        w = w.max(lw as i32);
    }
    let line_h = style.font.get_size() as i32 + 6;
    Ok((w + 16, lines.len() as i32 * line_h + 8))
}

/// A legend marker.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Marker {
    Filled(RGBColor),
    Hollow(RGBColor),
    Ring(RGBColor),
    Cross(RGBColor),
    /// Three dots from the colour scale.
    Gradient(ColourScale),
    Line(RGBColor, bool),
    Swatch(RGBColor),
    Triangle(RGBColor),
    /// A group's point marker (its shape in its colour).
    Point(GroupStyle),
    /// A line in a colour and dash.
    Stroke(RGBColor, Dash),
}

/// Draws a legend marker centred at `c` (pixels).
pub(crate) fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: (i32, i32),
    m: Marker,
) -> Result<()> {
    match m {
        Marker::Filled(col) => area.draw(&Circle::new(c, 6, col.filled())).plot()?,
        Marker::Hollow(col) => area.draw(&Circle::new(c, 6, col.stroke_width(2))).plot()?,
        Marker::Ring(col) => area.draw(&Circle::new(c, 9, col.stroke_width(3))).plot()?,
        Marker::Cross(col) => draw_cross(area, c, 7, col)?,
        Marker::Gradient(scale) => {
            for (i, f) in [0.0, 0.5, 1.0].into_iter().enumerate() {
                let v = scale.lo + f * (scale.hi - scale.lo);
                area.draw(&Circle::new(
                    (c.0 - 14 + 14 * i as i32, c.1),
                    6,
                    scale.colour(v).filled(),
                ))
                .plot()?;
            }
        }
        Marker::Line(col, dashed) => {
            if dashed {
                for k in 0..3 {
                    let x = c.0 - 16 + k * 12;
                    area.draw(&PathElement::new(
                        vec![(x, c.1), (x + 7, c.1)],
                        col.stroke_width(3),
                    ))
                    .plot()?;
                }
            } else {
                area.draw(&PathElement::new(
                    vec![(c.0 - 16, c.1), (c.0 + 16, c.1)],
                    col.stroke_width(3),
                ))
                .plot()?;
            }
        }
        Marker::Triangle(col) => area.draw(&TriangleMarker::new(c, 7, col.filled())).plot()?,
        Marker::Point(g) => {
            if g.shape == Shape::Circle {
                area.draw(&Circle::new(c, 7, g.colour.filled())).plot()?;
            } else {
                let v = g
                    .shape
                    .vertices(7)
                    .into_iter()
                    .map(|(x, y)| (c.0 + x, c.1 + y));
                area.draw(&Polygon::new(v.collect::<Vec<_>>(), g.colour.filled()))
                    .plot()?;
            }
        }
        Marker::Stroke(col, dash) => {
            let (x0, x1) = (c.0 - 18, c.0 + 18);
            match dash.0 {
                None => area
                    .draw(&PathElement::new(
                        vec![(x0, c.1), (x1, c.1)],
                        col.stroke_width(3),
                    ))
                    .plot()?,
                Some((on, off)) => {
                    let mut x = x0;
                    while x < x1 {
                        let e = (x + on as i32).min(x1);
                        area.draw(&PathElement::new(
                            vec![(x, c.1), (e, c.1)],
                            col.stroke_width(3),
                        ))
                        .plot()?;
                        x = e + off as i32;
                    }
                }
            }
        }

        Marker::Swatch(col) => area
            .draw(&Rectangle::new(
                [(c.0 - 12, c.1 - 7), (c.0 + 12, c.1 + 7)],
                col.filled(),
            ))
            .plot()?,
    }
    Ok(())
}

/// An "×" of half-size `r` pixels.
pub(crate) fn draw_cross<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: (i32, i32),
    r: i32,
    col: RGBColor,
) -> Result<()> {
    let s = col.stroke_width(3);
    area.draw(&PathElement::new(
        vec![(c.0 - r, c.1 - r), (c.0 + r, c.1 + r)],
        s,
    ))
    .plot()?;
    area.draw(&PathElement::new(
        vec![(c.0 - r, c.1 + r), (c.0 + r, c.1 - r)],
        s,
    ))
    .plot()?;
    Ok(())
}

/// Width in pixels of `text` in the embedded font at `style` (no drawing area needed, so a
/// figure can size itself before it draws).
pub fn measure(text: &str, style: &TextStyle<'_>) -> i32 {
    style.font.box_size(text).map_or(0, |(w, _)| w as i32)
}

const LEGEND_MARKER_W: i32 = 44;
const LEGEND_GAP: i32 = 30;
/// Height of one legend row, and the strip's padding above and below its rows.
pub(crate) const LEGEND_ROW_PX: i32 = LEGEND_PX as i32 + 14;
const LEGEND_PAD_PX: i32 = 2;

/// A legend's layout on a strip: the rows of entry indices, and the column width of the
/// first `aligned` rows when those are set in aligned columns (the rest are centred rows).
pub(crate) struct LegendLayout {
    pub rows: Vec<Vec<usize>>,
    pub column_px: Option<i32>,
    pub aligned: usize,
}

/// How a legend of `entries` is set on a strip `width` pixels wide: one centred row when it
/// fits; else the entries in aligned columns as wide as the widest, as many as fit, filled
/// row by row, except the trailing short ones (the key to line styles and markers, at most
/// half a column wide), which follow in centred rows.
pub(crate) fn legend_layout(width: u32, entries: &[(Marker, String)]) -> LegendLayout {
    let widths = legend_widths(entries);
    let room = width as i32 - 20;
    let total: i32 = widths.iter().sum::<i32>() + LEGEND_GAP * (widths.len() as i32 - 1);
    if total <= room || entries.len() <= 1 {
        return LegendLayout {
            rows: vec![(0..entries.len()).collect()],
            column_px: None,
            aligned: 0,
        };
    }
    let widest = widths.iter().copied().max().unwrap_or(0);
    let long = widths
        .iter()
        .rposition(|&w| 2 * w > widest)
        .map_or(entries.len(), |i| i + 1);
    let col = widths[..long].iter().copied().max().unwrap_or(0);
    let columns = ((room + LEGEND_GAP) / (col + LEGEND_GAP)).max(1) as usize;
    let mut rows: Vec<Vec<usize>> = (0..long)
        .collect::<Vec<_>>()
        .chunks(columns)
        .map(<[usize]>::to_vec)
        .collect();
    let aligned = rows.len();
    // The short ones, greedily.
    let mut row_w = 0;
    for (i, &w) in widths.iter().enumerate().skip(long) {
        if rows.len() == aligned || row_w + LEGEND_GAP + w > room {
            rows.push(vec![i]);
            row_w = w;
        } else {
            rows.last_mut().expect("pushed").push(i);
            row_w += LEGEND_GAP + w;
        }
    }
    LegendLayout {
        rows,
        column_px: Some(col),
        aligned,
    }
}

fn legend_widths(entries: &[(Marker, String)]) -> Vec<i32> {
    let style = font(LEGEND_PX);
    entries
        .iter()
        .map(|(_, t)| LEGEND_MARKER_W + measure(t, &style))
        .collect()
}

/// The rows (entry indices) a legend of `entries` takes on a strip `width` pixels wide.
pub(crate) fn legend_rows(width: u32, entries: &[(Marker, String)]) -> Vec<Vec<usize>> {
    legend_layout(width, entries).rows
}

/// The height a legend strip of `entries` needs on a figure `width` pixels wide.
pub(crate) fn legend_height(width: u32, entries: &[(Marker, String)]) -> u32 {
    (legend_rows(width, entries).len() as i32 * LEGEND_ROW_PX + 2 * LEGEND_PAD_PX) as u32
}

/// A row of legend entries centred in `area` (a strip), wrapping onto more rows when they do
/// not fit ([`legend_rows`]; size the strip with [`legend_height`]).
pub(crate) fn draw_legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(Marker, String)],
) -> Result<()> {
    let style = font(LEGEND_PX);
    let (w, h) = area.dim_in_pixel();
    let layout = legend_layout(w, entries);
    let natural = legend_widths(entries);
    let rows = layout.rows;
    let width_in = |r: usize, i: usize| match layout.column_px {
        Some(c) if r < layout.aligned => c,
        _ => natural[i],
    };
    let row_w = |r: usize| {
        rows[r].iter().map(|&i| width_in(r, i)).sum::<i32>()
            + LEGEND_GAP * (rows[r].len() as i32 - 1)
    };
    let top = ((h as i32 - LEGEND_ROW_PX * rows.len() as i32) / 2).max(0);
    // Aligned columns are centred as one block.
    let block = (0..layout.aligned).map(row_w).max().unwrap_or(0);
    for (r, row) in rows.iter().enumerate() {
        let mut x = if r < layout.aligned {
            ((w as i32 - block) / 2).max(0)
        } else {
            ((w as i32 - row_w(r)) / 2).max(0)
        };
        let y = top + r as i32 * LEGEND_ROW_PX + LEGEND_ROW_PX / 2;
        for &i in row {
            draw_marker(area, (x + 18, y), entries[i].0)?;
            area.draw(&Text::new(
                entries[i].1.clone(),
                (x + LEGEND_MARKER_W, y),
                style.pos(Pos::new(HPos::Left, VPos::Center)),
            ))
            .plot()?;
            x += width_in(r, i) + LEGEND_GAP;
        }
    }
    Ok(())
}

/// A vertical colour bar for `scale` in `area`, its bar spanning pixels `top..bottom` of
/// the area (to line up with a neighbouring plot), labelled `label`.
pub(crate) fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: ColourScale,
    label: &str,
    top: u32,
    bottom: u32,
) -> Result<()> {
    let (_, h) = area.dim_in_pixel();
    let mut chart = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(h.saturating_sub(bottom))
        .margin_left(8)
        .margin_right(4)
        .set_label_area_size(LabelAreaPosition::Right, 100)
        .build_cartesian_2d(0.0..1.0, scale.lo..scale.hi)
        .plot()?;
    let n = 256;
    let dv = (scale.hi - scale.lo) / n as f64;
    chart
        .draw_series((0..n).map(|i| {
            let v0 = scale.lo + i as f64 * dv;
            Rectangle::new(
                [(0.0, v0), (1.0, v0 + dv * 1.02)],
                scale.colour(v0 + 0.5 * dv).filled(),
            )
        }))
        .plot()?;
    let step = nice_step((scale.hi - scale.lo) / 10.0);
    let decimals = if step >= 1.0 {
        0
    } else if step >= 0.1 {
        1
    } else {
        2
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(((scale.hi - scale.lo) / step).round() as usize + 1)
        .y_label_formatter(&|v| format!("{v:.decimals$}"))
        .y_label_style(font(TICK_PX))
        .y_desc(label)
        .axis_desc_style(font(AXIS_DESC_PX))
        .draw()
        .plot()?;
    chart
        .plotting_area()
        .draw(&Rectangle::new(
            [(0.0, scale.lo), (1.0, scale.hi)],
            BLACK.stroke_width(1),
        ))
        .plot()?;
    Ok(())
}

/// Ranges `x`, `y` widened (never narrowed) about their centres so that a length spans as
/// many pixels along x as along y on a plot area of `plot_px` (width, height) pixels, one unit
/// of x being `x_unit` units of y: circles then look like circles.
pub(crate) fn equal_scales(
    x: (f64, f64),
    y: (f64, f64),
    x_unit: f64,
    plot_px: (f64, f64),
) -> ((f64, f64), (f64, f64)) {
    let (ux, uy) = ((x.1 - x.0) * x_unit / plot_px.0, (y.1 - y.0) / plot_px.1);
    let widen = |(a, b): (f64, f64), f: f64| {
        let (c, half) = (0.5 * (a + b), 0.5 * (b - a) * f);
        (c - half, c + half)
    };
    if ux > uy {
        (x, widen(y, ux / uy))
    } else {
        (widen(x, uy / ux), y)
    }
}

/// Longitude and latitude ranges on [`equal_scales`] in kilometres at the map's
/// mid-latitude (ellipses then look like ellipses), latitude kept within ±90°.
pub(crate) fn equal_km_scales(
    lon: (f64, f64),
    lat: (f64, f64),
    plot_px: (f64, f64),
) -> ((f64, f64), (f64, f64)) {
    // km per degree east over km per degree north (sphere), kept away from 0 so that a polar
    // map stays finite.
    let mid = (0.5 * (lat.0 + lat.1)).clamp(-89.0, 89.0);
    let (lon, lat) = equal_scales(lon, lat, mid.to_radians().cos().max(1e-3), plot_px);
    (lon, (lat.0.max(-90.0), lat.1.min(90.0)))
}

/// Tick decimals for an axis spanning `span` units with about nine ticks: as many as the
/// tick step needs (a step of 2 gets none, 0.05 two).
pub(crate) fn tick_decimals(span: f64) -> usize {
    let step = nice_step((span / 9.0).max(1e-12));
    if step >= 1.0 {
        0
    } else {
        (-step.log10() - 1e-9).ceil().min(6.0) as usize
    }
}

pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Layout of one panel: its title strip, margins and label areas, in pixels.
pub(crate) const PANEL_TITLE_PX: u32 = 36;
pub(crate) const MARGIN_PX: u32 = 14;
pub(crate) const X_LABEL_PX: u32 = 62;
pub(crate) const Y_LABEL_PX: u32 = 92;

/// Pixels of the plotting area of a panel drawn on an area of `dim`.
pub(crate) fn plot_px(dim: (u32, u32)) -> (f64, f64) {
    (
        f64::from(dim.0.saturating_sub(2 * MARGIN_PX + Y_LABEL_PX).max(1)),
        f64::from(
            dim.1
                .saturating_sub(PANEL_TITLE_PX + 2 * MARGIN_PX + X_LABEL_PX)
                .max(1),
        ),
    )
}

/// A panel in the campaign figures' style: a bold title, light major grid only, readable
/// ticks with true minus signs.
pub fn panel<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    (x, y): ((f64, f64), (f64, f64)),
    (x_desc, y_desc): (&str, &str),
    x_ticks: &dyn Fn(f64) -> String,
) -> Result<Chart<'a, DB>> {
    let (w, _) = area.dim_in_pixel();
    area.draw(&Text::new(
        title.to_string(),
        (w as i32 / 2, 6),
        bold(AXIS_DESC_PX).pos(Pos::new(HPos::Center, VPos::Top)),
    ))
    .plot()?;
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN_PX)
        .margin_top(PANEL_TITLE_PX + MARGIN_PX)
        .x_label_area_size(X_LABEL_PX)
        .y_label_area_size(Y_LABEL_PX)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .plot()?;
    let dy = tick_decimals(y.1 - y.0);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .axis_desc_style(font(AXIS_DESC_PX))
        .label_style(font(TICK_PX))
        .x_labels(9)
        .y_labels(9)
        .x_label_formatter(&|v| x_ticks(*v))
        .y_label_formatter(&|v| signed(*v, dy))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(LIGHT_GREY)
        .draw()
        .plot()?;
    Ok(chart)
}

pub(crate) fn signed_ticks(span: f64) -> impl Fn(f64) -> String {
    let d = tick_decimals(span);
    move |v| signed(v, d)
}

/// The range of the finite values, padded by `pad` of its span on both sides.
pub fn padded(values: impl IntoIterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return (-1.0, 1.0);
    }
    let s = (hi - lo).max(1e-9 * lo.abs().max(1.0));
    (lo - pad * s, hi + pad * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(0.3), 0.5);
        assert_eq!(nice_step(1.0), 1.0);
        assert_eq!(nice_step(1.2), 2.0);
        assert_eq!(nice_step(37.0), 50.0);
        assert_eq!(nice_step(0.07), 0.1);
    }

    #[test]
    fn colour_scale_covers_and_is_monotone_in_lightness() {
        let s = ColourScale::covering(10.87, 14.47);
        assert!(s.lo <= 10.87 && s.hi >= 14.47);
        assert!(s.hi - s.lo < 5.0);
        let lum = |c: RGBColor| 0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64;
        let mut last = -1.0;
        for i in 0..=20 {
            let l = lum(s.colour(s.lo + (s.hi - s.lo) * i as f64 / 20.0));
            assert!(l >= last - 1.0, "viridis gets lighter");
            last = l;
        }
        // The darkest colour used is clearly not black.
        assert!(lum(s.colour(s.lo)) > 40.0);
    }

    #[test]
    fn signs() {
        assert_eq!(signed(-3.52, 2), "−3.52");
        assert_eq!(signed(0.5, 1), "0.5");
        assert_eq!(signed(-0.001, 2), "0.00");
    }

    #[test]
    fn a_km_east_and_a_km_north_span_the_same_pixels() {
        // At 60° N a degree of longitude is half a degree of latitude (cos 60° = ½).
        for (lon, lat, px) in [
            ((10.0, 12.0), (59.0, 61.0), (800.0, 600.0)),
            ((10.0, 30.0), (59.5, 60.5), (800.0, 600.0)),
            ((-1.0, 1.0), (-0.2, 0.2), (1000.0, 500.0)),
        ] {
            let (x, y) = equal_km_scales(lon, lat, px);
            let mid = (0.5 * (y.0 + y.1)).to_radians().cos();
            let east = (x.1 - x.0) * mid / px.0;
            let north = (y.1 - y.0) / px.1;
            assert!(
                (east / north - 1.0).abs() < 1e-12,
                "{lon:?} {lat:?}: {east} vs {north}"
            );
            // Widened, never narrowed.
            assert!(x.0 <= lon.0 && x.1 >= lon.1 && y.0 <= lat.0 && y.1 >= lat.1);
        }
    }

    #[test]
    fn groups_are_told_apart() {
        // The first eight by colour alone: every pair of palette colours at least 60 apart
        // in RGB, and as far from the black of targets and means and the greys of rings.
        let d = |a: RGBColor, b: RGBColor| {
            let f = |x: u8, y: u8| (f64::from(x) - f64::from(y)).powi(2);
            (f(a.0, b.0) + f(a.1, b.1) + f(a.2, b.2)).sqrt()
        };
        for (i, &a) in PALETTE.iter().enumerate() {
            for &b in &PALETTE[..i] {
                assert!(d(a, b) > 60.0, "{a:?} and {b:?}: {}", d(a, b));
            }
            for other in [BLACK, GREY, LIGHT_GREY, WHITE] {
                assert!(d(a, other) > 60.0, "{a:?} and {other:?}");
            }
        }
        // Every style of the first DISTINCT_GROUPS differs from every other; past them, grey.
        for i in 0..DISTINCT_GROUPS {
            for j in 0..i {
                let (a, b) = (group_style(i), group_style(j));
                assert!(a.colour != b.colour || (a.shape != b.shape && a.dash != b.dash));
            }
        }
        assert_eq!(group_style(DISTINCT_GROUPS).colour, GREY);
    }

    #[test]
    fn a_legend_takes_the_rows_its_entries_need() {
        crate::output::fonts::ensure_fonts();
        let long = |i: usize| {
            (
                Marker::Point(group_style(i)),
                format!(
                    "downrange {}000 km: 125 landed; within 1/2/5 km: 99.2/99.6/100.0 %",
                    i + 2
                ),
            )
        };
        let entries: Vec<(Marker, String)> = (0..8).map(long).collect();
        let w = 1100;
        let layout = legend_layout(w, &entries);
        // Every entry placed once, no row wider than the strip.
        let mut placed: Vec<usize> = layout.rows.iter().flatten().copied().collect();
        placed.sort_unstable();
        assert_eq!(placed, (0..8).collect::<Vec<_>>());
        let col = layout.column_px.expect("too long for one row: columns");
        for row in &layout.rows {
            let width = row.len() as i32 * col + LEGEND_GAP * (row.len() as i32 - 1);
            assert!(width <= w as i32 - 20, "{width}");
        }
        // The strip is as tall as its rows.
        assert_eq!(
            legend_height(w, &entries) as i32,
            layout.rows.len() as i32 * LEGEND_ROW_PX + 2 * LEGEND_PAD_PX
        );
        // A short legend is one row.
        let short = vec![(Marker::Cross(BLACK), "target".to_string())];
        assert_eq!(legend_rows(w, &short), vec![vec![0]]);
    }

    #[test]
    fn tick_decimals_follow_the_step() {
        // About nine ticks over 16 units: a step of 2, whole numbers; over 4: 0.5, one
        // decimal; over 0.2: 0.05 (the 1-2-5 step above 0.2 / 9), two decimals.
        assert_eq!(tick_decimals(16.0), 0);
        assert_eq!(tick_decimals(500.0), 0);
        assert_eq!(tick_decimals(4.0), 1);
        assert_eq!(tick_decimals(0.2), 2);
    }
}
