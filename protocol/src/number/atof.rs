//! C's `atof`, the way SimSpark reads every number an agent sends (facts sheet §1.3): the
//! longest prefix that is a number counts, the rest is ignored, and no number at all is 0.

/// Reads `text` as glibc's `atof` (`strtod` without an end pointer) does: leading whitespace,
/// an optional sign, then the longest prefix that is `inf`/`infinity`, `nan` (optionally
/// `nan(chars)`), a hexadecimal float (`0x1.8p3`) or a decimal (`1.5e3`, `.5`, `5.`); `0.0`
/// when there is none (`abc`, `-`, `e5`). Too large a decimal is ±infinity, as `strtod`'s
/// `HUGE_VAL`.
pub fn atof(text: &str) -> f64 {
    let b = text
        .trim_start_matches(|c: char| c.is_ascii_whitespace())
        .as_bytes();
    let (negative, rest) = match b.first() {
        Some(b'-') => (true, &b[1..]),
        Some(b'+') => (false, &b[1..]),
        _ => (false, b),
    };
    let magnitude = if starts_with_ignore_case(rest, b"inf") {
        f64::INFINITY
    } else if starts_with_ignore_case(rest, b"nan") {
        f64::NAN
    } else if rest.len() > 2
        && rest[0] == b'0'
        && matches!(rest[1], b'x' | b'X')
        && (rest[2].is_ascii_hexdigit()
            || (rest[2] == b'.' && rest.get(3).is_some_and(u8::is_ascii_hexdigit)))
    {
        hexadecimal(&rest[2..])
    } else {
        decimal(rest)
    };
    if negative { -magnitude } else { magnitude }
}

fn starts_with_ignore_case(b: &[u8], prefix: &[u8]) -> bool {
    b.len() >= prefix.len() && b[..prefix.len()].eq_ignore_ascii_case(prefix)
}

/// The longest `digits[.digits][e[+-]digits]` prefix (at least one digit before the
/// exponent), correctly rounded; 0 when there is none.
fn decimal(b: &[u8]) -> f64 {
    let digits = |from: usize| b[from..].iter().take_while(|c| c.is_ascii_digit()).count();
    let whole = digits(0);
    let mut end = whole;
    let mut fraction = 0;
    if b.get(end) == Some(&b'.') {
        fraction = digits(end + 1);
        end += 1 + fraction;
    }
    if whole + fraction == 0 {
        return 0.0;
    }
    if matches!(b.get(end), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(b.get(end + 1), Some(b'+' | b'-')));
        let exponent = digits(end + 1 + sign);
        if exponent > 0 {
            end += 1 + sign + exponent;
        }
    }
    // The prefix is ASCII digits, a dot and an exponent: always valid for Rust's parser, which
    // rounds correctly and gives infinity on overflow, as strtod does.
    std::str::from_utf8(&b[..end])
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(0.0)
}

/// `hexdigits[.hexdigits][p[+-]digits]` after the `0x`.
fn hexadecimal(b: &[u8]) -> f64 {
    let mut mantissa: u64 = 0;
    let mut exponent: i64 = 0;
    let mut i = 0;
    let mut seen_dot = false;
    while let Some(&c) = b.get(i) {
        let digit = match c {
            b'.' if !seen_dot => {
                seen_dot = true;
                i += 1;
                continue;
            }
            _ => match (c as char).to_digit(16) {
                Some(d) => u64::from(d),
                None => break,
            },
        };
        if mantissa >> 60 == 0 {
            mantissa = mantissa << 4 | digit;
            exponent -= 4 * i64::from(seen_dot);
        } else {
            // Digits past 60 bits only scale the value (truncated, not rounded: far below
            // anything an agent could mean).
            exponent += 4 * i64::from(!seen_dot);
        }
        i += 1;
    }
    if matches!(b.get(i), Some(b'p' | b'P')) {
        let rest = &b[i + 1..];
        let (negative, digits) = match rest.first() {
            Some(b'-') => (true, &rest[1..]),
            Some(b'+') => (false, &rest[1..]),
            _ => (false, rest),
        };
        let n = digits.iter().take_while(|c| c.is_ascii_digit()).count();
        if n > 0 {
            let p = digits[..n].iter().fold(0i64, |acc, &d| {
                (acc * 10 + i64::from(d - b'0')).min(100_000)
            });
            exponent += if negative { -p } else { p };
        }
    }
    let exponent = exponent.clamp(-2000, 2000) as i32;
    // Two steps so that neither power of two under- or overflows on its own.
    (mantissa as f64) * 2f64.powi(exponent / 2) * 2f64.powi(exponent - exponent / 2)
}

#[cfg(test)]
mod tests {
    use super::atof;

    #[test]
    fn reads_what_glibc_reads() {
        let cases: [(&str, f64); 22] = [
            ("0.978", 0.978),
            ("-1.25", -1.25),
            ("+3", 3.0),
            (".5", 0.5),
            ("5.", 5.0),
            ("1e3", 1000.0),
            ("1e", 1.0),
            ("1e+", 1.0),
            ("2.5E-1x", 0.25),
            ("1.5abc", 1.5),
            ("1,5", 1.0),
            ("abc", 0.0),
            ("", 0.0),
            ("-", 0.0),
            (".", 0.0),
            ("e5", 0.0),
            ("0x10", 16.0),
            ("0x1.8p1", 3.0),
            ("0x.8", 0.5),
            ("0x", 0.0),
            ("0xg", 0.0),
            ("  7", 7.0),
        ];
        for (text, want) in cases {
            assert_eq!(atof(text), want, "atof({text:?})");
        }
        assert!(atof("nan").is_nan() && atof("-NaN(123)").is_nan());
        assert_eq!(atof("inf"), f64::INFINITY);
        assert_eq!(atof("-Infinity"), f64::NEG_INFINITY);
        assert_eq!(atof("infx"), f64::INFINITY);
        assert_eq!(atof("1e999"), f64::INFINITY);
        assert_eq!(atof("-1e999"), f64::NEG_INFINITY);
        assert_eq!(atof("1e-999"), 0.0);
    }
}
