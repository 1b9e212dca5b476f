//! Checks of input shared by every stage: the numeric validators of the parameter structs
//! and a bounded file read.

/// Appends "`prefix``name` must be a positive finite number" for each value that is not.
pub(crate) fn require_positive(out: &mut Vec<String>, prefix: &str, values: &[(&str, f64)]) {
    for &(k, v) in values {
        if !(v.is_finite() && v > 0.0) {
            out.push(format!("{prefix}{k} must be a positive finite number, got {v}"));
        }
    }
}

/// Pushes a message for each finite value above its bound: `(name, value, bound, unit)`
/// (values that would make a run endless or meaningless).
pub(crate) fn require_at_most(out: &mut Vec<String>, prefix: &str, values: &[(&str, f64, f64, &str)]) {
    for &(k, v, max, unit) in values {
        if v.is_finite() && v > max {
            out.push(format!("{prefix}{k} must be at most {max}{unit}, got {v}"));
        }
    }
}

/// Appends "`prefix``name` must be a non-negative finite number" for each value that is not.
pub(crate) fn require_non_negative(out: &mut Vec<String>, prefix: &str, values: &[(&str, f64)]) {
    for &(k, v) in values {
        if !(v.is_finite() && v >= 0.0) {
            out.push(format!("{prefix}{k} must be a non-negative finite number, got {v}"));
        }
    }
}

/// Reads a file of at most `limit` bytes; a larger one (or an endless one, `/dev/zero`) is
/// an error, not an allocation of everything it holds.
pub fn read_at_most(path: &std::path::Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(std::io::Error::other(format!("larger than {} MiB", limit >> 20)));
    }
    Ok(bytes)
}
