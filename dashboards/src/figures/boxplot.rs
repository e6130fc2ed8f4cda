//! Box plots of a few groups of values side by side (quartiles, median, whiskers to the
//! extremes), with every value drawn as a point over its box.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::{FigureError, draw_err};
use super::font::FONT_FAMILY;
use super::output::Figure;
use super::palette::{band_color, series_color};
use super::ticks::tick;

/// The box-plot figure: one box per group.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxPlot {
    pub title: Option<String>,
    pub y_label: String,
    /// (name, values) in drawing order, left to right.
    pub groups: Vec<(String, Vec<f64>)>,
}

/// The value at quantile `q` of sorted `v` (linear interpolation).
fn quantile(v: &[f64], q: f64) -> f64 {
    let pos = q * (v.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    match v.get(i + 1) {
        Some(next) => v[i] + frac * (next - v[i]),
        None => v[i],
    }
}

impl BoxPlot {
    #[must_use]
    pub fn new(y_label: impl Into<String>, groups: Vec<(String, Vec<f64>)>) -> Self {
        Self {
            title: None,
            y_label: y_label.into(),
            groups,
        }
    }

    #[must_use]
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }
}

impl Figure for BoxPlot {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let finite: Vec<Vec<f64>> = self
            .groups
            .iter()
            .map(|(_, v)| {
                let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
                v.sort_by(f64::total_cmp);
                v
            })
            .collect();
        let all = finite.iter().flatten();
        let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(FigureError::NoData("no finite value in any group".into()));
        }
        let pad = ((hi - lo) * 0.1).max(0.5);
        let (y0, y1) = ((lo - pad).min(0.0), hi + pad);
        root.fill(&WHITE).map_err(draw_err)?;
        let mut builder = ChartBuilder::on(root);
        builder
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(90);
        if let Some(t) = &self.title {
            builder.caption(t, (FONT_FAMILY, 24));
        }
        let n = self.groups.len() as f64;
        let mut chart = builder
            .build_cartesian_2d(-0.5..n - 0.5, y0..y1)
            .map_err(draw_err)?;
        let names: Vec<String> = self.groups.iter().map(|(g, _)| g.clone()).collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .y_desc(self.y_label.as_str())
            .label_style((FONT_FAMILY, 15))
            .axis_desc_style((FONT_FAMILY, 18))
            .bold_line_style(RGBColor(220, 220, 220))
            .light_line_style(RGBColor(242, 242, 242))
            .x_labels(self.groups.len())
            .x_label_formatter(&|v| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 {
                    names.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(draw_err)?;
        for (i, v) in finite.iter().enumerate() {
            if v.is_empty() {
                continue;
            }
            let x = i as f64;
            let (q1, med, q3) = (quantile(v, 0.25), quantile(v, 0.5), quantile(v, 0.75));
            let (min, max) = (v[0], v[v.len() - 1]);
            let colour = series_color(i);
            chart
                .draw_series([
                    Rectangle::new([(x - 0.25, q1), (x + 0.25, q3)], band_color(i).filled()),
                    Rectangle::new([(x - 0.25, q1), (x + 0.25, q3)], colour.stroke_width(2)),
                ])
                .map_err(draw_err)?;
            chart
                .draw_series([
                    PathElement::new(
                        vec![(x - 0.25, med), (x + 0.25, med)],
                        colour.stroke_width(3),
                    ),
                    PathElement::new(vec![(x, q3), (x, max)], colour.stroke_width(1)),
                    PathElement::new(vec![(x, q1), (x, min)], colour.stroke_width(1)),
                    PathElement::new(vec![(x - 0.1, max), (x + 0.1, max)], colour.stroke_width(1)),
                    PathElement::new(vec![(x - 0.1, min), (x + 0.1, min)], colour.stroke_width(1)),
                ])
                .map_err(draw_err)?;
            // The points, spread across the box so equal values stay visible.
            let k = v.len().max(2) as f64 - 1.0;
            chart
                .draw_series(v.iter().enumerate().map(|(j, &y)| {
                    Circle::new((x - 0.18 + 0.36 * j as f64 / k, y), 4, BLACK.filled())
                }))
                .map_err(draw_err)?;
        }
        Ok(())
    }
}
