//! Reading and writing numbers the way SimSpark does.
//!
//! SimSpark prints every float in an agent message with C's `%.2f` and every float in a monitor
//! message with a C++ stream's default format (`%g`, 6 significant digits). Both writers here
//! reproduce those byte for byte, including C's `-0.00` for small negative values and
//! round-half-to-even on the exact binary value.
//!
//! On input SimSpark uses C's `atof`, which turns garbage into 0 and accepts `nan` and `inf`.
//! [`parse_f64`] accepts only a decimal number (optionally signed, with optional fraction and
//! exponent): perceptions and trainer commands are read with it, so a typo there is an error.
//! Agent commands are read as SimSpark reads them, with [`atof`] where a number is not a plain
//! decimal (and a warning naming what was forgiven, see `agent::command`).

use std::fmt::Write as _;

mod atof;
mod g6;

pub use atof::atof;

/// "00" to "99", for writing two digits at once.
const DIGIT_PAIRS: [u8; 200] = {
    let mut table = [0u8; 200];
    let mut i = 0;
    while i < 100 {
        table[2 * i] = b'0' + (i / 10) as u8;
        table[2 * i + 1] = b'0' + (i % 10) as u8;
        i += 1;
    }
    table
};

/// "00" to "99" as little-endian pairs of ASCII digits (the tens digit in the low byte), for
/// assembling a short number in a register.
const DIGIT_PAIRS_LE: [u16; 100] = {
    let mut table = [0u16; 100];
    let mut i = 0;
    while i < 100 {
        table[i] = (b'0' + (i / 10) as u8) as u16 | (((b'0' + (i % 10) as u8) as u16) << 8);
        i += 1;
    }
    table
};

/// 0 to 999 in ASCII without leading zeros and followed by the decimal point, first digit in
/// the low byte, with the number of those bytes. 1024 entries so that an index masked with
/// 1023 needs no bounds check.
const WHOLE_AND_POINT: [(u32, u8); 1024] = {
    let mut table = [(0u32, 0u8); 1024];
    let mut i = 0;
    while i < 1000 {
        let (h, t, o) = ((i / 100) as u32, (i / 10 % 10) as u32, (i % 10) as u32);
        let (zero, point) = (b'0' as u32, b'.' as u32);
        table[i] = if i >= 100 {
            (
                (zero + h) | ((zero + t) << 8) | ((zero + o) << 16) | (point << 24),
                4,
            )
        } else if i >= 10 {
            ((zero + t) | ((zero + o) << 8) | (point << 16), 3)
        } else {
            ((zero + o) | (point << 8), 2)
        };
        i += 1;
    }
    table
};

/// 2^52: adding it to a smaller non-negative double rounds that to an integer (the spacing of
/// doubles from 2^52 to 2^53 is 1), which can then be read from the sum's bits.
const TWO_52: f64 = 4_503_599_627_370_496.0;

/// Powers of ten that an `f64` holds exactly (10^0 ..= 10^22).
const EXACT_POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a decimal number: `[+-]digits[.digits][(e|E)[+-]digits]`, also `.5` and `5.`.
///
/// Returns `None` for anything else, including `nan`, `inf`, hexadecimal floats and numbers too
/// large for an `f64` (`1e999`), so every value it returns is finite. The result is correctly
/// rounded. Plain decimals with at most 15 significant digits (everything SimSpark
/// and agents write) take a fast exact path: the digits as an integer divided by a power of ten,
/// both exact in an `f64`, gives the correctly rounded quotient (Clinger's fast path).
pub fn parse_f64(text: &str) -> Option<f64> {
    match parse_decimal_prefix(text.as_bytes()) {
        Some((value, len)) if len == text.len() => Some(value),
        // An exponent, many digits or garbage: the full grammar decides.
        _ => parse_f64_slow(text),
    }
}

