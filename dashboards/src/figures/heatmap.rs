//! Density heatmaps over a 2-D state slice: a [`Grid`] of values (from sample points or a
//! function) drawn through the viridis colour map with a colour bar, optionally under an
//! environment's geometry outline.

use plotters::coord::Shift;
use plotters::prelude::*;
use skillbus_wire::msg::Geometry;

use super::colormap::viridis;
use super::error::{FigureError, draw_err};
use super::font::FONT_FAMILY;
use super::geometry::{Obstacles, View, draw_geometry};
use super::output::Figure;
use super::ticks::tick;
use super::trajectory::check_range;

/// Values on a regular `nx × ny` grid over `x_range × y_range`: `values[j * nx + i]` is the cell
/// in column i (along x, from `x_range.0`) and row j (along y, from `y_range.0`). `NaN` cells
/// are drawn grey.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub nx: usize,
    pub ny: usize,
    pub values: Vec<f64>,
}

impl Grid {
    /// A grid from its values.
    ///
    /// # Errors
    /// [`FigureError::NoData`] for empty or non-finite ranges, a zero dimension, or a value count
    /// other than `nx · ny`.
    pub fn new(
        x_range: (f64, f64),
        y_range: (f64, f64),
        (nx, ny): (usize, usize),
        values: Vec<f64>,
    ) -> Result<Self, FigureError> {
        let g = Self {
            x_range,
            y_range,
            nx,
            ny,
            values,
        };
        g.check()?;
        Ok(g)
    }

    fn check(&self) -> Result<(), FigureError> {
        check_range("x", self.x_range)?;
        check_range("y", self.y_range)?;
        if self.nx == 0 || self.ny == 0 || self.values.len() != self.nx * self.ny {
            return Err(FigureError::NoData(format!(
                "a {}×{} grid needs {} values, got {}",
                self.nx,
                self.ny,
                self.nx * self.ny,
                self.values.len()
            )));
        }
        Ok(())
    }

    /// `f(x, y)` sampled at every cell centre.
    ///
    /// # Errors
    /// As [`Grid::new`].
    pub fn from_fn(
        x_range: (f64, f64),
        y_range: (f64, f64),
        (nx, ny): (usize, usize),
        f: impl Fn(f64, f64) -> f64,
    ) -> Result<Self, FigureError> {
        let dx = (x_range.1 - x_range.0) / nx as f64;
        let dy = (y_range.1 - y_range.0) / ny as f64;
        let values = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| {
                f(
                    x_range.0 + (i as f64 + 0.5) * dx,
                    y_range.0 + (j as f64 + 0.5) * dy,
                )
            })
            .collect();
        Self::new(x_range, y_range, (nx, ny), values)
    }

    /// A normalised 2-D histogram of `points` (a probability density: cells integrate to 1 over
    /// the slice). Points outside the ranges or non-finite are ignored; with none inside, every
    /// cell is 0. The upper range edges belong to the last cells.
    ///
    /// # Errors
    /// As [`Grid::new`].
    pub fn density(
        points: &[[f64; 2]],
        x_range: (f64, f64),
        y_range: (f64, f64),
        (nx, ny): (usize, usize),
    ) -> Result<Self, FigureError> {
        let mut g = Self::new(x_range, y_range, (nx, ny), vec![0.0; nx * ny])?;
        let (w, h) = (x_range.1 - x_range.0, y_range.1 - y_range.0);
        let mut inside = 0_usize;
        for p in points {
            let (u, v) = ((p[0] - x_range.0) / w, (p[1] - y_range.0) / h);
            if !((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)) {
                continue;
            }
            let i = ((u * nx as f64) as usize).min(nx - 1);
            let j = ((v * ny as f64) as usize).min(ny - 1);
            g.values[j * nx + i] += 1.0;
            inside += 1;
        }
        if inside > 0 {
            let cell_area = w * h / (nx * ny) as f64;
            let scale = 1.0 / (inside as f64 * cell_area);
            g.values.iter_mut().for_each(|v| *v *= scale);
        }
        Ok(g)
    }

    /// The value in column `i`, row `j`.
    #[must_use]
    pub fn get(&self, i: usize, j: usize) -> Option<f64> {
        (i < self.nx).then(|| self.values.get(j * self.nx + i).copied())?
    }

    /// Smallest and largest finite value.
    #[must_use]
    pub fn finite_range(&self) -> Option<(f64, f64)> {
        self.values
            .iter()
            .filter(|v| v.is_finite())
            .fold(None, |acc, &v| match acc {
                None => Some((v, v)),
                Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
            })
    }
}

