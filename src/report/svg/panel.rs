//! A plotting panel: a framed area with two scaled axes, ticks, tick labels, axis labels and a
//! title, drawn by plotters (its mesh, tick labels and axis descriptions); [`Chart`] draws data
//! in it.

use super::axis::{Scale, Tick};
use super::canvas::{font, rgb, text, Anchor, Area, DrawError, INK};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::prelude::*;
use std::ops::Range;

/// Font size of tick labels (px).
pub const TICK_FONT: f64 = 13.0;
/// Font size of axis labels and titles (px).
pub const LABEL_FONT: f64 = 15.0;
/// Colour of the light grid at the major ticks.
const GRID: &str = "#e4e4e4";
/// Least width left of the frame for the tick labels and the vertical axis label (px).
const Y_LABEL_AREA: f64 = 64.0;
/// Average glyph width of a tick label, as a fraction of its font size.
const GLYPH: f64 = 0.6;
/// Height below the frame for the tick labels and the horizontal axis label (px).
const X_LABEL_AREA: f64 = 46.0;
/// Length of a tick mark, drawn outside the frame (px).
const TICK_LEN: i32 = 6;

/// The frame of a panel (px): left, top, width, height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Left edge (px).
    pub x: f64,
    /// Top edge (px).
    pub y: f64,
    /// Width (px).
    pub w: f64,
    /// Height (px).
    pub h: f64,
}

impl Frame {
    /// The frame of panel `k` (from 0) of a row of panels of plot area `w` x `h` (px), each
    /// with `left` and `right` margins, their tops at `top`.
    pub fn in_row(k: usize, (left, right): (f64, f64), top: f64, (w, h): (f64, f64)) -> Frame {
        Frame {
            x: left + k as f64 * (left + w + right),
            y: top,
            w,
            h,
        }
    }
}

/// A panel: where it is, how its axes scale, and what they are called (with units).
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Position and size.
    pub frame: Frame,
    /// Horizontal scale.
    pub x: Scale,
    /// Vertical scale.
    pub y: Scale,
    /// Horizontal axis label, with its unit.
    pub x_label: String,
    /// Vertical axis label, with its unit.
    pub y_label: String,
    /// Title above the panel.
    pub title: String,
}

/// An axis linear in axis units ([`Scale::to_axis`]) whose key points (grid lines and tick
/// labels) are the ticks [`super::axis`] chose: plotters' own f64 axis picks its own, and its
/// `WithKeyPoints` over that one has no label formatter for the mesh.
#[derive(Debug, Clone)]
pub(super) struct TickedAxis {
    /// The axis range (axis units).
    range: Range<f64>,
    /// The ticks (axis units).
    ticks: Vec<f64>,
}

impl Ranged for TickedAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, (from, to): (i32, i32)) -> i32 {
        let fraction = (value - self.range.start) / (self.range.end - self.range.start);
        let px = from as f64 + fraction * (to - from) as f64;
        px.round().clamp(i32::MIN as f64, i32::MAX as f64) as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        match hint.weight().allow_light_points() {
            true => Vec::new(),
            false => self.ticks.clone(),
        }
    }

    fn range(&self) -> Range<f64> {
        self.range.clone()
    }
}

/// The coordinates of every panel, whatever its scales.
pub(super) type Coords = Cartesian2d<TickedAxis, TickedAxis>;

/// A panel drawn on a canvas, ready for data ([`super::series`] draws in it).
pub struct Chart<'c, 'a> {
    /// plotters' chart of the panel.
    pub(super) context: ChartContext<'c, SVGBackend<'a>, Coords>,
    /// The panel.
    pub(super) panel: Panel,
}

impl Panel {
    /// The position of data point (x, y) in axis units; None if either value cannot be placed
    /// (non-finite, or not positive on a log axis).
    pub fn to_axis(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        Some((self.x.to_axis(x)?, self.y.to_axis(y)?))
    }

    /// Whether a point in axis units lies within the frame (with a little slack).
    pub fn inside(&self, (x, y): (f64, f64)) -> bool {
        let within = |scale: &Scale, v: f64| {
            let (lo, hi) = scale.axis_range();
            let slack = 1e-6 * (hi - lo).abs();
            (lo.min(hi) - slack..=lo.max(hi) + slack).contains(&v)
        };
        within(&self.x, x) && within(&self.y, y)
    }

