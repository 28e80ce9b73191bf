//! Spark-RS's own scene files, embedded so the binary works from any directory.
//!
//! The files live in `rsg/scenes/` laid out like SimSpark's search path and
//! are resolved before any configured folder.

macro_rules! builtin_files {
    ($($name:literal),* $(,)?) => {
        /// Every builtin file as (scene name, text).
        pub const BUILTIN_FILES: &[(&str, &str)] = &[
            $(($name, include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/", $name)))),*
        ];
    };
}

builtin_files!(
    "rsg/agent/nao/nao.rsg",
    "rsg/agent/nao/nao_hetero.rsg",
    "rsg/agent/nao/soccer.rsg",
    "rsg/agent/nao/sparkrs/ball.rsg",
    "rsg/agent/nao/sparkrs/circle.rsg",
    "rsg/agent/nao/sparkrs/goal.rsg",
    "rsg/agent/nao/sparkrs/landmark.rsg",
    "rsg/agent/nao/sparkrs/line.rsg",
    "rsg/agent/nao/sparkrs/penalty_box.rsg",
    "rsg/agent/nao/sparkrs/wall.rsg",
    "rsg/agent/nao/sparkrs/arm.rsg",
    "rsg/agent/nao/sparkrs/drag.rsg",
    "rsg/agent/nao/sparkrs/foot.rsg",
    "rsg/agent/nao/sparkrs/head.rsg",
    "rsg/agent/nao/sparkrs/hinge.rsg",
    "rsg/agent/nao/sparkrs/leg.rsg",
    "rsg/agent/nao/sparkrs/leg_freeze.rsg",
    "rsg/agent/nao/sparkrs/link_box.rsg",
    "rsg/agent/nao/sparkrs/link_sphere.rsg",
    "rsg/agent/nao/sparkrs/surface.rsg",
    "rsg/agent/nao/sparkrs/toe.rsg",
    "rsg/agent/nao/sparkrs/touch_surface.rsg",
);

/// Looks up a builtin file by scene name (`rsg/agent/nao/nao.rsg`); a leading `./` is ignored.
pub fn builtin(name: &str) -> Option<(&'static str, &'static str)> {
    let name = name.strip_prefix("./").unwrap_or(name);
    BUILTIN_FILES.iter().find(|(n, _)| *n == name).copied()
}
