//! Property tests: the parser never panics, the expression evaluator agrees with a reference.

use proptest::prelude::*;
use spark_rsg::eval::{Value, evaluate};

#[derive(Debug, Clone)]
enum E {
    N(i32),
    Neg(Box<E>),
    Bin(char, Box<E>, Box<E>),
}

impl E {
    fn text(&self) -> String {
        match self {
            E::N(n) => n.to_string(),
            E::Neg(e) => format!("-{}", e.text_atom()),
            E::Bin(op, a, b) => format!("({} {op} {})", a.text(), b.text()),
        }
    }
    fn text_atom(&self) -> String {
        match self {
            E::N(n) if *n < 0 => format!("({n})"),
            E::N(_) => self.text(),
            _ => format!("({})", self.text()),
        }
    }
    fn value(&self) -> Option<f64> {
        Some(match self {
            E::N(n) => f64::from(*n),
            E::Neg(e) => -e.value()?,
            E::Bin(op, a, b) => {
                let (x, y) = (a.value()?, b.value()?);
                let r = match op {
                    '+' => x + y,
                    '-' => x - y,
                    '*' => x * y,
                    _ => x / y,
                };
                if !r.is_finite() {
                    return None;
                }
                r
            }
        })
    }
}

fn expr() -> impl Strategy<Value = E> {
    let leaf = (-50i32..50).prop_map(E::N);
    leaf.prop_recursive(5, 32, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|e| E::Neg(Box::new(e))),
            (
                prop::sample::select(vec!['+', '-', '*', '/']),
                inner.clone(),
                inner
            )
                .prop_map(|(op, a, b)| E::Bin(op, Box::new(a), Box::new(b))),
        ]
    })
}

proptest! {
    #[test]
    fn parser_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let _ = spark_rsg::parse_bytes("fuzz", &bytes);
    }

    #[test]
    fn parser_never_panics_on_rsg_like_text(s in "(\\(RSG 0 1\\) )?[()a-z$'\";\n 0-9.\\-]{0,200}") {
        if let Ok(tree) = spark_rsg::parse(&s) {
            let _ = spark_rsg::eval_source(&spark_rsg::SearchPath::new(), "fuzz", &s, &[]);
            let _ = tree;
        }
    }

    #[test]
    fn evaluator_matches_reference(e in expr()) {
        let got = evaluate(&e.text());
        match e.value() {
            Some(want) => match got {
                Ok(Value::Number(n)) => prop_assert!((n - want).abs() <= 1e-9 * want.abs().max(1.0), "{} = {n}, want {want}", e.text()),
                other => prop_assert!(false, "{} gave {other:?}", e.text()),
            },
            None => prop_assert!(got.is_err()),
        }
    }

    #[test]
    fn precedence_without_parentheses(a in -20i32..20, b in -20i32..20, c in 1i32..20) {
        let text = format!("{a} + {b} * {c} - {a} / {c}");
        let want = f64::from(a) + f64::from(b) * f64::from(c) - f64::from(a) / f64::from(c);
        prop_assert_eq!(evaluate(&text), Ok(Value::Number(want)));
    }
}
