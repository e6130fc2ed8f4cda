//! Series colours (the Tableau 10 palette, as in matplotlib) and their translucent band shades.

use plotters::style::{Color, RGBAColor, RGBColor};

const TABLEAU10: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Opacity of confidence bands.
pub const BAND_ALPHA: f64 = 0.25;

/// The colour of series `i` (cycling through 10 colours).
#[must_use]
pub fn series_color(i: usize) -> RGBColor {
    TABLEAU10[i % TABLEAU10.len()]
}

/// The translucent colour of series `i`'s confidence band.
#[must_use]
pub fn band_color(i: usize) -> RGBAColor {
    series_color(i).mix(BAND_ALPHA)
}
