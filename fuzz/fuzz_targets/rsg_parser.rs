//! Arbitrary bytes through the RSG parser and, when they parse, the evaluator (with the
//! built-in Nao and field files importable): no panic, no hang, errors carry a location.
#![no_main]

use libfuzzer_sys::fuzz_target;
use spark_rsg::{PhysicsView, SearchPath};

fuzz_target!(|data: &[u8]| {
    if spark_rsg::parse_bytes("fuzz.rsg", data).is_err() {
        return;
    }
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    let search = SearchPath::new();
    if let Ok(scene) = spark_rsg::eval_source(&search, "fuzz.rsg", src, &["0".to_owned()]) {
        let _ = PhysicsView::from_scene(&scene);
    }
});
