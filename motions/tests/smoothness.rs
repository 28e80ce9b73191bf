//! No chatter: every shared clip, read at 120 (as recorded), 60, 30 and 24 frames per second,
//! retargets to a clip with at most one reversal per second (a joint step of more than 2° followed
//! directly by one of more than 2° back), the motion a motor can follow.

mod common;

use common::{ALL, decimate, load};
use spark_motions::nao::NaoModel;
use spark_motions::quality::QualityReport;
use spark_motions::retarget::{RetargetOptions, retarget_bvh};

#[test]
fn shared_clips_do_not_chatter_at_any_source_rate() {
    let model = NaoModel::load(0).unwrap();
    let mut worst: Vec<String> = Vec::new();
    for f in ALL {
        let b = load(f);
        // 120 fps sources resampled to 60, 30 and 24 fps (fair1's 119.88 to 23.98).
        for step in [1, 2, 4, 5] {
            let src = decimate(&b, step);
            let clip = retarget_bvh(&src, &model, &RetargetOptions::default()).unwrap();
            let q = QualityReport::of(&clip, &model);
            let s = &q.smoothness;
            let fps = 1.0 / src.frame_time;
            println!(
                "{f} at {fps:.0} fps: {:.2} reversals/s ({}), peak speed {:.0} deg/s, peak accel {:.0} deg/s²",
                s.reversals_per_s, s.reversals, s.peak_speed_deg_s, s.peak_accel_deg_s2
            );
            if s.reversals_per_s > 1.0 {
                worst.push(format!("{f} at {fps:.0} fps: {q}"));
            }
            assert_eq!(q.speed_violations, 0, "{f} at {fps:.0} fps");
        }
    }
    assert!(
        worst.is_empty(),
        "clips that chatter:\n{}",
        worst.join("\n\n")
    );
}
