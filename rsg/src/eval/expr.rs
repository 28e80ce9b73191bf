//! The tiny Ruby subset used inside `(eval ...)`.
//!
//! Grammar (usual precedence, left associative):
//! `expr := term (('+'|'-') term)*`, `term := unary (('*'|'/') unary)*`,
//! `unary := ('-'|'+') unary | postfix`, `postfix := primary ('[' expr ']')*`,
//! `primary := number | 'string' | true | false | Name(.Name)* | '(' expr ')'`.
//! All arithmetic is in `f64`: Ruby's integer division is not reproduced
//! (no scene file divides two integers).

use thiserror::Error;

use crate::tables::{NAO_TYPES, TableValue, namespace_value};

/// An expression failure.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ExprError {
    /// A character that cannot start a token.
    #[error("unexpected character '{0}'")]
    BadChar(char),
    /// The expression ended too early.
    #[error("unexpected end of expression")]
    UnexpectedEnd,
    /// A token where another was expected.
    #[error("unexpected token '{0}'")]
    UnexpectedToken(String),
    /// An unknown name such as `Soccer.NoSuchVar`.
    #[error("unknown name '{0}'")]
    UnknownName(String),
    /// An index into `NaoType` that has no row, or a key the row lacks.
    #[error("no entry {0}")]
    NoEntry(String),
    /// Arithmetic on something that is not a number.
    #[error("type error: {0}")]
    Type(String),
    /// Division by zero or another non-finite result.
    #[error("arithmetic result is not finite")]
    NotFinite,
    /// Nesting too deep.
    #[error("expression nests too deeply")]
    TooDeep,
}

/// A value computed by an expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A float.
    Number(f64),
    /// A boolean.
    Bool(bool),
    /// A string literal.
    Str(String),
    /// The `NaoType` table itself.
    NaoTypes,
    /// One row `NaoType[i]`.
    NaoTypeRow(usize),
}

impl Value {
    /// The string form used as a parameter (Ruby's `to_s`).
    pub fn to_param(&self) -> String {
        match self {
            Value::Number(n) => format_number(*n),
            Value::Bool(b) => b.to_string(),
            Value::Str(s) => s.clone(),
            Value::NaoTypes => "NaoType".to_string(),
            Value::NaoTypeRow(i) => format!("NaoType[{i}]"),
        }
    }
}

/// Formats a float like Ruby's `Float#to_s` for ordinary magnitudes
/// (`15.0`, `-0.055`), keeping full round-trip precision.
pub fn format_number(n: f64) -> String {
    if n.is_finite() && n.fract() == 0.0 && n.abs() < 1e16 {
        format!("{n:.1}")
    } else {
        format!("{n}")
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Str(String),
    Op(char),
}

fn lex(src: &str) -> Result<Vec<Tok>, ExprError> {
    let chars: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(&c) = chars.get(i) {
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            let start = i;
            while chars
                .get(i)
                .is_some_and(|d| d.is_ascii_digit() || *d == '.' || *d == '_')
            {
                i += 1;
            }
            if chars.get(i).is_some_and(|e| *e == 'e' || *e == 'E') {
                let mut j = i + 1;
                if chars.get(j).is_some_and(|s| *s == '+' || *s == '-') {
                    j += 1;
                }
                if chars.get(j).is_some_and(|d| d.is_ascii_digit()) {
                    i = j;
                    while chars.get(i).is_some_and(|d| d.is_ascii_digit()) {
                        i += 1;
                    }
                }
            }
            let text: String = chars
                .get(start..i)
                .unwrap_or(&[])
                .iter()
                .filter(|c| **c != '_')
                .collect();
            let n = text
                .parse::<f64>()
                .map_err(|_| ExprError::UnexpectedToken(text.clone()))?;
            out.push(Tok::Num(n));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while chars
                .get(i)
                .is_some_and(|d| d.is_alphanumeric() || *d == '_' || *d == '.')
            {
                i += 1;
            }
            out.push(Tok::Name(
                chars.get(start..i).unwrap_or(&[]).iter().collect(),
            ));
        } else if c == '\'' || c == '"' {
            let start = i + 1;
            let mut j = start;
            while chars.get(j).is_some_and(|d| *d != c) {
                j += 1;
            }
            if j >= chars.len() {
                return Err(ExprError::UnexpectedEnd);
            }
            out.push(Tok::Str(
                chars.get(start..j).unwrap_or(&[]).iter().collect(),
            ));
            i = j + 1;
        } else if "+-*/()[]".contains(c) {
            out.push(Tok::Op(c));
            i += 1;
        } else {
            return Err(ExprError::BadChar(c));
        }
    }
    Ok(out)
}

