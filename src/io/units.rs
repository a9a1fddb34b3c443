//! Numbers with an optional unit suffix, as written in gait files and on the
//! command line: a bare SI number, or `deg` / `rad` after it (`20deg`, `0.3rad`).
//! Shared verbatim by the generator crate (`#[path]` include): `std` only.

/// Parse a number with an optional `deg` or `rad` suffix into SI units (radians).
pub fn parse_value(text: &str) -> Result<f64, String> {
    let t = text.trim();
    let (num, scale) = if let Some(n) = t.strip_suffix("deg") {
        (n, std::f64::consts::PI / 180.0)
    } else if let Some(n) = t.strip_suffix("rad") {
        (n, 1.0)
    } else {
        (t, 1.0)
    };
    let x: f64 =
        num.trim().parse().map_err(|_| format!("`{text}` is not a number (expected e.g. 0.08, 20deg or 0.35rad)"))?;
    if !x.is_finite() {
        return Err(format!("`{text}` is not a finite number"));
    }
    Ok(x * scale)
}
