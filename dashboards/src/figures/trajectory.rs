//! Trajectories over an environment's geometry: obstacles filled, named circles (ball, target),
//! and the trajectory as polylines coloured by segment label (e.g. the option that produced
//! each segment), with a legend of labels and labelled marks for events.

use plotters::coord::Shift;
use plotters::prelude::*;
use skillbus_wire::msg::Geometry;

use super::error::{FigureError, draw_err};
use super::font::FONT_FAMILY;
use super::geometry::{Obstacles, View, draw_geometry};
use super::legend::Corner;
use super::output::Figure;
use super::palette::series_color;

/// The trajectory figure.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFigure {
    pub title: Option<String>,
    pub geometry: Geometry,
    /// (label, points) in drawing order; segments with the same label share a colour, labels
    /// get colours in order of first appearance.
    pub segments: Vec<(String, Vec<[f64; 2]>)>,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    /// Draw y growing downwards (default, as the Pinball viewer and the seed's figures do).
    pub y_down: bool,
    pub x_label: String,
    pub y_label: String,
    pub legend: Corner,
    /// Labelled points drawn as a cross with their text (events such as a door opening).
    pub marks: Vec<(String, [f64; 2])>,
}

impl TrajectoryFigure {
    /// A figure over the unit square with y downwards, axes "x", "y", legend upper left.
    #[must_use]
    pub fn new(geometry: Geometry, segments: Vec<(String, Vec<[f64; 2]>)>) -> Self {
        Self {
            title: None,
            geometry,
            segments,
            x_range: (0.0, 1.0),
            y_range: (0.0, 1.0),
            y_down: true,
            x_label: "x".to_owned(),
            y_label: "y".to_owned(),
            legend: Corner::UpperLeft,
            marks: vec![],
        }
    }

    /// Sets the labelled marks.
    #[must_use]
    pub fn marks(mut self, marks: Vec<(String, [f64; 2])>) -> Self {
        self.marks = marks;
        self
    }

    /// Sets the title.
    #[must_use]
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Sets the data ranges.
    #[must_use]
    pub fn ranges(mut self, x: (f64, f64), y: (f64, f64)) -> Self {
        self.x_range = x;
        self.y_range = y;
        self
    }

    /// Sets whether y grows downwards.
    #[must_use]
    pub fn y_down(mut self, y_down: bool) -> Self {
        self.y_down = y_down;
        self
    }

    /// Sets the legend corner.
    #[must_use]
    pub fn legend(mut self, corner: Corner) -> Self {
        self.legend = corner;
        self
    }

    /// Distinct labels in order of first appearance (legend order; label i has colour i).
    #[must_use]
    pub fn labels(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for (l, _) in &self.segments {
            if !out.contains(&l.as_str()) {
                out.push(l);
            }
        }
        out
    }
}

pub(crate) fn check_range(name: &str, r: (f64, f64)) -> Result<(), FigureError> {
    if r.0.is_finite() && r.1.is_finite() && r.0 < r.1 {
        Ok(())
    } else {
        Err(FigureError::NoData(format!(
            "{name} range {r:?} is empty or not finite"
        )))
    }
}

impl Figure for TrajectoryFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        check_range("x", self.x_range)?;
        check_range("y", self.y_range)?;
        let view = View {
            x: self.x_range,
            y: self.y_range,
            y_down: self.y_down,
        };
        root.fill(&WHITE).map_err(draw_err)?;
        let mut chart = view.chart(
            root,
            self.title.as_deref(),
            self.x_label.as_str(),
            self.y_label.as_str(),
        )?;
        draw_geometry(&mut chart, &self.geometry, &view, Obstacles::Filled)?;

        let labels = self.labels();
        let mut legend_done = vec![false; labels.len()];
        for (label, points) in &self.segments {
            let i = labels.iter().position(|l| l == label).unwrap_or(0);
            let colour = series_color(i);
            let pts: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p[0].is_finite() && p[1].is_finite())
                .map(|&p| view.map(p))
                .collect();
            let Some(&first) = pts.first() else {
                continue;
            };
            let series = chart
                .draw_series(std::iter::once(PathElement::new(
                    pts,
                    colour.stroke_width(2),
                )))
                .map_err(draw_err)?;
            if !legend_done[i] {
                series.label(label.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
                legend_done[i] = true;
            }
            chart
                .draw_series(std::iter::once(Circle::new(first, 3, colour.filled())))
                .map_err(draw_err)?;
        }
        for (text, p) in &self.marks {
            if !(p[0].is_finite() && p[1].is_finite()) {
                continue;
            }
            let at = view.map(*p);
            chart
                .draw_series(std::iter::once(Cross::new(at, 6, BLACK.stroke_width(2))))
                .map_err(draw_err)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    text.clone(),
                    at,
                    (FONT_FAMILY, 14).into_font().color(&BLACK),
                )))
                .map_err(draw_err)?;
        }
        if !labels.is_empty() {
            chart
                .configure_series_labels()
                .position(self.legend.position())
                .label_font((FONT_FAMILY, 15))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .draw()
                .map_err(draw_err)?;
        }
        Ok(())
    }
}
