//! Speed of the whole pipeline (parse, normalise, resample, retarget) in output frames per second on
//! one core. Run with `cargo bench -p spark-motions`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use spark_motions::nao::NaoModel;
use spark_motions::retarget::{RetargetOptions, retarget_bvh};

fn pipeline(c: &mut Criterion) {
    let model = NaoModel::load(0).expect("model");
    let mut g = c.benchmark_group("retarget");
    g.sample_size(10);
    for f in [
        "cmu_02_01_walk_mb.bvh",
        "cmu_13_29_squats_mb_excerpt.bvh",
        "fair1_wave_hello_animdrawings.bvh",
    ] {
        let p = format!("{}/../../shared/mocap/{f}", env!("CARGO_MANIFEST_DIR"));
        let Ok(text) = std::fs::read_to_string(&p) else {
            continue;
        };
        let bvh = spark_motions::bvh::parse(&text).expect("bvh");
        let frames = retarget_bvh(&bvh, &model, &RetargetOptions::default())
            .expect("clip")
            .frames
            .len();
        g.throughput(Throughput::Elements(frames as u64));
        g.bench_function(f, |b| {
            b.iter(|| {
                let bvh = spark_motions::bvh::parse(&text).expect("bvh");
                retarget_bvh(&bvh, &model, &RetargetOptions::default()).expect("clip")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, pipeline);
criterion_main!(benches);
