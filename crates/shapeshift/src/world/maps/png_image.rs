//! PNG map images through the `png` crate: any bit depth and colour type, reduced to 8-bit grey.

use super::{image::Image, MapError};

/// Decodes a PNG: palette expanded, 16 bits cut to 8, colours averaged, alpha kept.
pub fn decode_png(bytes: &[u8], file: &str) -> Result<Image, MapError> {
    let bad = |e: png::DecodingError| MapError::invalid(file, format!("bad PNG: {e}"));
    let mut dec = png::Decoder::new_with_limits(bytes, png::Limits { bytes: 1 << 30 });
    dec.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = dec.read_info().map_err(bad)?;
    let (w, h) = (reader.info().width as usize, reader.info().height as usize);
    // a palette of a length that is not a whole number of RGB entries panics the png
    // crate's palette expansion (0.17): refused here, before any pixel is decoded
    if let Some(p) = reader.info().palette.as_ref().filter(|p| p.len() % 3 != 0 || p.len() > 768) {
        return Err(MapError::invalid(
            file,
            format!("bad PNG: the PLTE chunk has {} bytes, not 3 bytes for each of at most 256 colours", p.len()),
        ));
    }
    Image::check_size(w, h, file)?;
    let mut buf = vec![0u8; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buf).map_err(bad)?;
    let channels = frame.color_type.samples();
    let line = frame.line_size;
    if frame.bit_depth != png::BitDepth::Eight || line < w * channels || buf.len() < line * h {
        return Err(MapError::invalid(file, "bad PNG: unexpected pixel layout after decoding"));
    }
    let has_alpha = matches!(frame.color_type, png::ColorType::GrayscaleAlpha | png::ColorType::Rgba);
    let colours = if has_alpha { channels - 1 } else { channels };
    let mut grey = Vec::with_capacity(w * h);
    let mut alpha = has_alpha.then(|| Vec::with_capacity(w * h));
    for row in buf.chunks(line).take(h) {
        for px in row[..w * channels].chunks(channels) {
            let sum: u32 = px[..colours].iter().map(|&v| v as u32).sum();
            grey.push(((sum + colours as u32 / 2) / colours as u32) as u8);
            if let Some(a) = alpha.as_mut() {
                a.push(px[channels - 1]);
            }
        }
    }
    Ok(Image { width: w, height: h, grey, alpha })
}
