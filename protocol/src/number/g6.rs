//! The common case of `%g` (6 significant digits) without the formatting machinery: a finite,
//! non-zero value between 1e-17 and 1e27 whose rounding to 6 digits is not in doubt.
//!
//! Scaling by an exact power of ten is one correctly rounded operation, so the scaled value is
//! within half an ulp (below 2^-33 for values under 2^20) of the exact one, and its nearest
//! integer is the exactly rounded 6-digit mantissa unless the scaled value is within that
//! distance of a half. Those values, and everything outside the range, take the exact path.

use super::{DIGIT_PAIRS, EXACT_POW10, TWO_52};

/// 10^-17 to 10^27 as the nearest doubles, for finding the decimal exponent.
const POW10_FROM_MINUS_17: [f64; 45] = [
    1e-17, 1e-16, 1e-15, 1e-14, 1e-13, 1e-12, 1e-11, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4,
    1e-3, 1e-2, 1e-1, 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13,
    1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22, 1e23, 1e24, 1e25, 1e26, 1e27,
];

/// How far from a half the scaled value must be for its rounding to be certain: more than
/// half an ulp of a value below 2^20.
const MARGIN: f64 = 2e-10;

/// `%g` of `value`: the bytes and their number (at most 12, as in `-0.000123457` or
/// `-1.23457e-17`), or `None` when the exact formatter must decide.
pub(super) fn short_g6(value: f64) -> Option<([u8; 16], usize)> {
    let magnitude = value.abs();
    if !(1e-17..1e27).contains(&magnitude) {
        return None;
    }
    // floor(log10(magnitude)) from the binary exponent (78913 / 2^18 is log10(2) to 6 digits),
    // then one step up if the power of ten was passed.
    let binary_exponent = ((magnitude.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    let mut exponent = (binary_exponent * 78913) >> 18;
    let next = POW10_FROM_MINUS_17.get(usize::try_from(exponent + 18).ok()?)?;
    if magnitude >= *next {
        exponent += 1;
    }
    let scale = 5 - exponent;
    let scaled = if scale >= 0 {
        magnitude * EXACT_POW10.get(scale as usize)?
    } else {
        magnitude / EXACT_POW10.get((-scale) as usize)?
    };
    let shifted = scaled + TWO_52;
    let offset = scaled - (shifted - TWO_52);
    if offset.abs() >= 0.5 - MARGIN {
        return None;
    }
    let mantissa = (shifted.to_bits() - TWO_52.to_bits()) as usize;
    // Rounding up to 10^6, or an exponent estimate off at a power of ten: the exact path.
    if !(100_000..1_000_000).contains(&mantissa) {
        return None;
    }
    let mut digits = [0u8; 6];
    for (i, pair) in [mantissa / 10_000, mantissa / 100 % 100, mantissa % 100]
        .into_iter()
        .enumerate()
    {
        digits[2 * i] = DIGIT_PAIRS[2 * pair];
        digits[2 * i + 1] = DIGIT_PAIRS[2 * pair + 1];
    }
    // Significant digits once trailing zeros go (the first digit is never 0).
    let significant = 6 - digits
        .iter()
        .rev()
        .take_while(|&&d| d == b'0')
        .count()
        .min(5);

    let mut out = Bytes::default();
    if value.is_sign_negative() {
        out.push(b'-');
    }
    if (-4..6).contains(&exponent) {
        if exponent >= 0 {
            let whole = exponent as usize + 1;
            out.extend(&digits[..whole]);
            if significant > whole {
                out.push(b'.');
                out.extend(&digits[whole..significant]);
            }
        } else {
            out.extend(b"0.");
            out.extend(&b"000"[..(-exponent - 1) as usize]);
            out.extend(&digits[..significant]);
        }
    } else {
        out.push(digits[0]);
        if significant > 1 {
            out.push(b'.');
            out.extend(&digits[1..significant]);
        }
        out.push(b'e');
        out.push(if exponent < 0 { b'-' } else { b'+' });
        let e = exponent.unsigned_abs() as usize;
        out.extend(&DIGIT_PAIRS[2 * e..2 * e + 2]);
    }
    Some((out.buf, out.len))
}

/// A 16-byte buffer that ignores what does not fit (nothing here writes more than 12).
#[derive(Default)]
struct Bytes {
    buf: [u8; 16],
    len: usize,
}

impl Bytes {
    fn push(&mut self, b: u8) {
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
    }

    fn extend(&mut self, bytes: &[u8]) {
        bytes.iter().for_each(|&b| self.push(b));
    }
}
