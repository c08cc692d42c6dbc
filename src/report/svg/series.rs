//! Data drawn in a panel, in data units: lines (with gaps where a point cannot be shown),
//! markers, dots, vertical error bars and reference lines, all plotters elements.
//!
//! What plotters does not do and this module does: a line through a point that cannot be
//! placed (a zero on a log axis, a NaN) or that lies outside the panel is cut into pieces there,
//! so a gap shows as a gap (plotters would join across it, or draw outside the frame); a piece
//! of one point is drawn as a dot; an open marker (white inside) is a filled shape under an
//! outline, since plotters' polygons are filled only; an error bar is clipped to the frame.

use super::canvas::{rgb, DrawError, Stroke};
use super::panel::Chart;
use plotters::element::{Drawable, ErrorBar, PointCollection};
use plotters::prelude::*;
use plotters_backend::{BackendCoord, DrawingErrorKind};

/// Half-width of an error bar's cap (px).
const CAP: u32 = 7;
/// Radius of a marker (px).
const MARKER: f64 = 4.5;
/// Dash and gap of a dashed line (px).
const DASH: (u32, u32) = (6, 4);

/// The shape of a data marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A circle (the paper's upper-layer symbol).
    Circle,
    /// An upward triangle (the paper's lower-layer symbol).
    Triangle,
    /// A square.
    Square,
    /// A diamond (a square on its corner).
    Diamond,
}

/// A data marker as one plotters element: a `shape` in `colour`, `filled` or open (white
/// inside), centred at its point. One element rather than plotters' composed ones, which carry
/// the backend's type and so cannot be kept in a legend.
#[derive(Debug, Clone)]
pub struct Marker<C> {
    /// Where it is (data or pixel coordinates).
    pub at: C,
    /// Its shape.
    pub shape: Shape,
    /// Its colour, `#rrggbb`.
    pub colour: String,
    /// Filled rather than open.
    pub filled: bool,
}

impl<'a, C: 'a> PointCollection<'a, C> for &'a Marker<C> {
    type Point = &'a C;
    type IntoIter = std::iter::Once<&'a C>;

    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<C, DB: DrawingBackend> Drawable<DB> for Marker<C> {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut points: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = points.next() else {
            return Ok(());
        };
        let ink = rgb(&self.colour);
        let inside = if self.filled { ink } else { WHITE };
        let corners: Vec<BackendCoord> = corners(self.shape)
            .iter()
            .map(|(dx, dy)| (x + dx.round() as i32, y + dy.round() as i32))
            .collect();
        if corners.is_empty() {
            let r = MARKER.round() as u32;
            backend.draw_circle((x, y), r, &inside.filled(), true)?;
            return backend.draw_circle((x, y), r, &ink.stroke_width(2), false);
        }
        backend.fill_polygon(corners.clone(), &inside.filled())?;
        let outline = corners.iter().chain(corners.first()).copied();
        backend.draw_path(outline, &ink.stroke_width(2))
    }
}

/// The corners of a shape around its centre (px); none for a circle.
fn corners(shape: Shape) -> Vec<(f64, f64)> {
    let r = MARKER;
    match shape {
        Shape::Circle => Vec::new(),
        Shape::Triangle => vec![(0.0, -1.2 * r), (1.1 * r, 0.75 * r), (-1.1 * r, 0.75 * r)],
        Shape::Square => vec![(-r, -r), (r, -r), (r, r), (-r, r)],
        Shape::Diamond => vec![
            (0.0, -1.3 * r),
            (1.3 * r, 0.0),
            (0.0, 1.3 * r),
            (-1.3 * r, 0.0),
        ],
    }
}

impl Chart<'_, '_> {
    /// A line through `points` (data units), cut where a point cannot be placed or lies
    /// outside the panel; a lone point of a piece is a dot.
    pub fn line(&mut self, points: &[(f64, f64)], stroke: &Stroke) -> Result<(), DrawError> {
        for piece in self.pieces(points) {
            self.draw_piece(piece, stroke)?;
        }
        Ok(())
    }

    /// One piece of a line, in axis units.
    fn draw_piece(&mut self, piece: Vec<(f64, f64)>, stroke: &Stroke) -> Result<(), DrawError> {
        match piece.as_slice() {
            [one] => {
                let radius = (stroke.width.max(1.5)).round().max(1.0) as i32;
                let dot = Circle::new(*one, radius, rgb(stroke.colour).filled());
                self.context.plotting_area().draw(&dot)
            }
            _ if stroke.dashed => self
                .context
                .draw_series(DashedLineSeries::new(piece, DASH.0, DASH.1, stroke.style()))
                .map(|_| ()),
            _ => self
                .context
                .draw_series(LineSeries::new(piece, stroke.style()))
                .map(|_| ()),
        }
    }

