//! Learning curves: mean return per episode with a shaded 95 % confidence band, one line and
//! band per condition (the seed's Fig. 3.4), drawn from the harness's summary rows.

use plotters::coord::Shift;
use plotters::prelude::*;
use skillbus_stats::SummaryRow;

use super::error::{FigureError, draw_err};
use super::font::FONT_FAMILY;
use super::legend::Corner;
use super::output::Figure;
use super::palette::{band_color, series_color};
use super::ticks::tick;

/// One point of a curve: the mean at an episode and its confidence half-width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    pub episode: f64,
    pub mean: f64,
    /// Half-width of the band (`NaN`: no band at this point).
    pub ci: f64,
}

/// One condition's curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub name: String,
    /// Points in increasing episode order.
    pub points: Vec<CurvePoint>,
}

/// The learning-curve figure.
#[derive(Debug, Clone, PartialEq)]
pub struct LearningCurves {
    pub title: Option<String>,
    pub x_label: String,
    pub y_label: String,
    pub legend: Corner,
    /// Drawn in order; curve i gets [`series_color`]`(i)`.
    pub curves: Vec<Curve>,
}

impl LearningCurves {
    /// Curves from summary rows: one per condition (in order of first appearance), points
    /// sorted by episode, band = `ci95`. Axis labels "episode" and "return".
    #[must_use]
    pub fn from_summary(rows: &[SummaryRow]) -> Self {
        let mut curves: Vec<Curve> = Vec::new();
        for r in rows {
            let point = CurvePoint {
                episode: r.episode as f64,
                mean: r.mean,
                ci: r.ci95,
            };
            match curves.iter_mut().find(|c| c.name == r.condition) {
                Some(c) => c.points.push(point),
                None => curves.push(Curve {
                    name: r.condition.clone(),
                    points: vec![point],
                }),
            }
        }
        for c in &mut curves {
            c.points.sort_by(|a, b| a.episode.total_cmp(&b.episode));
        }
        Self {
            title: None,
            x_label: "episode".to_owned(),
            y_label: "return".to_owned(),
            legend: Corner::default(),
            curves,
        }
    }

    /// Sets the title.
    #[must_use]
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Sets the legend corner.
    #[must_use]
    pub fn legend(mut self, corner: Corner) -> Self {
        self.legend = corner;
        self
    }

    /// The data ranges (x, y) covering every finite mean and band edge.
    fn ranges(&self) -> Option<((f64, f64), (f64, f64))> {
        let mut x = (f64::INFINITY, f64::NEG_INFINITY);
        let mut y = x;
        for p in self.curves.iter().flat_map(|c| &c.points) {
            if !(p.episode.is_finite() && p.mean.is_finite()) {
                continue;
            }
            x = (x.0.min(p.episode), x.1.max(p.episode));
            let (lo, hi) = if p.ci.is_finite() {
                (p.mean - p.ci.abs(), p.mean + p.ci.abs())
            } else {
                (p.mean, p.mean)
            };
            y = (y.0.min(lo), y.1.max(hi));
        }
        if x.0 > x.1 {
            return None;
        }
        Some((pad(x, 0.0, 0.5), pad(y, 0.05, 1.0)))
    }
}

/// Widens `r` by `frac` of its span on each side, or by `min` if it is empty.
fn pad(r: (f64, f64), frac: f64, min: f64) -> (f64, f64) {
    let span = r.1 - r.0;
    if span > 0.0 {
        (r.0 - frac * span, r.1 + frac * span)
    } else {
        (r.0 - min, r.1 + min)
    }
}

/// Maximal runs of consecutive points satisfying `ok`.
fn runs<'a>(
    points: &'a [CurvePoint],
    ok: impl Fn(&CurvePoint) -> bool + 'a,
) -> impl Iterator<Item = &'a [CurvePoint]> + 'a {
    points.split(move |p| !ok(p)).filter(|run| !run.is_empty())
}

