//! The number writers against the C library itself: SimSpark prints with `printf`-family
//! functions, so glibc's `snprintf` is the reference.
#![allow(unsafe_code)]

use proptest::prelude::*;
use spark_protocol::number::{parse_f64, write_f2, write_g6};

fn c_format(format: &std::ffi::CStr, value: f64) -> String {
    let mut buf = [0u8; 512];
    // SAFETY: the buffer is large enough for any %.2f of |v| < 1e300 or %g, snprintf
    // truncates otherwise, and the format takes exactly one double.
    let n = unsafe { libc::snprintf(buf.as_mut_ptr().cast(), buf.len(), format.as_ptr(), value) };
    String::from_utf8_lossy(&buf[..(n.max(0) as usize).min(buf.len() - 1)]).into_owned()
}

fn ours(write: fn(&mut String, f64), value: f64) -> String {
    let mut s = String::new();
    write(&mut s, value);
    s
}

fn interesting_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>(),
        -1000.0..1000.0f64,
        -1.0..1.0f64,
        // Values that sit on or next to a tie at two decimals.
        (-100_000i64..100_000).prop_map(|k| k as f64 / 200.0),
        (-100_000i64..100_000, -3i64..=3)
            .prop_map(|(k, d)| f64::from_bits(((k as f64 / 200.0).to_bits() as i64 + d) as u64)),
        (-1e7..1e7f64),
        (-1e13..1e13f64),
        (1e7..1e13f64).prop_map(|v| (v * 200.0).round() / 200.0),
        (-1e-3..1e-3f64),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn f2_is_printf_f2(v in interesting_f64()) {
        prop_assert_eq!(ours(write_f2, v), c_format(c"%.2f", v));
        // A byte buffer takes whole words (`Sink::push_word`), a String byte by byte; both
        // append to what is already there.
        let mut bytes = b"x".to_vec();
        write_f2(&mut bytes, v);
        prop_assert_eq!(String::from_utf8(bytes).unwrap(), format!("x{}", c_format(c"%.2f", v)));
    }

    #[test]
    fn g6_is_printf_g(v in interesting_f64()) {
        prop_assert_eq!(ours(write_g6, v), c_format(c"%g", v));
    }

    #[test]
    fn parse_reads_what_the_writers_write(v in interesting_f64().prop_filter("finite", |v| v.is_finite())) {
        let text = c_format(c"%.17g", v);
        prop_assert_eq!(parse_f64(&text).map(f64::to_bits), Some(v.to_bits()));
        let text = ours(write_f2, v);
        prop_assert_eq!(parse_f64(&text), text.parse::<f64>().ok());
    }
}
