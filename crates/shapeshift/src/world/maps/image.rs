//! A decoded map image: 8-bit grey levels (colours averaged) and alpha, read from PGM or PNG.

use super::{grid::check_size, pgm, png_image, MapError};

/// The largest image file read, bytes (a 8192 x 8192 16-bit PGM is 128 MiB).
pub const MAX_IMAGE_BYTES: u64 = 160 << 20;

/// An image as the map loaders see it.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Columns.
    pub width: usize,
    /// Rows, the first the top.
    pub height: usize,
    /// Grey level of each pixel, 0 (black) to 255 (white), row by row from the top; the
    /// mean of the colour channels for a colour image.
    pub grey: Vec<u8>,
    /// Alpha of each pixel (255: opaque), where the image has an alpha channel.
    pub alpha: Option<Vec<u8>>,
}

impl Image {
    /// Checks the size before the pixels are allocated.
    pub(crate) fn check_size(width: usize, height: usize, file: &str) -> Result<(), MapError> {
        check_size(width, height, file)
    }
}

/// Reads the image file at `path`: PGM (P5 or P2) or PNG, told apart by their first bytes.
pub fn load_image(path: &std::path::Path) -> Result<Image, MapError> {
    let file = path.display().to_string();
    let bytes = super::error::read_file(path, MAX_IMAGE_BYTES)?;
    decode_image(&bytes, &file)
}

/// Decodes PGM or PNG `bytes`; `file` names them in errors.
pub fn decode_image(bytes: &[u8], file: &str) -> Result<Image, MapError> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        png_image::decode_png(bytes, file)
    } else if bytes.starts_with(b"P5") || bytes.starts_with(b"P2") {
        pgm::decode_pgm(bytes, file)
    } else {
        let head: String = bytes.iter().take(2).map(|&b| if b.is_ascii_graphic() { b as char } else { '?' }).collect();
        Err(MapError::invalid(file, format!("not a PGM (P5 or P2) or PNG image (it begins with {head:?})")))
    }
}