impl Figure for LearningCurves {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let ((x0, x1), (y0, y1)) = self
            .ranges()
            .ok_or_else(|| FigureError::NoData("no finite point on any learning curve".into()))?;
        root.fill(&WHITE).map_err(draw_err)?;
        let mut builder = ChartBuilder::on(root);
        builder
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(90);
        if let Some(t) = &self.title {
            builder.caption(t, (FONT_FAMILY, 24));
        }
        let mut chart = builder
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style((FONT_FAMILY, 15))
            .axis_desc_style((FONT_FAMILY, 18))
            .bold_line_style(RGBColor(220, 220, 220))
            .light_line_style(RGBColor(242, 242, 242))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(draw_err)?;

        // Bands first, so that every line is drawn over every band.
        for (i, c) in self.curves.iter().enumerate() {
            let band = band_color(i).filled();
            let ok =
                |p: &CurvePoint| p.episode.is_finite() && p.mean.is_finite() && p.ci.is_finite();
            for run in runs(&c.points, ok) {
                let outline: Vec<(f64, f64)> = run
                    .iter()
                    .map(|p| (p.episode, p.mean + p.ci.abs()))
                    .chain(run.iter().rev().map(|p| (p.episode, p.mean - p.ci.abs())))
                    .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(outline, band)))
                    .map_err(draw_err)?;
            }
        }
        for (i, c) in self.curves.iter().enumerate() {
            let line = series_color(i).stroke_width(2);
            let band = band_color(i).filled();
            let ok = |p: &CurvePoint| p.episode.is_finite() && p.mean.is_finite();
            let mut labelled = false;
            for run in runs(&c.points, ok) {
                let series = chart
                    .draw_series(LineSeries::new(
                        run.iter().map(|p| (p.episode, p.mean)),
                        line,
                    ))
                    .map_err(draw_err)?;
                if !labelled {
                    series.label(c.name.as_str()).legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + Rectangle::new([(0, -7), (26, 7)], band)
                            + PathElement::new(vec![(0, 0), (26, 0)], line)
                    });
                    labelled = true;
                }
            }
        }
        chart
            .configure_series_labels()
            .position(self.legend.position())
            .margin(12)
            .legend_area_size(34)
            .label_font((FONT_FAMILY, 16))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(draw_err)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(c: &str, e: u64, mean: f64, ci: f64) -> SummaryRow {
        SummaryRow {
            condition: c.to_owned(),
            episode: e,
            n: 10,
            mean,
            sd: 1.0,
            ci95: ci,
        }
    }

    #[test]
    fn groups_by_condition_in_order_and_sorts_episodes() {
        let rows = [
            row("b", 1, 2.0, 0.1),
            row("a", 0, 1.0, 0.1),
            row("b", 0, 3.0, 0.1),
        ];
        let f = LearningCurves::from_summary(&rows);
        let names: Vec<&str> = f.curves.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["b", "a"]);
        assert_eq!(f.curves[0].points[0].episode, 0.0);
        assert_eq!(f.curves[0].points[0].mean, 3.0);
        assert_eq!(
            (f.x_label.as_str(), f.y_label.as_str()),
            ("episode", "return")
        );
    }

    #[test]
    fn ranges_cover_bands_and_skip_non_finite() {
        let rows = [
            row("a", 0, -100.0, 20.0),
            row("a", 1, f64::NAN, 1.0),
            row("a", 2, -10.0, f64::NAN),
        ];
        let ((x0, x1), (y0, y1)) = LearningCurves::from_summary(&rows).ranges().unwrap();
        assert!(x0 <= 0.0 && x1 >= 2.0);
        assert!(y0 < -120.0 && y1 > -10.0);
        assert!(
            LearningCurves::from_summary(&[row("a", 0, f64::NAN, 1.0)])
                .ranges()
                .is_none()
        );
    }
}