const MAX_DEPTH: usize = 64;

struct P {
    toks: Vec<Tok>,
    pos: usize,
    depth: usize,
}

impl P {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos)
    }

    fn bump(&mut self) -> Option<Tok> {
        let t = self.toks.get(self.pos).cloned();
        self.pos += 1;
        t
    }

    fn expect(&mut self, c: char) -> Result<(), ExprError> {
        match self.bump() {
            Some(Tok::Op(o)) if o == c => Ok(()),
            Some(t) => Err(ExprError::UnexpectedToken(show(&t))),
            None => Err(ExprError::UnexpectedEnd),
        }
    }

    fn enter(&mut self) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            Err(ExprError::TooDeep)
        } else {
            Ok(())
        }
    }

    fn expr(&mut self) -> Result<Value, ExprError> {
        self.enter()?;
        let mut acc = self.term()?;
        while let Some(Tok::Op(op @ ('+' | '-'))) = self.peek().cloned() {
            self.pos += 1;
            let rhs = self.term()?;
            acc = arith(op, &acc, &rhs)?;
        }
        self.depth -= 1;
        Ok(acc)
    }

    fn term(&mut self) -> Result<Value, ExprError> {
        let mut acc = self.unary()?;
        while let Some(Tok::Op(op @ ('*' | '/'))) = self.peek().cloned() {
            self.pos += 1;
            let rhs = self.unary()?;
            acc = arith(op, &acc, &rhs)?;
        }
        Ok(acc)
    }

    fn unary(&mut self) -> Result<Value, ExprError> {
        match self.peek() {
            Some(Tok::Op('-')) => {
                self.pos += 1;
                self.enter()?;
                let v = self.unary()?;
                self.depth -= 1;
                arith('*', &Value::Number(-1.0), &v)
            }
            Some(Tok::Op('+')) => {
                self.pos += 1;
                self.enter()?;
                let v = self.unary()?;
                self.depth -= 1;
                number(&v).map(Value::Number)
            }
            _ => self.postfix(),
        }
    }

    fn postfix(&mut self) -> Result<Value, ExprError> {
        let mut v = self.primary()?;
        while let Some(Tok::Op('[')) = self.peek() {
            self.pos += 1;
            let key = self.expr()?;
            self.expect(']')?;
            v = index(&v, &key)?;
        }
        Ok(v)
    }

    fn primary(&mut self) -> Result<Value, ExprError> {
        match self.bump() {
            Some(Tok::Num(n)) => Ok(Value::Number(n)),
            Some(Tok::Str(s)) => Ok(Value::Str(s)),
            Some(Tok::Name(name)) => lookup(&name),
            Some(Tok::Op('(')) => {
                let v = self.expr()?;
                self.expect(')')?;
                Ok(v)
            }
            Some(t) => Err(ExprError::UnexpectedToken(show(&t))),
            None => Err(ExprError::UnexpectedEnd),
        }
    }
}

fn show(t: &Tok) -> String {
    match t {
        Tok::Num(n) => format_number(*n),
        Tok::Name(s) => s.clone(),
        Tok::Str(s) => format!("'{s}'"),
        Tok::Op(c) => c.to_string(),
    }
}

fn lookup(name: &str) -> Result<Value, ExprError> {
    match name {
        "true" => return Ok(Value::Bool(true)),
        "false" => return Ok(Value::Bool(false)),
        "NaoType" => return Ok(Value::NaoTypes),
        _ => {}
    }
    let (ns, var) = name
        .split_once('.')
        .ok_or_else(|| ExprError::UnknownName(name.to_string()))?;
    match namespace_value(ns, var) {
        Some(TableValue::Number(n)) => Ok(Value::Number(n)),
        Some(TableValue::Bool(b)) => Ok(Value::Bool(b)),
        None => Err(ExprError::UnknownName(name.to_string())),
    }
}

