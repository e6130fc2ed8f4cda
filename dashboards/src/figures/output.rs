//! Rendering a figure: the [`Figure`] trait and the PNG/SVG outputs (files or memory).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, DrawingBackend, IntoDrawingArea, SVGBackend};

use super::error::FigureError;
use super::font;

/// Default size of a learning-curve figure, in pixels.
pub const CURVES_SIZE: (u32, u32) = (960, 600);

/// Something that draws itself onto any plotters backend.
pub trait Figure {
    /// Draws the whole figure onto `root` (which it may fill and split).
    ///
    /// # Errors
    /// [`FigureError::NoData`] when there is nothing to draw, [`FigureError::Draw`] when the
    /// backend fails.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError>;
}

/// Output format, chosen by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Png,
    Svg,
}

impl Format {
    /// The format of `path` by its extension (`.png`, `.svg`, any case).
    ///
    /// # Errors
    /// [`FigureError::UnknownFormat`] for any other extension.
    pub fn of(path: &Path) -> Result<Self, FigureError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Ok(Self::Png),
            Some("svg") => Ok(Self::Svg),
            _ => Err(FigureError::UnknownFormat {
                path: path.to_owned(),
            }),
        }
    }
}

fn write_err<E: std::error::Error + Send + Sync>(
    path: &Path,
) -> impl FnOnce(plotters::drawing::DrawingAreaErrorKind<E>) -> FigureError + '_ {
    move |e| FigureError::Write {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

/// Renders `fig` at `size` (width, height in pixels) to `path`, PNG or SVG by extension.
/// The parent directory must exist.
///
/// # Errors
/// [`FigureError`] naming the file when it cannot be written.
pub fn save(
    fig: &impl Figure,
    path: impl AsRef<Path>,
    size: (u32, u32),
) -> Result<(), FigureError> {
    font::ensure()?;
    let path = path.as_ref();
    match Format::of(path)? {
        Format::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            fig.draw(&root)?;
            root.present().map_err(write_err(path))
        }
        Format::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            fig.draw(&root)?;
            root.present().map_err(write_err(path))
        }
    }
}

/// Writes `stem.png` and `stem.svg`; returns both paths.
///
/// # Errors
/// As [`save`].
pub fn save_png_and_svg(
    fig: &impl Figure,
    stem: impl AsRef<Path>,
    size: (u32, u32),
) -> Result<Vec<PathBuf>, FigureError> {
    let stem = stem.as_ref();
    let mut written = Vec::with_capacity(2);
    for ext in ["png", "svg"] {
        let mut name = stem.as_os_str().to_owned();
        name.push(".");
        name.push(ext);
        let path = PathBuf::from(name);
        save(fig, &path, size)?;
        written.push(path);
    }
    Ok(written)
}

/// Renders `fig` to an SVG document in memory (for web dashboards).
///
/// # Errors
/// As [`Figure::draw`].
pub fn to_svg_string(fig: &impl Figure, size: (u32, u32)) -> Result<String, FigureError> {
    font::ensure()?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        fig.draw(&root)?;
        root.present().map_err(super::error::draw_err)?;
    }
    Ok(out)
}

/// Renders `fig` to an RGB pixel buffer (row-major, 3 bytes per pixel) in memory.
///
/// # Errors
/// As [`Figure::draw`].
pub fn to_rgb(fig: &impl Figure, size: (u32, u32)) -> Result<Vec<u8>, FigureError> {
    font::ensure()?;
    let mut buf = vec![0_u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        fig.draw(&root)?;
        root.present().map_err(super::error::draw_err)?;
    }
    Ok(buf)
}
