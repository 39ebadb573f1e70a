//! Writing results: CSV header and rows, text to a file or stdout, pictures as SVG or PNG.

use std::path::Path;

/// Writes the SVG drawing `svg` to `file` as `.svg` or rasterised as `.png` (its folder
/// created).
pub(super) fn write_picture(file: &Path, svg: &str) -> Result<(), String> {
    let ext = file.extension().and_then(|e| e.to_str()).unwrap_or("");
    let bytes = match ext.to_ascii_lowercase().as_str() {
        "svg" => svg.as_bytes().to_vec(),
        "png" => beamfmu::viz::raster::svg_to_png(svg).map_err(|e| e.to_string())?,
        _ => {
            return Err(format!(
                "--plot {}: the file name must end in .svg or .png",
                file.display()
            ))
        }
    };
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    }
    std::fs::write(file, bytes).map_err(|e| format!("{}: cannot write: {e}", file.display()))
}

/// The CSV header: the first column, then the output names.
pub(super) fn csv_header(first: &str, names: &[String]) -> String {
    let mut csv = String::from(first);
    for name in names {
        csv.push(',');
        csv.push_str(name);
    }
    csv.push('\n');
    csv
}

/// One CSV row, every number in the shortest decimal form that reads back to the same
/// double (at most 17 significant digits), as `{:e}` of the standard library prints it.
pub(super) fn csv_row(csv: &mut String, first: f64, values: &[f64]) {
    push_lower_exp(csv, first);
    for &v in values {
        csv.push(',');
        push_lower_exp(csv, v);
    }
    csv.push('\n');
}

/// Appends `v` in the form of `{:e}` (`d.ddde±x` with the fewest digits that read back to
/// `v`; `0e0`, `NaN`, `inf`), from the digits of `zmij` (Schubfach: the shortest round-trip
/// digits nearest to `v`), about ten times faster. The same text as `{:e}` but where two
/// shortest candidates are equally near `v` (an exact tie): `zmij` then takes the even last
/// digit, the standard library the larger one; both read back to `v`.
fn push_lower_exp(out: &mut String, v: f64) {
    if !v.is_finite() {
        use std::fmt::Write;
        // writing to a String cannot fail
        let _ = write!(out, "{v:e}");
        return;
    }
    let mut buffer = zmij::Buffer::new();
    // `zmij` writes [-]int[.frac][e[+-]exp], at most 17 significant digits
    let text = buffer.format_finite(v).as_bytes();
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    let end = text.iter().position(|&b| b == b'e').unwrap_or(text.len());
    let (mantissa, exponent) = (&text[..end], text.get(end + 1..).unwrap_or(&[]));
    let (int, frac) = match mantissa.iter().position(|&b| b == b'.') {
        Some(p) => (&mantissa[..p], &mantissa[p + 1..]),
        None => (mantissa, &[][..]),
    };
    let mut line = [0u8; 48];
    let mut len = 0;
    if negative {
        line[0] = b'-';
        len = 1;
    }
    // the significant digits (from the first non-zero one: `int`'s first, or after the zeros
    // that start `frac` when `int` is 0), a point after the first; `first` is its index
    // among the digits of int and frac
    let (first, digits): (i32, [&[u8]; 2]) = if int.first().is_some_and(|&d| d != b'0') {
        (0, [int, frac])
    } else {
        let zeros = frac.iter().take_while(|&&d| d == b'0').count();
        (int.len() as i32 + zeros as i32, [&frac[zeros..], &[]])
    };
    let Some((&lead, rest)) = digits[0].split_first() else {
        out.push_str(if negative { "-0e0" } else { "0e0" });
        return;
    };
    line[len] = lead;
    line[len + 1] = b'.';
    len += 2;
    for part in [rest, digits[1]] {
        line[len..len + part.len()].copy_from_slice(part);
        len += part.len();
    }
    // trailing zeros, then a point with nothing after it, dropped
    while line[len - 1] == b'0' {
        len -= 1;
    }
    if line[len - 1] == b'.' {
        len -= 1;
    }
    line[len] = b'e';
    len += 1;
    let power = int.len() as i32 - first - 1 + parse_exponent(exponent);
    if power < 0 {
        line[len] = b'-';
        len += 1;
    }
    let magnitude = power.unsigned_abs();
    let width = match magnitude {
        0..=9 => 1,
        10..=99 => 2,
        _ => 3,
    };
    for k in 0..width {
        line[len + width - 1 - k] = b'0' + (magnitude / 10u32.pow(k as u32) % 10) as u8;
    }
    len += width;
    // ASCII digits, signs, point and `e` only: always UTF-8
    if let Ok(text) = std::str::from_utf8(&line[..len]) {
        out.push_str(text);
    }
}

/// The decimal exponent `[+-]ddd` of `zmij`'s output (empty: 0).
fn parse_exponent(text: &[u8]) -> i32 {
    let (sign, digits) = match text.split_first() {
        Some((b'-', rest)) => (-1, rest),
        Some((b'+', rest)) => (1, rest),
        _ => (1, text),
    };
    sign * digits
        .iter()
        .fold(0i32, |e, &d| 10 * e + i32::from(d.wrapping_sub(b'0')))
}

/// Writes `text` to `out`, or to stdout without a file.
pub(super) fn write_out(out: Option<&Path>, text: &str) -> Result<(), String> {
    match out {
        Some(file) => {
            std::fs::write(file, text).map_err(|e| format!("{}: cannot write: {e}", file.display()))
        }
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::push_lower_exp;

    /// Against the standard library's `{:e}`: the same text, or (exact ties) the same number
    /// of digits and exponent with a last digit one lower, reading back to the same double; bit
    /// patterns across the whole range of doubles (a xorshift sequence), decimal-looking
    /// values, powers of ten and the edge cases.
    #[test]
    fn numbers_are_written_as_the_standard_library_writes_them() {
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.1 + 0.2,
            1e21,
            1e22,
            1e-7,
            123456.0,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            9007199254740993.0,
            // an exact tie: 2^50 + 1/4, std `1.1258999068426243e15`, zmij `…242e15`
            2f64.powi(50) + 0.25,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        values.extend((-325..=308).map(|e| 10f64.powi(e)));
        values.extend((-325..=308).map(|e| 1.5 * 10f64.powi(e)));
        values.extend((0..20_000).map(|k| k as f64 * 1e-3));
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            values.push(f64::from_bits(x));
        }
        let (mut out, mut ties) = (String::new(), 0);
        for v in values {
            out.clear();
            push_lower_exp(&mut out, v);
            let std = format!("{v:e}");
            if out == std {
                continue;
            }
            // an exact tie: one digit lower in the last place, the same double
            let (ours, theirs) = (out.split_once('e'), std.split_once('e'));
            let (Some((m, e)), Some((m_std, e_std))) = (ours, theirs) else {
                panic!("{out} against {std}");
            };
            let last = |m: &str| m.bytes().last().unwrap_or(b'0');
            assert!(
                e == e_std
                    && m.len() == m_std.len()
                    && m[..m.len() - 1] == m_std[..m_std.len() - 1]
                    && last(m) + 1 == last(m_std)
                    && out.parse::<f64>().map(f64::to_bits) == Ok(v.to_bits()),
                "bits {:#x}: {out} against {std}",
                v.to_bits()
            );
            ties += 1;
        }
        assert!(ties > 0 && ties < 200, "{ties} ties");
    }
}
