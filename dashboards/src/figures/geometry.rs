//! Drawing an environment's geometry (obstacle polygons, named circles) onto a 2-D chart, and
//! the view transform shared by the spatial figures (optionally y pointing down, as the Pinball
//! viewer draws the unit square).

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use skillbus_wire::msg::Geometry;

use super::error::{FigureError, draw_err};
use super::font::FONT_FAMILY;
use super::palette::series_color;
use super::ticks::tick;

/// A 2-D chart over f64 × f64.
pub(crate) type Chart2d<'a, 'b, DB> =
    ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Data ranges and orientation of a spatial figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct View {
    pub x: (f64, f64),
    pub y: (f64, f64),
    /// Whether y grows downwards (screen coordinates).
    pub y_down: bool,
}

impl View {
    /// Chart coordinates of a state point (y mirrored when `y_down`).
    pub fn map(&self, p: [f64; 2]) -> (f64, f64) {
        if self.y_down {
            (p[0], self.y.0 + self.y.1 - p[1])
        } else {
            (p[0], p[1])
        }
    }

    /// The state y shown at chart coordinate `v` (for tick labels).
    pub fn label_y(&self, v: f64) -> f64 {
        if self.y_down {
            self.y.0 + self.y.1 - v
        } else {
            v
        }
    }

    /// The chart of a spatial figure over this view on `area`: its axes labelled `x_label`
    /// and `y_label`, y ticks in state coordinates, no grid, `caption` above it.
    pub fn chart<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        caption: Option<&str>,
        x_label: &str,
        y_label: &str,
    ) -> Result<Chart2d<'a, 'a, DB>, FigureError> {
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(20)
            .x_label_area_size(45)
            .y_label_area_size(55);
        if let Some(t) = caption {
            builder.caption(t, (FONT_FAMILY, 22));
        }
        let mut chart = builder
            .build_cartesian_2d(self.x.0..self.x.1, self.y.0..self.y.1)
            .map_err(draw_err)?;
        let y_fmt = |v: &f64| tick(self.label_y(*v));
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FONT_FAMILY, 14))
            .axis_desc_style((FONT_FAMILY, 16))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&y_fmt)
            .draw()
            .map_err(draw_err)?;
        Ok(chart)
    }
}

/// How obstacles are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Obstacles {
    /// Filled grey with a dark outline (over a white background).
    Filled,
    /// Outline only (over a heatmap).
    Outlined,
}

/// The colour of a named circle: `target` red, `ball` blue, anything else from the palette.
fn circle_color(name: &str, i: usize) -> RGBColor {
    match name {
        "target" | "goal" => RGBColor(214, 39, 40),
        "ball" | "start" => RGBColor(31, 119, 180),
        _ => series_color(i + 2),
    }
}

/// A circle as a polygon in data coordinates (so it scales with the axes).
fn circle_outline(view: &View, centre: [f64; 2], r: f64) -> Vec<(f64, f64)> {
    (0..64)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::TAU / 64.0;
            view.map([centre[0] + r * a.cos(), centre[1] + r * a.sin()])
        })
        .collect()
}

/// Draws `g` onto `chart`.
pub(crate) fn draw_geometry<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, '_, DB>,
    g: &Geometry,
    view: &View,
    obstacles: Obstacles,
) -> Result<(), FigureError> {
    let edge = RGBColor(60, 60, 70);
    for poly in &g.polygons {
        let pts: Vec<(f64, f64)> = poly.points.iter().map(|&p| view.map(p)).collect();
        if pts.len() < 2 {
            continue;
        }
        if obstacles == Obstacles::Filled {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    pts.clone(),
                    RGBColor(150, 150, 165).filled(),
                )))
                .map_err(draw_err)?;
        }
        let mut closed = pts;
        closed.push(closed[0]);
        let outline = match obstacles {
            Obstacles::Filled => edge.stroke_width(1),
            Obstacles::Outlined => WHITE.stroke_width(2),
        };
        chart
            .draw_series(std::iter::once(PathElement::new(closed, outline)))
            .map_err(draw_err)?;
    }
    let text = match obstacles {
        Obstacles::Filled => edge,
        Obstacles::Outlined => WHITE,
    };
    for (i, (name, centre, r)) in g.circles.iter().enumerate() {
        let colour = circle_color(name, i);
        let outline = circle_outline(view, *centre, *r);
        chart
            .draw_series(std::iter::once(Polygon::new(
                outline.clone(),
                colour.mix(0.45).filled(),
            )))
            .map_err(draw_err)?;
        let mut closed = outline;
        closed.push(closed[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(
                closed,
                colour.stroke_width(2),
            )))
            .map_err(draw_err)?;
        // Label beside the circle, on the side facing the middle of the view.
        let right_half = centre[0] > 0.5 * (view.x.0 + view.x.1);
        let (dx, h) = if right_half {
            (-r * 1.3, HPos::Right)
        } else {
            (r * 1.3, HPos::Left)
        };
        let label_at = view.map([centre[0] + dx, centre[1]]);
        let style = (FONT_FAMILY, 14)
            .into_font()
            .color(&text)
            .pos(Pos::new(h, VPos::Center));
        chart
            .draw_series(std::iter::once(Text::new(name.clone(), label_at, style)))
            .map_err(draw_err)?;
    }
    Ok(())
}
