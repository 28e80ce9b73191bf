//! Bare physics step rate (work in progress).
fn main() {}