fn index(v: &Value, key: &Value) -> Result<Value, ExprError> {
    match (v, key) {
        (Value::NaoTypes, Value::Number(n)) => {
            let i = *n;
            if i >= 0.0 && i.fract() == 0.0 && (i as usize) < NAO_TYPES.len() {
                Ok(Value::NaoTypeRow(i as usize))
            } else {
                Err(ExprError::NoEntry(format!("NaoType[{}]", format_number(i))))
            }
        }
        (Value::NaoTypeRow(i), Value::Str(k)) => {
            let row = NAO_TYPES
                .get(*i)
                .ok_or_else(|| ExprError::NoEntry(format!("NaoType[{i}]")))?;
            match row.get(k) {
                Some(TableValue::Number(n)) => Ok(Value::Number(n)),
                Some(TableValue::Bool(b)) => Ok(Value::Bool(b)),
                None => Err(ExprError::NoEntry(format!("NaoType[{i}]['{k}']"))),
            }
        }
        _ => Err(ExprError::Type(format!(
            "cannot index {} with {}",
            v.to_param(),
            key.to_param()
        ))),
    }
}

fn number(v: &Value) -> Result<f64, ExprError> {
    match v {
        Value::Number(n) => Ok(*n),
        other => Err(ExprError::Type(format!(
            "{} is not a number",
            other.to_param()
        ))),
    }
}

fn arith(op: char, a: &Value, b: &Value) -> Result<Value, ExprError> {
    let (x, y) = (number(a)?, number(b)?);
    let r = match op {
        '+' => x + y,
        '-' => x - y,
        '*' => x * y,
        _ => x / y,
    };
    if r.is_finite() {
        Ok(Value::Number(r))
    } else {
        Err(ExprError::NotFinite)
    }
}

/// Evaluates an expression string.
pub fn evaluate(src: &str) -> Result<Value, ExprError> {
    let toks = lex(src)?;
    let mut p = P {
        toks,
        pos: 0,
        depth: 0,
    };
    let v = p.expr()?;
    match p.peek() {
        None => Ok(v),
        Some(t) => Err(ExprError::UnexpectedToken(show(t))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn num(s: &str) -> f64 {
        match evaluate(s).unwrap() {
            Value::Number(n) => n,
            v => panic!("{v:?}"),
        }
    }

    #[test]
    fn arithmetic() {
        assert_eq!(num("1 + 2 * 3"), 7.0);
        assert_eq!(num("(1 + 2) * 3"), 9.0);
        assert_eq!(num("-1* 15.3"), -15.3);
        assert_eq!(num("-1 * -2"), 2.0);
        assert_eq!(num("8 / 2 / 2"), 2.0);
        assert_eq!(num("1e-8 * 2"), 2e-8);
        assert_eq!(num("+3"), 3.0);
        assert!(evaluate("1 / 0").is_err());
        assert!(evaluate("1 +").is_err());
        assert!(evaluate("1 2").is_err());
    }

    #[test]
    fn lookups() {
        assert_eq!(num("Soccer.PenaltyWidth + Soccer.GoalWidth"), 3.9 + 2.1);
        assert_eq!(evaluate("Nao.UseTexture").unwrap(), Value::Bool(true));
        assert_eq!(
            evaluate("NaoType[ 4 ]['UseToe']").unwrap(),
            Value::Bool(true)
        );
        assert_eq!(num("NaoType[ 3 ]['Hip1RelTorso_X']"), 0.072954143);
        assert!(evaluate("NaoType[ 5 ]['UseToe']").is_err());
        assert!(evaluate("NaoType[ 0 ]['ToeLength']").is_err());
        assert!(evaluate("Soccer.Nope").is_err());
    }

    #[test]
    fn formatting() {
        assert_eq!(format_number(15.0), "15.0");
        assert_eq!(format_number(-0.055), "-0.055");
        assert_eq!(evaluate("Nao.UseTexture").unwrap().to_param(), "true");
    }
}
