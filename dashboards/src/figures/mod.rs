//! Static figures drawn with plotters to PNG (bitmap) or SVG, with an embedded font (DejaVu
//! Sans), so no system fonts are needed:
//!
//! - [`LearningCurves`]: mean return per episode with 95 % confidence bands, one line and band
//!   per condition, from the harness's summary CSV (like the seed's Fig. 3.4);
//! - [`TrajectoryFigure`]: an environment's [`Geometry`](skillbus_wire::msg::Geometry)
//!   (obstacles filled, named circles) with trajectory segments coloured by label (e.g. option);
//! - [`Heatmap`]: a density or function [`Grid`] over a 2-D state slice with a colour bar.
//!
//! Every figure implements [`Figure`]; [`save`] picks the backend from the file extension
//! (`.png` or `.svg`), [`save_png_and_svg`] writes both, [`to_svg_string`] renders in memory.
//!
//! ```no_run
//! use skillbus_dashboards::figures::{self, LearningCurves};
//! use skillbus_stats::{SummaryRow, summarize};
//!
//! let rows: Vec<SummaryRow> = (0..50)
//!     .map(|e| SummaryRow::new("flat", e, summarize(&[-1000.0 + 10.0 * e as f64, -990.0])))
//!     .collect();
//! let fig = LearningCurves::from_summary(&rows).title("Pinball");
//! figures::save_png_and_svg(&fig, "results/pinball/learning-curves", figures::CURVES_SIZE)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod boxplot;
mod colormap;
mod curves;
mod error;
mod font;
mod geometry;
mod heatmap;
mod legend;
mod output;
mod palette;
mod ticks;
mod trajectory;

pub use boxplot::BoxPlot;
pub use colormap::viridis;
pub use curves::{Curve, CurvePoint, LearningCurves};
pub use error::FigureError;
pub use font::FONT_FAMILY;
pub use heatmap::{Grid, Heatmap};
pub use legend::Corner;
pub use output::{CURVES_SIZE, Figure, Format, save, save_png_and_svg, to_rgb, to_svg_string};
pub use palette::{band_color, series_color};
pub use trajectory::TrajectoryFigure;
