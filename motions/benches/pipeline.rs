//! Pipeline speed bench.
fn main() {}
