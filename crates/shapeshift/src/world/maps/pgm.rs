//! Netpbm grey maps: binary (P5) and plain (P2), with `#` comments in the header, 8 or 16 bits.

use super::{image::Image, MapError};

/// Reads the header's next number, skipping white space and `#` comments; `what` names it.
fn header_number(bytes: &[u8], at: &mut usize, what: &str, file: &str) -> Result<u32, MapError> {
    loop {
        match bytes.get(*at) {
            Some(b) if b.is_ascii_whitespace() => *at += 1,
            Some(b'#') => {
                while bytes.get(*at).is_some_and(|&b| b != b'\n' && b != b'\r') {
                    *at += 1;
                }
            }
            _ => break,
        }
    }
    let start = *at;
    while bytes.get(*at).is_some_and(u8::is_ascii_digit) {
        *at += 1;
    }
    let digits = &bytes[start..*at];
    let bad = || MapError::invalid(file, format!("bad PGM header: the {what} is not a whole number"));
    if digits.is_empty() || digits.len() > 9 {
        return Err(bad());
    }
    std::str::from_utf8(digits).ok().and_then(|s| s.parse().ok()).ok_or_else(bad)
}

/// Decodes a P5 or P2 image; grey levels are scaled to 0..=255 when the maximum is not 255.
pub fn decode_pgm(bytes: &[u8], file: &str) -> Result<Image, MapError> {
    let plain = bytes.starts_with(b"P2");
    if !plain && !bytes.starts_with(b"P5") {
        return Err(MapError::invalid(file, "bad PGM header: it must begin with P5 or P2"));
    }
    let mut at = 2;
    if !bytes.get(at).is_some_and(|b| b.is_ascii_whitespace() || *b == b'#') {
        return Err(MapError::invalid(file, "bad PGM header: no white space after the magic number"));
    }
    let width = header_number(bytes, &mut at, "width", file)? as usize;
    let height = header_number(bytes, &mut at, "height", file)? as usize;
    let maxval = header_number(bytes, &mut at, "maximum grey value", file)?;
    if !(1..=65535).contains(&maxval) {
        return Err(MapError::invalid(file, format!("bad PGM header: maximum grey value {maxval} is not 1 to 65535")));
    }
    Image::check_size(width, height, file)?;
    let n = width * height;
    let scale = |v: u32| ((v as u64 * 255 + maxval as u64 / 2) / maxval as u64) as u8;
    let grey = if plain {
        plain_pixels(bytes, at, n, maxval, file)?.into_iter().map(scale).collect()
    } else {
        // exactly one white-space byte ends the header
        if !bytes.get(at).is_some_and(u8::is_ascii_whitespace) {
            return Err(MapError::invalid(file, "bad PGM header: no white space after the maximum grey value"));
        }
        let data = &bytes[at + 1..];
        let per = if maxval > 255 { 2 } else { 1 };
        if data.len() < n * per {
            return Err(MapError::invalid(
                file,
                format!(
                    "truncated pixel data: {width} x {height} pixels need {} bytes, the file has {}",
                    n * per,
                    data.len()
                ),
            ));
        }
        let value = |i: usize| {
            if per == 2 {
                (data[2 * i] as u32) << 8 | data[2 * i + 1] as u32
            } else {
                data[i] as u32
            }
        };
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let v = value(i);
            if v > maxval {
                return Err(MapError::invalid(
                    file,
                    format!("pixel {i} has grey value {v}, above the maximum {maxval}"),
                ));
            }
            out.push(scale(v));
        }
        out
    };
    Ok(Image { width, height, grey, alpha: None })
}

/// The `n` grey values of a plain (P2) image after the header.
fn plain_pixels(bytes: &[u8], at: usize, n: usize, maxval: u32, file: &str) -> Result<Vec<u32>, MapError> {
    let text =
        std::str::from_utf8(&bytes[at..]).map_err(|_| MapError::invalid(file, "plain PGM pixels are not text"))?;
    let mut out = Vec::with_capacity(n);
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("");
        for w in line.split_ascii_whitespace() {
            let v: u32 = w
                .parse()
                .map_err(|_| MapError::invalid(file, format!("pixel {}: {w:?} is not a grey value", out.len())))?;
            if v > maxval {
                return Err(MapError::invalid(
                    file,
                    format!("pixel {} has grey value {v}, above the maximum {maxval}", out.len()),
                ));
            }
            if out.len() == n {
                return Err(MapError::invalid(file, format!("more than the {n} pixel values the header announces")));
            }
            out.push(v);
        }
    }
    if out.len() < n {
        return Err(MapError::invalid(file, format!("truncated pixel data: {} of {n} pixel values", out.len())));
    }
    Ok(out)
}
