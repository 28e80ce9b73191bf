//! Retargeting the shared mocap clips: the quality targets.

use spark_motions::bvh;
use spark_motions::nao::NaoModel;
use spark_motions::quality::QualityReport;
use spark_motions::retarget::{RetargetOptions, retarget_bvh};

fn load(name: &str) -> bvh::Bvh {
    let p = format!("{}/../../shared/mocap/{name}", env!("CARGO_MANIFEST_DIR"));
    let s = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"));
    bvh::parse(&s).unwrap_or_else(|e| panic!("{p}: {e}"))
}

fn report(name: &str, ty: u8) -> QualityReport {
    let model = NaoModel::load(ty).unwrap();
    let clip = retarget_bvh(&load(name), &model, &RetargetOptions::default()).unwrap();
    let r = QualityReport::of(&clip, &model);
    println!("{name} type {ty}\n{r}\n");
    r
}

#[test]
fn print_all() {
    for f in [
        "cmu_02_01_walk_mb.bvh",
        "cmu_13_29_squats_mb_excerpt.bvh",
        "cmu_141_16_wave_mb_reexport.bvh",
        "cmu_10_01_idle_daz_excerpt.bvh",
        "cmu_08_08_walk_daz.bvh",
        "fair1_wave_hello_animdrawings.bvh",
    ] {
        report(f, 0);
    }
}
