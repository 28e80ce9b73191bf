//! The tilt the actor sees, estimated from GYR and ACC alone, follows the server's ground truth
//! while the robot plays a clip that tilts its torso (the CMU squats lean 28° forward).

use std::path::Path;
use std::sync::Arc;

use spark_agent::env::Env;
use spark_agent::servers::{ServerProcess, ServerSpec};
use spark_agent::train::RunSettings;
use spark_agent::train::settings::ClipSource;
use spark_motions::nao::NaoModel;
use spark_motions::retarget::{RetargetOptions, retarget_bvh};

#[test]
fn the_estimated_tilt_follows_the_ground_truth() {
    let src = format!(
        "{}/../../shared/mocap/cmu_13_29_squats_mb_excerpt.bvh",
        env!("CARGO_MANIFEST_DIR")
    );
    if !Path::new(&src).exists() {
        eprintln!("shared clips not available");
        return;
    }
    let b = spark_motions::bvh::parse(&std::fs::read_to_string(&src).unwrap()).unwrap();
    let model = NaoModel::load(0).unwrap();
    let clip = retarget_bvh(&b, &model, &RetargetOptions::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("squats.json");
    clip.save(&path).unwrap();
    let mut settings = RunSettings::new(ClipSource::File(path));
    settings.max_steps = clip.frames.len();
    let server = ServerProcess::spawn(&ServerSpec {
        binary: spark_e2e::server_binary(),
        flags: Vec::new(),
        log: None,
    })
    .unwrap();
    let mut config = settings.env_config(None);
    config.agent = server.agent;
    config.monitor = server.monitor;
    let mut env = Env::new(config, Arc::new(settings.reference().unwrap()), 0);
    env.reset_at(0).unwrap();
    let zero = vec![0.0f32; env.action_len()];
    let (mut sum, mut worst, mut steps, mut deepest) = (0.0, 0.0f64, 0, 0.0f64);
    loop {
        let step = env.step(&zero).unwrap();
        let s = env.sensed().unwrap();
        assert!(s.truth, "the test server sends ground truth");
        let e = (s.attitude.tilt_deg() - s.tilt_deg()).abs();
        sum += e;
        worst = worst.max(e);
        deepest = deepest.max(s.tilt_deg());
        steps += 1;
        if step.done {
            break;
        }
    }
    let mean = sum / steps as f64;
    println!(
        "{steps} steps, torso tilt up to {deepest:.1}°, estimate off by {mean:.2}° on average, {worst:.2}° at most"
    );
    assert!(
        deepest > 20.0,
        "the clip should tilt the torso: {deepest:.1}°"
    );
    assert!(
        mean < 2.0 && worst < 6.0,
        "mean {mean:.2}°, worst {worst:.2}°"
    );
}
