//! Runs the benchmark's parse, format or bare s-expression parse a given number of times, for
//! instruction counts that do not depend on machine load:
//!
//! ```text
//! valgrind --tool=callgrind target/release/examples/perception_instructions parse 1000
//! ```
//!
//! Subtracting the count of a run with 0 iterations leaves the per-message cost.

use std::hint::black_box;

use spark_protocol::agent::Perception;

#[path = "../benches/common/fixture.rs"]
mod fixture;

fn main() {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or_else(|| "parse".to_owned());
    let times: usize = args.next().and_then(|n| n.parse().ok()).unwrap_or(1000);
    let perception = fixture::full_perception();
    let text = perception.to_string();
    let mut out = String::with_capacity(4096);
    for _ in 0..times {
        match what.as_str() {
            "parse" => {
                black_box(Perception::parse(black_box(text.as_bytes())).ok());
            }
            "format" => {
                out.clear();
                black_box(&perception).write(&mut out);
                black_box(out.len());
            }
            "tape" => {
                let doc = spark_protocol::Document::parse(black_box(&text));
                black_box(doc.map(|d| d.roots().count()).ok());
            }
            other => {
                eprintln!("usage: perception_instructions parse|format|tape [TIMES] (not {other})");
                std::process::exit(2);
            }
        }
    }
}
