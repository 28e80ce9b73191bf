//! Parse and format one full Nao perception with vision (about 1.5 KB), the message every agent
//! handles every cycle. Target: parse ≤ 2 µs, format ≤ 1 µs on one core.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use spark_protocol::agent::Perception;

#[path = "common/fixture.rs"]
mod fixture;

use fixture::full_perception;

fn bench(c: &mut Criterion) {
    let perception = full_perception();
    let text = perception.to_string();
    eprintln!("perception: {} bytes", text.len());
    assert_eq!(
        Perception::parse(text.as_bytes()).unwrap().to_string(),
        text
    );

    let mut group = c.benchmark_group("perception");
    group.throughput(Throughput::Bytes(text.len() as u64));
    group.bench_function("parse", |b| {
        b.iter(|| Perception::parse(black_box(text.as_bytes())).unwrap())
    });
    let mut out = String::with_capacity(4096);
    group.bench_function("format", |b| {
        b.iter(|| {
            out.clear();
            black_box(&perception).write(&mut out);
            black_box(out.len())
        })
    });
    let mut bytes: Vec<u8> = Vec::with_capacity(4096);
    group.bench_function("format_bytes", |b| {
        b.iter(|| {
            bytes.clear();
            black_box(&perception).write_bytes(&mut bytes);
            black_box(bytes.len())
        })
    });
    group.bench_function("sexp_tape_only", |b| {
        b.iter(|| {
            spark_protocol::Document::parse(black_box(&text))
                .unwrap()
                .roots()
                .count()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