    /// The pieces of a line in axis units (see [`Chart::line`]).
    fn pieces(&self, points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
        let placed: Vec<Option<(f64, f64)>> = points
            .iter()
            .map(|&(x, y)| self.panel.to_axis(x, y).filter(|&p| self.panel.inside(p)))
            .collect();
        placed
            .split(Option::is_none)
            .filter(|piece| !piece.is_empty())
            .map(|piece| piece.iter().flatten().copied().collect())
            .collect()
    }

    /// A data marker at (x, y) (data units), when it lies in the panel.
    pub fn marker(
        &mut self,
        shape: Shape,
        (x, y): (f64, f64),
        colour: &str,
        filled: bool,
    ) -> Result<(), DrawError> {
        let Some(at) = self.place(x, y) else {
            return Ok(());
        };
        let marker = Marker {
            at,
            shape,
            colour: colour.to_string(),
            filled,
        };
        self.context.plotting_area().draw(&marker)
    }

    /// A filled dot of `radius` (px) at (x, y) (data units), when it lies in the panel.
    pub fn dot(&mut self, at: (f64, f64), radius: f64, colour: &str) -> Result<(), DrawError> {
        self.circle(at, radius, rgb(colour).filled())
    }

    /// A ring (an open circle) of `radius` (px) around (x, y) (data units), when it lies in
    /// the panel.
    pub fn ring(&mut self, at: (f64, f64), radius: f64, colour: &str) -> Result<(), DrawError> {
        self.circle(at, radius, rgb(colour).stroke_width(2))
    }

    fn circle(
        &mut self,
        (x, y): (f64, f64),
        radius: f64,
        style: ShapeStyle,
    ) -> Result<(), DrawError> {
        let Some(at) = self.place(x, y) else {
            return Ok(());
        };
        let radius = radius.round().max(1.0) as i32;
        self.context
            .plotting_area()
            .draw(&Circle::new(at, radius, style))
    }

    /// A vertical error bar y +- err (data units) at x, with caps, clipped to the panel;
    /// nothing when it cannot be placed.
    pub fn error_bar(&mut self, x: f64, y: f64, err: f64, colour: &str) -> Result<(), DrawError> {
        let (Some((ax, lo)), Some((_, hi)), Some((_, mid))) = (
            self.panel.to_axis(x, y - err),
            self.panel.to_axis(x, y + err),
            self.panel.to_axis(x, y),
        ) else {
            return Ok(());
        };
        let (y_lo, y_hi) = self.panel.y.axis_range();
        let (lo, hi) = (lo.max(y_lo), hi.min(y_hi));
        if lo > hi || !self.panel.inside((ax, lo)) {
            return Ok(());
        }
        // plotters rings the middle (radius CAP / 2): the marker drawn after covers it.
        let bar = ErrorBar::new_vertical(
            ax,
            lo,
            mid.clamp(lo, hi),
            hi,
            rgb(colour).stroke_width(1),
            CAP,
        );
        self.context.plotting_area().draw(&bar)
    }

    /// A horizontal line at y (data units) across the panel.
    pub fn hline(&mut self, y: f64, stroke: &Stroke) -> Result<(), DrawError> {
        let Some(at) = self.panel.y.to_axis(y) else {
            return Ok(());
        };
        let (lo, hi) = self.panel.x.axis_range();
        if !self.panel.inside((lo, at)) {
            return Ok(());
        }
        self.draw_piece(vec![(lo, at), (hi, at)], stroke)
    }

    /// Where (x, y) (data units) goes in axis units, if it lies in the panel.
    fn place(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        self.panel.to_axis(x, y).filter(|&p| self.panel.inside(p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::svg::{render, Frame, Panel, Scale};

    #[test]
    fn a_gap_splits_the_line_and_a_lone_point_is_a_dot() {
        let panel = Panel {
            frame: Frame {
                x: 70.0,
                y: 10.0,
                w: 100.0,
                h: 100.0,
            },
            x: Scale::Linear { lo: 0.0, hi: 10.0 },
            y: Scale::Log {
                lo_decade: -2,
                hi_decade: 0,
            },
            x_label: String::new(),
            y_label: String::new(),
            title: String::new(),
        };
        // 0 cannot be placed on the log axis, 1e-3 lies below it.
        let points = [(1.0, 0.1), (2.0, 0.0), (3.0, 0.1), (4.0, 1.0), (5.0, 1e-3)];
        let stroke = Stroke {
            colour: "#123456",
            width: 2.0,
            dashed: false,
        };
        let svg = render((200.0, 170.0), |root| {
            panel.draw(root)?.line(&points, &stroke)
        });
        let drawn: Vec<&str> = svg.lines().filter(|l| l.contains("#123456")).collect();
        assert_eq!(drawn.len(), 2, "{svg}");
        assert!(drawn[0].starts_with("<circle"), "{}", drawn[0]);
        assert!(drawn[1].starts_with("<polyline"), "{}", drawn[1]);
        assert_eq!(drawn[1].matches(',').count(), 2, "{}", drawn[1]);
    }
}
