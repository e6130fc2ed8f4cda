//! Helpers shared by the figure tests: PNG validation and decoding, pixel colour counts.
#![allow(clippy::unwrap_used, clippy::expect_used, dead_code)]

use std::path::Path;

use plotters::style::{Color, RGBAColor};

/// A decoded RGB image.
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// RGB, 3 bytes per pixel, row-major.
    pub rgb: Vec<u8>,
}

/// Checks the PNG signature and IHDR dimensions of `path`, then decodes it.
pub fn read_png(path: &Path, size: (u32, u32)) -> Image {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), size, "{}: dimensions", path.display());

    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    Image {
        width: info.width,
        height: info.height,
        rgb: buf,
    }
}

/// Checks that `path` is an SVG document and returns it.
pub fn read_svg(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains("<svg"), "{} is not an SVG", path.display());
    assert!(text.trim_end().ends_with("</svg>"));
    text
}

/// `c` composited over white, as the bitmap backend blends it.
pub fn over_white(c: RGBAColor) -> [u8; 3] {
    let (r, g, b) = c.rgb();
    let a = c.alpha();
    let mix = |v: u8| (f64::from(v) * a + 255.0 * (1.0 - a)).round() as u8;
    [mix(r), mix(g), mix(b)]
}

/// How many pixels are within `tol` of `rgb` in every channel.
pub fn count_near(img: &Image, rgb: [u8; 3], tol: u8) -> usize {
    img.rgb
        .chunks_exact(3)
        .filter(|p| p.iter().zip(rgb).all(|(&a, b)| a.abs_diff(b) <= tol))
        .count()
}

/// An opaque colour as an RGB triple.
pub fn opaque(c: impl Color) -> [u8; 3] {
    let (r, g, b) = c.to_backend_color().rgb;
    [r, g, b]
}