/// The heatmap figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    pub title: Option<String>,
    pub grid: Grid,
    pub x_label: String,
    pub y_label: String,
    /// Colour bar label.
    pub value_label: String,
    /// Colour scale; `None` uses the grid's finite range.
    pub value_range: Option<(f64, f64)>,
    /// Geometry outlined over the cells.
    pub overlay: Option<Geometry>,
    /// Draw y growing downwards (for slices of the Pinball square).
    pub y_down: bool,
}

impl Heatmap {
    /// A heatmap of `grid` with axes "x", "y", colour bar "density", y upwards.
    #[must_use]
    pub fn new(grid: Grid) -> Self {
        Self {
            title: None,
            grid,
            x_label: "x".to_owned(),
            y_label: "y".to_owned(),
            value_label: "density".to_owned(),
            value_range: None,
            overlay: None,
            y_down: false,
        }
    }

    /// Sets the title.
    #[must_use]
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Sets the axis labels.
    #[must_use]
    pub fn axes(mut self, x: impl Into<String>, y: impl Into<String>) -> Self {
        self.x_label = x.into();
        self.y_label = y.into();
        self
    }

    /// Sets the colour bar label.
    #[must_use]
    pub fn value_label(mut self, label: impl Into<String>) -> Self {
        self.value_label = label.into();
        self
    }

    /// Fixes the colour scale.
    #[must_use]
    pub fn value_range(mut self, lo: f64, hi: f64) -> Self {
        self.value_range = Some((lo, hi));
        self
    }

    /// Outlines `geometry` over the cells.
    #[must_use]
    pub fn overlay(mut self, geometry: Geometry) -> Self {
        self.overlay = Some(geometry);
        self
    }

    /// Sets whether y grows downwards.
    #[must_use]
    pub fn y_down(mut self, y_down: bool) -> Self {
        self.y_down = y_down;
        self
    }

    /// The colour scale actually used (never empty).
    fn scale(&self) -> Result<(f64, f64), FigureError> {
        let (lo, hi) = match self.value_range {
            Some(r) => r,
            None => self
                .grid
                .finite_range()
                .ok_or_else(|| FigureError::NoData("no finite value in the grid".into()))?,
        };
        if !(lo.is_finite() && hi.is_finite()) || lo > hi {
            return Err(FigureError::NoData(format!(
                "colour range ({lo}, {hi}) is not valid"
            )));
        }
        Ok(if lo == hi {
            (lo - 0.5, hi + 0.5)
        } else {
            (lo, hi)
        })
    }
}

/// Width of the colour bar strip, in pixels.
const BAR_WIDTH: i32 = 130;
const NAN_COLOR: RGBColor = RGBColor(200, 200, 200);

impl Figure for Heatmap {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        self.grid.check()?;
        let (lo, hi) = self.scale()?;
        let g = &self.grid;
        let view = View {
            x: g.x_range,
            y: g.y_range,
            y_down: self.y_down,
        };
        root.fill(&WHITE).map_err(draw_err)?;
        let area = match &self.title {
            Some(t) => root.titled(t, (FONT_FAMILY, 22)).map_err(draw_err)?,
            None => root.clone(),
        };
        let width = i32::try_from(area.dim_in_pixel().0).unwrap_or(i32::MAX);
        let (main, bar) = area.split_horizontally((width - BAR_WIDTH).max(1));