/// Reads a plain decimal (`[+-]digits[.digits]`, at most 15 significant digits) at the start
/// of `bytes` and returns it with the number of bytes it took. `None` when there is no such
/// prefix or it needs the slow path; the caller checks what follows.
pub(crate) fn parse_decimal_prefix(bytes: &[u8]) -> Option<(f64, usize)> {
    let (negative, start) = match bytes.first() {
        Some(b'-') => (true, 1),
        Some(b'+') => (false, 1),
        _ => (false, 0),
    };
    let mut mantissa: u64 = 0;
    let mut digits = 0u32;
    let mut fraction_digits = 0u32;
    let mut seen_dot = false;
    let mut len = start;
    for &b in &bytes[start..] {
        match b {
            b'0'..=b'9' => {
                mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(b - b'0'));
                digits += 1;
                fraction_digits += u32::from(seen_dot);
            }
            b'.' if !seen_dot => seen_dot = true,
            _ => break,
        }
        len += 1;
    }
    if digits == 0 || digits > 15 {
        return None;
    }
    let value = mantissa as f64 / EXACT_POW10[fraction_digits as usize];
    Some((if negative { -value } else { value }, len))
}

/// The full grammar, with the standard library doing the rounding.
fn parse_f64_slow(text: &str) -> Option<f64> {
    let bytes = text.as_bytes();
    let mut i = usize::from(matches!(bytes.first(), Some(b'+' | b'-')));
    let int_start = i;
    while bytes.get(i).is_some_and(u8::is_ascii_digit) {
        i += 1;
    }
    let mut any_digit = i > int_start;
    if bytes.get(i) == Some(&b'.') {
        i += 1;
        let frac_start = i;
        while bytes.get(i).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
        any_digit |= i > frac_start;
    }
    if !any_digit {
        return None;
    }
    if matches!(bytes.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(bytes.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        let exp_start = i;
        while bytes.get(i).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
        if i == exp_start {
            return None;
        }
    }
    if i != bytes.len() {
        return None;
    }
    // `1e999` is grammatical but overflows: refuse it like `inf`.
    text.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Parses a decimal integer (`[+-]digits`) that fits an `i64`.
pub fn parse_i64(text: &str) -> Option<i64> {
    let digits = text.strip_prefix(['+', '-']).unwrap_or(text);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    text.parse::<i64>().ok()
}

/// Where the number writers append: a `String`, or a byte buffer such as the frame about to go
/// on the wire (appending bytes skips the per-character UTF-8 work of `String::push`).
pub trait Sink {
    /// Appends one ASCII byte.
    fn push_ascii(&mut self, byte: u8);
    /// Appends text.
    fn push_text(&mut self, text: &str);

    /// Appends the first `len` bytes (at most 8) of `bytes`, first byte in the lowest bits,
    /// all ASCII. The number writers assemble short numbers in a register and hand them over
    /// whole; the default pushes them one at a time.
    #[inline]
    fn push_word(&mut self, bytes: u64, len: usize) {
        for i in 0..len.min(8) {
            self.push_ascii((bytes >> (8 * i)) as u8);
        }
    }
}

impl Sink for String {
    #[inline]
    fn push_ascii(&mut self, byte: u8) {
        self.push(char::from(byte));
    }

    #[inline]
    fn push_text(&mut self, text: &str) {
        self.push_str(text);
    }
}

impl Sink for Vec<u8> {
    #[inline]
    fn push_ascii(&mut self, byte: u8) {
        self.push(byte);
    }

    #[inline]
    fn push_text(&mut self, text: &str) {
        self.extend_from_slice(text.as_bytes());
    }

    /// One fixed-size 8-byte copy and a shorter length: cheaper than a copy of variable size.
    #[inline]
    fn push_word(&mut self, bytes: u64, len: usize) {
        let keep = self.len() + len.min(8);
        self.extend_from_slice(&bytes.to_le_bytes());
        self.truncate(keep);
    }
}

/// Appends `value` formatted as C's `printf("%.2f", value)`.
///
/// Non-finite values print as C does on Linux (`nan`, `-nan`, `inf`, `-inf`); Spark-RS never
/// sends them, but a writer must not panic on them.
#[inline]
#[doc(alias = "printf")]
pub fn write_f2<S: Sink + ?Sized>(out: &mut S, value: f64) {
    // Inlined at every call: the short case is a few register operations and one store; the
    // rest lives in its own function so that it costs the callers nothing.
    match short_f2(value) {
        Some((word, len)) => out.push_word(word, len),
        None => write_f2_long(out, value),
    }
}

/// `%.2f` of `value` and the ASCII byte `then` as one word and its length, when they fit (a
/// magnitude below 999.9 that rounds unambiguously); `None` otherwise.
#[inline(always)]
pub(crate) fn short_f2_then(value: f64, then: u8) -> Option<(u64, usize)> {
    let (word, len) = short_f2(value)?;
    Some((word | (u64::from(then) << (8 * len)), len + 1))
}

/// [`write_f2`] followed by the ASCII byte `then` (the space or parenthesis after a number):
/// a short number and its separator still fit one word, so they go out in one store.
#[inline(always)]
pub(crate) fn write_f2_then<S: Sink + ?Sized>(out: &mut S, value: f64, then: u8) {
    match short_f2(value) {
        Some((word, len)) => out.push_word(word | (u64::from(then) << (8 * len)), len + 1),
        None => {
            write_f2_long(out, value);
            out.push_ascii(then);
        }
    }
}

/// Rounds `magnitude * 100` to whole hundredths; `None` when that rounding is in doubt.
///
/// Adding 2^52 rounds a smaller non-negative value to the nearest integer (the spacing of
/// doubles there is 1) and the integer is then read from the bits, and the offset from it is
/// exact (Sterbenz): no float-to-integer conversion. The product itself can be off by half an
/// ulp (at most `scaled * 2^-53`), which decides the rounding only when the offset is that
/// close to one half: those values are left to the exact formatter. Needs `magnitude < 1e13`
/// (hundredths below 2^52).
#[inline]
fn hundredths(magnitude: f64) -> Option<u64> {
    let scaled = magnitude * 100.0;
    let shifted = scaled + TWO_52;
    let offset = scaled - (shifted - TWO_52);
    (0.5 - offset.abs() > scaled * 1.2e-16 + 1e-12).then(|| shifted.to_bits() - TWO_52.to_bits())
}

/// `%.2f` of a value below 999.9 in magnitude (every angle, distance and time an agent sees),
/// as a word of bytes and its length; `None` for anything else, NaN included.
///
/// The bound keeps the hundredths below 100 000 (three whole digits) without a second test,
/// and lets the rounding check use one constant: the product `magnitude * 100` is off by at
/// most `99990 * 2^-53 < 1.2e-11`, so an offset from the nearest integer further than 1.3e-11
/// from one half rounds the same way as the exact value would.
#[inline(always)]
fn short_f2(value: f64) -> Option<(u64, usize)> {
    let magnitude = value.abs();
    if magnitude < 999.9 {
        let scaled = magnitude * 100.0;
        let shifted = scaled + TWO_52;
        let offset = scaled - (shifted - TWO_52);
        if offset.abs() < 0.5 - 1.3e-11 {
            let hundredths = (shifted.to_bits() - TWO_52.to_bits()) as u32;
            return Some(short_f2_digits(value.is_sign_negative(), hundredths));
        }
    }
    None
}

/// `write_f2` for large, non-finite and near-half values.
#[inline(never)]
fn write_f2_long<S: Sink + ?Sized>(out: &mut S, value: f64) {
    if !value.is_finite() {
        write_non_finite(out, value);
        return;
    }
    let magnitude = value.abs();
    // Below 1e13 the hundredths fit 2^53 and the fast split is exact.
    if magnitude < 1e13 {
        if let Some(hundredths) = hundredths(magnitude) {
            if value.is_sign_negative() {
                out.push_ascii(b'-');
            }
            push_whole(out, hundredths / 100);
            out.push_ascii(b'.');
            push_pair(out, (hundredths % 100) as usize);
            return;
        }
    }
    // Rust's precision formatting rounds the exact binary value half to even, as glibc does
    // (checked against the C library by a property test).
    let mut exact = String::with_capacity(24);
    let _ = write!(exact, "{value:.2}");
    out.push_text(&exact);
}

/// `[-]D.DD` to `[-]DDD.DD` for `hundredths < 100_000`, as at most 7 bytes in a word (first
/// byte lowest) and its length. No branch depends on the value: angles and distances change
/// their number of digits from one number to the next.
#[inline(always)]
fn short_f2_digits(negative: bool, hundredths: u32) -> (u64, usize) {
    let fraction = u64::from(DIGIT_PAIRS_LE[(hundredths % 100) as usize]);
    let (whole, whole_len) = WHOLE_AND_POINT[(hundredths / 100) as usize & 1023];
    let sign = usize::from(negative);
    let head = (u64::from(whole) << (8 * sign)) | (sign as u64 * u64::from(b'-'));
    let len = sign + usize::from(whole_len);
    (head | (fraction << (8 * len)), len + 2)
}

/// Two decimal digits, `n < 100`.
#[inline]
fn push_pair<S: Sink + ?Sized>(out: &mut S, n: usize) {
    out.push_ascii(DIGIT_PAIRS[2 * n]);
    out.push_ascii(DIGIT_PAIRS[2 * n + 1]);
}

/// A non-negative integer; the short cases (almost every angle and distance) without a loop.
#[inline]
fn push_whole<S: Sink + ?Sized>(out: &mut S, n: u64) {
    match n {
        0..=9 => out.push_ascii(b'0' + n as u8),
        10..=99 => push_pair(out, n as usize),
        100..=999 => {
            out.push_ascii(b'0' + (n / 100) as u8);
            push_pair(out, (n % 100) as usize);
        }
        _ => {
            let mut buf = itoa_buf();
            out.push_text(format_u64(&mut buf, n));
        }
    }
}

/// Appends `value` formatted as a default C++ `ostream` does (`%g`: 6 significant digits,
/// trailing zeros removed, exponent form below 1e-4 and from 1e6 on, at least two exponent
/// digits).
pub fn write_g6<S: Sink + ?Sized>(out: &mut S, value: f64) {
    if !value.is_finite() {
        write_non_finite(out, value);
        return;
    }
    if value == 0.0 {
        out.push_text(if value.is_sign_negative() { "-0" } else { "0" });
        return;
    }
    if let Some((bytes, len)) = g6::short_g6(value) {
        let [low, high] = [&bytes[..8], &bytes[8..]]
            .map(|half| u64::from_le_bytes(half.try_into().unwrap_or_default()));
        out.push_word(low, len.min(8));
        out.push_word(high, len.saturating_sub(8));
        return;
    }
    // Round to 6 significant digits exactly, then lay the digits out by %g's rule.
    let mut sci = String::with_capacity(16);
    let _ = write!(sci, "{value:.5e}");
    let (mantissa, exponent) = match sci.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (sci.as_str(), 0),
    };
    let (negative, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => (true, m),
        None => (false, mantissa),
    };
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    if negative {
        out.push_ascii(b'-');
    }
    if (-4..6).contains(&exponent) {
        if exponent < 0 {
            out.push_text("0.");
            for _ in 0..(-exponent - 1) {
                out.push_ascii(b'0');
            }
            out.push_text(digits.trim_end_matches('0'));
        } else {
            let int_len = (exponent + 1) as usize;
            let (int_part, frac_part) = digits.split_at(int_len.min(digits.len()));
            out.push_text(int_part);
            let frac = frac_part.trim_end_matches('0');
            if !frac.is_empty() {
                out.push_ascii(b'.');
                out.push_text(frac);
            }
        }
    } else {
        let (first, rest) = digits.split_at(1);
        out.push_text(first);
        let rest = rest.trim_end_matches('0');
        if !rest.is_empty() {
            out.push_ascii(b'.');
            out.push_text(rest);
        }
        let mut exp = String::with_capacity(6);
        let _ = write!(
            exp,
            "e{}{:02}",
            if exponent < 0 { '-' } else { '+' },
            exponent.unsigned_abs()
        );
        out.push_text(&exp);
    }
}

fn write_non_finite<S: Sink + ?Sized>(out: &mut S, value: f64) {
    if value.is_nan() {
        out.push_text(if value.is_sign_negative() {
            "-nan"
        } else {
            "nan"
        });
    } else if value > 0.0 {
        out.push_text("inf");
    } else {
        out.push_text("-inf");
    }
}

/// Appends an integer in decimal.
pub fn write_i64<S: Sink + ?Sized>(out: &mut S, value: i64) {
    // Scores, uniform numbers and ids: 0 to 999 from the table, without its decimal point.
    if let Ok(small @ 0..1000) = usize::try_from(value) {
        let (digits, len) = WHOLE_AND_POINT[small];
        out.push_word(u64::from(digits), usize::from(len) - 1);
        return;
    }
    if value < 0 {
        out.push_ascii(b'-');
    }
    let mut buf = itoa_buf();
    out.push_text(format_u64(&mut buf, value.unsigned_abs()));
}

fn itoa_buf() -> [u8; 20] {
    [0; 20]
}

fn format_u64(buf: &mut [u8; 20], mut value: u64) -> &str {
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (value % 10) as u8;
        value /= 10;
        if value == 0 {
            break;
        }
    }
    // The buffer holds only ASCII digits.
    std::str::from_utf8(&buf[i..]).unwrap_or("0")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f2(v: f64) -> String {
        let mut s = String::new();
        write_f2(&mut s, v);
        s
    }

    fn g6(v: f64) -> String {
        let mut s = String::new();
        write_g6(&mut s, v);
        s
    }

    #[test]
    fn f2_matches_c_on_edge_cases() {
        assert_eq!(f2(0.0), "0.00");
        assert_eq!(f2(-0.0), "-0.00");
        assert_eq!(f2(-0.004), "-0.00");
        assert_eq!(f2(0.125), "0.12");
        assert_eq!(f2(0.375), "0.38");
        assert_eq!(f2(1.005), "1.00");
        assert_eq!(f2(9.81), "9.81");
        assert_eq!(f2(-59.99), "-59.99");
        assert_eq!(f2(123456.785), "123456.79");
        assert_eq!(f2(1e20), "100000000000000000000.00");
        assert_eq!(f2(f64::NAN), "nan");
        assert_eq!(f2(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn integers_in_text_and_bytes() {
        for v in [0, 7, 42, 999, 1000, 12345, -1, -999, i64::MIN, i64::MAX] {
            let (mut text, mut bytes) = (String::from("x"), b"x".to_vec());
            write_i64(&mut text, v);
            write_i64(&mut bytes, v);
            assert_eq!(text, format!("x{v}"));
            assert_eq!(bytes, text.as_bytes());
        }
    }

    #[test]
    fn g6_matches_cpp_stream_on_edge_cases() {
        assert_eq!(g6(30.0), "30");
        assert_eq!(g6(0.042), "0.042");
        assert_eq!(g6(-8.742278e-08), "-8.74228e-08");
        assert_eq!(g6(1.91069e-15), "1.91069e-15");
        assert_eq!(g6(-0.0), "-0");
        assert_eq!(g6(0.0417605), "0.0417605");
        assert_eq!(g6(123456.0), "123456");
        assert_eq!(g6(1234567.0), "1.23457e+06");
        assert_eq!(g6(0.0001), "0.0001");
        assert_eq!(g6(0.00001), "1e-05");
        assert_eq!(g6(-1.47685), "-1.47685");
        assert_eq!(g6(999999.5), "1e+06");
    }

    #[test]
    fn parse_accepts_decimals_and_rejects_garbage() {
        assert_eq!(
            parse_f64("-0.00").map(f64::to_bits),
            Some((-0.0f64).to_bits())
        );
        assert_eq!(parse_f64("12.34"), Some(12.34));
        assert_eq!(parse_f64(".5"), Some(0.5));
        assert_eq!(parse_f64("5."), Some(5.0));
        assert_eq!(parse_f64("+1"), Some(1.0));
        assert_eq!(parse_f64("1e-3"), Some(0.001));
        assert_eq!(parse_f64("-8.74228e-08"), Some(-8.74228e-08));
        assert_eq!(
            parse_f64("0.1234567890123456789"),
            Some(0.123_456_789_012_345_68)
        );
        for bad in [
            "", "-", ".", "abc", "nan", "inf", "1.2.3", "1e", "0x10", "1,5", "e5",
        ] {
            assert_eq!(parse_f64(bad), None, "{bad}");
        }
        assert_eq!(parse_i64("-12"), Some(-12));
        assert_eq!(parse_i64("1.0"), None);
        assert_eq!(parse_i64("99999999999999999999"), None);
    }
}
