//! A plotting panel: a framed area with two scaled axes, ticks, tick labels and axis labels,
//! mapping data coordinates to pixels.

use super::axis::{Scale, Tick};
use super::doc::{Anchor, Label, Stroke, Svg};

/// Font size of tick labels (px).
pub const TICK_FONT: f64 = 13.0;
/// Font size of axis labels and titles (px).
pub const LABEL_FONT: f64 = 15.0;
/// Length of a tick mark (px).
const TICK_LEN: f64 = 6.0;
/// Colour of the frame, ticks and labels.
const INK: &str = "#222222";
/// Colour of the light grid at the major ticks.
const GRID: &str = "#e4e4e4";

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

impl Panel {
    /// The pixel position of data point (x, y); None if either value cannot be placed
    /// (non-finite, or not positive on a log axis).
    pub fn to_px(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        let fx = self.x.fraction(x)?;
        let fy = self.y.fraction(y)?;
        let f = &self.frame;
        Some((f.x + fx * f.w, f.y + (1.0 - fy) * f.h))
    }

    /// Whether a pixel position lies within the frame (with half a pixel of slack).
    pub fn inside(&self, (x, y): (f64, f64)) -> bool {
        let f = &self.frame;
        (f.x - 0.5..=f.x + f.w + 0.5).contains(&x) && (f.y - 0.5..=f.y + f.h + 0.5).contains(&y)
    }

    /// Draws grid, frame, ticks, tick labels, axis labels and title.
    pub fn draw_axes(&self, svg: &mut Svg) {
        self.draw_axes_with(svg, &self.x.ticks(8));
    }

    /// [`Panel::draw_axes`] with the horizontal ticks given (named categories, or a point
    /// labelled in words such as the full cell).
    pub fn draw_axes_with(&self, svg: &mut Svg, x_ticks: &[Tick]) {
        let f = self.frame;
        let x_ticks = x_ticks.to_vec();
        let y_ticks = self.y.ticks(6);
        self.draw_grid(svg, &x_ticks, &y_ticks);
        svg.rect(f.x, f.y, f.w, f.h, "none", Some(INK));
        self.draw_x_ticks(svg, &x_ticks);
        self.draw_y_ticks(svg, &y_ticks);
        let mid_x = f.x + f.w / 2.0;
        svg.text(
            (mid_x, f.y + f.h + 2.6 * TICK_FONT + 6.0),
            LABEL_FONT,
            Anchor::Middle,
            &Label::new(&self.x_label, "axis-label"),
        );
        let mut y_label = Label::new(&self.y_label, "axis-label");
        y_label.rotate = -90.0;
        svg.text(
            (f.x - 4.2 * TICK_FONT, f.y + f.h / 2.0),
            LABEL_FONT,
            Anchor::Middle,
            &y_label,
        );
        svg.text(
            (mid_x, f.y - 10.0),
            LABEL_FONT,
            Anchor::Middle,
            &Label::new(&self.title, "title"),
        );
    }

    fn draw_grid(&self, svg: &mut Svg, x_ticks: &[Tick], y_ticks: &[Tick]) {
        let f = self.frame;
        let grid = Stroke {
            colour: GRID,
            width: 1.0,
            dashed: false,
        };
        for t in x_ticks {
            if let Some((x, _)) = self.to_px(t.value, self.y_start()) {
                svg.line((x, f.y), (x, f.y + f.h), &grid);
            }
        }
        for t in y_ticks {
            if let Some((_, y)) = self.to_px(self.x_start(), t.value) {
                svg.line((f.x, y), (f.x + f.w, y), &grid);
            }
        }
    }

    fn draw_x_ticks(&self, svg: &mut Svg, ticks: &[Tick]) {
        let bottom = self.frame.y + self.frame.h;
        for t in ticks {
            let Some((x, _)) = self.to_px(t.value, self.y_start()) else {
                continue;
            };
            svg.line((x, bottom), (x, bottom - TICK_LEN), &ink());
            svg.text(
                (x, bottom + TICK_FONT + 5.0),
                TICK_FONT,
                Anchor::Middle,
                &tick_label(t, "tick-x"),
            );
        }
    }

    fn draw_y_ticks(&self, svg: &mut Svg, ticks: &[Tick]) {
        let left = self.frame.x;
        for t in ticks {
            let Some((_, y)) = self.to_px(self.x_start(), t.value) else {
                continue;
            };
            svg.line((left, y), (left + TICK_LEN, y), &ink());
            svg.text(
                (left - 5.0, y + 0.35 * TICK_FONT),
                TICK_FONT,
                Anchor::End,
                &tick_label(t, "tick-y"),
            );
        }
    }

    /// A data value at the start of the horizontal axis.
    fn x_start(&self) -> f64 {
        start_value(&self.x)
    }

    /// A data value at the start of the vertical axis.
    fn y_start(&self) -> f64 {
        start_value(&self.y)
    }
}

fn start_value(scale: &Scale) -> f64 {
    match *scale {
        Scale::Linear { lo, .. } => lo,
        Scale::Log { lo_decade, .. } => 10f64.powi(lo_decade),
    }
}

fn tick_label(t: &Tick, class: &'static str) -> Label {
    let mut label = Label::new(&t.text, class);
    label.superscript = t.exponent.clone();
    label
}

/// The stroke of frame and ticks.
fn ink() -> Stroke<'static> {
    Stroke {
        colour: INK,
        width: 1.0,
        dashed: false,
    }
}