        let mut chart = view.chart(&main, None, self.x_label.as_str(), self.y_label.as_str())?;
        let (dx, dy) = (
            (g.x_range.1 - g.x_range.0) / g.nx as f64,
            (g.y_range.1 - g.y_range.0) / g.ny as f64,
        );
        let cells = (0..g.ny)
            .flat_map(|j| (0..g.nx).map(move |i| (i, j)))
            .map(|(i, j)| {
                let v = g.values[j * g.nx + i];
                let colour = if v.is_nan() {
                    NAN_COLOR
                } else {
                    viridis((v - lo) / (hi - lo))
                };
                let x0 = g.x_range.0 + i as f64 * dx;
                let y0 = g.y_range.0 + j as f64 * dy;
                Rectangle::new(
                    [view.map([x0, y0]), view.map([x0 + dx, y0 + dy])],
                    colour.filled(),
                )
            });
        chart.draw_series(cells).map_err(draw_err)?;
        if let Some(geometry) = &self.overlay {
            draw_geometry(&mut chart, geometry, &view, Obstacles::Outlined)?;
        }

        let mut scale = ChartBuilder::on(&bar)
            .margin_top(20)
            .margin_bottom(20)
            .margin_left(10)
            .margin_right(10)
            .x_label_area_size(45)
            .right_y_label_area_size(62)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(draw_err)?;
        scale
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(self.value_label.as_str())
            .label_style((FONT_FAMILY, 13))
            .axis_desc_style((FONT_FAMILY, 15))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(draw_err)?;
        const STEPS: usize = 256;
        let step = (hi - lo) / STEPS as f64;
        scale
            .draw_series((0..STEPS).map(|k| {
                let v0 = lo + k as f64 * step;
                Rectangle::new(
                    [(0.0, v0), (1.0, v0 + step)],
                    viridis((k as f64 + 0.5) / STEPS as f64).filled(),
                )
            }))
            .map_err(draw_err)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn density_integrates_to_one_and_bins_correctly() {
        let pts = [
            [0.1, 0.1],
            [0.1, 0.12],
            [0.9, 0.9],
            [1.0, 1.0],
            [2.0, 0.5],
            [f64::NAN, 0.1],
        ];
        let g = Grid::density(&pts, (0.0, 1.0), (0.0, 1.0), (4, 2)).unwrap();
        let cell = 1.0 / 8.0;
        let total: f64 = g.values.iter().map(|v| v * cell).sum();
        assert!((total - 1.0).abs() < 1e-12);
        // Two of four inside points in cell (0, 0); two (including the corner) in (3, 1).
        assert!((g.get(0, 0).unwrap() - 0.5 / cell).abs() < 1e-12);
        assert!((g.get(3, 1).unwrap() - 0.5 / cell).abs() < 1e-12);
        assert_eq!(g.get(4, 0), None);
        let empty = Grid::density(&[], (0.0, 1.0), (0.0, 1.0), (2, 2)).unwrap();
        assert!(empty.values.iter().all(|&v| v == 0.0));
    }

    #[test]
    fn from_fn_samples_cell_centres_row_major() {
        let g = Grid::from_fn((0.0, 2.0), (0.0, 1.0), (2, 2), |x, y| x + 10.0 * y).unwrap();
        // Centres x ∈ {0.5, 1.5}, y ∈ {0.25, 0.75}.
        assert_eq!(g.values, vec![3.0, 4.0, 8.0, 9.0]);
        assert_eq!(g.finite_range(), Some((3.0, 9.0)));
    }

    #[test]
    fn inconsistent_grids_are_refused() {
        assert!(Grid::new((0.0, 1.0), (0.0, 1.0), (2, 2), vec![0.0; 3]).is_err());
        assert!(Grid::new((1.0, 1.0), (0.0, 1.0), (1, 1), vec![0.0]).is_err());
        assert!(Grid::from_fn((0.0, 1.0), (0.0, f64::NAN), (1, 1), |_, _| 0.0).is_err());
        let nan = Grid::new((0.0, 1.0), (0.0, 1.0), (1, 1), vec![f64::NAN]).unwrap();
        assert!(Heatmap::new(nan).scale().is_err());
    }
}