    /// Draws grid, frame, ticks, tick labels, axis labels and title on `root`, the figure's
    /// canvas, and returns the chart to draw data in.
    pub fn draw<'c, 'a>(&self, root: &'c Area<'a>) -> Result<Chart<'c, 'a>, DrawError> {
        self.draw_with(root, &self.x.ticks(8))
    }

    /// [`Panel::draw`] with the horizontal ticks given (named categories, or a point labelled
    /// in words such as the full cell).
    pub fn draw_with<'c, 'a>(
        &self,
        root: &'c Area<'a>,
        x_ticks: &[Tick],
    ) -> Result<Chart<'c, 'a>, DrawError> {
        let f = self.frame;
        let (width, height) = root.dim_in_pixel();
        let x_ticks = axis_ticks(&self.x, x_ticks);
        let y_ticks = axis_ticks(&self.y, &self.y.ticks(6));
        let ((x_lo, x_hi), (y_lo, y_hi)) = (self.x.axis_range(), self.y.axis_range());
        let y_area = y_label_area(&y_ticks, f.x);
        let mut context = ChartBuilder::on(root)
            .margin_left((f.x - y_area).max(0.0) as u32)
            .margin_top(f.y.max(0.0) as u32)
            .margin_right((width as f64 - f.x - f.w).max(0.0) as u32)
            .margin_bottom((height as f64 - f.y - f.h - X_LABEL_AREA).max(0.0) as u32)
            .x_label_area_size(X_LABEL_AREA as u32)
            .y_label_area_size(y_area as u32)
            .build_cartesian_2d(
                TickedAxis {
                    range: x_lo..x_hi,
                    ticks: x_ticks.iter().map(|t| t.0).collect(),
                },
                TickedAxis {
                    range: y_lo..y_hi,
                    ticks: y_ticks.iter().map(|t| t.0).collect(),
                },
            )?;
        let x_text = |v: &f64| label_at(&x_ticks, *v);
        let y_text = |v: &f64| label_at(&y_ticks, *v);
        context
            .configure_mesh()
            .x_label_formatter(&x_text)
            .y_label_formatter(&y_text)
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(font(TICK_FONT, INK))
            .axis_desc_style(font(LABEL_FONT, INK))
            .bold_line_style(rgb(GRID).stroke_width(1))
            .light_line_style(TRANSPARENT)
            .axis_style(rgb(INK).stroke_width(1))
            .set_all_tick_mark_size(TICK_LEN)
            .draw()?;
        context.plotting_area().draw(&Rectangle::new(
            [(x_lo, y_lo), (x_hi, y_hi)],
            rgb(INK).stroke_width(1),
        ))?;
        text(
            root,
            (f.x + f.w / 2.0, f.y - 8.0),
            LABEL_FONT,
            Anchor::Middle,
            &self.title,
        )?;
        Ok(Chart {
            context,
            panel: self.clone(),
        })
    }
}

/// The width left of the frame (px) that the longest tick label, a gap and the rotated axis
/// label need, at least [`Y_LABEL_AREA`], at most the margin `room` the figure left.
fn y_label_area(ticks: &[(f64, String)], room: f64) -> f64 {
    let longest = ticks.iter().map(|t| t.1.chars().count()).max().unwrap_or(0);
    let need = GLYPH * TICK_FONT * longest as f64 + 14.0 + 1.4 * LABEL_FONT;
    need.max(Y_LABEL_AREA).min(room)
}

/// The ticks on the axis in axis units, with their labels as drawn.
fn axis_ticks(scale: &Scale, ticks: &[Tick]) -> Vec<(f64, String)> {
    ticks
        .iter()
        .filter_map(|t| Some((scale.to_axis(t.value)?, t.label())))
        .collect()
}

/// The label of the tick at `value` (axis units), empty if none is there.
fn label_at(ticks: &[(f64, String)], value: f64) -> String {
    ticks
        .iter()
        .find(|(v, _)| (v - value).abs() <= 1e-9 * v.abs().max(1.0))
        .map_or(String::new(), |(_, text)| text.clone())
}
