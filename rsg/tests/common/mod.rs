//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use spark_rsg::{PhysicsView, SearchPath, load_robot};

/// SimSpark's reference scene folder (test data only, never copied).
pub fn reference_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/reference/simspark-rsg")
}

/// Search path that sees only SimSpark's files.
pub fn reference_only() -> SearchPath {
    SearchPath::dirs_only([reference_dir()])
}

/// The project's own Nao of a type.
pub fn own_nao(t: u32) -> PhysicsView {
    load_robot(&SearchPath::new(), spark_rsg::NAO_HETERO, &[t.to_string()]).expect("own nao")
}

/// SimSpark's Nao of a type.
pub fn reference_nao(t: u32) -> PhysicsView {
    load_robot(&reference_only(), spark_rsg::NAO_HETERO, &[t.to_string()]).expect("reference nao")
}

/// All `.rsg` files below a folder, sorted, as paths relative to it.
pub fn rsg_files(dir: &std::path::Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("read_dir") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rsg") {
                let rel = p.strip_prefix(dir).expect("prefix");
                out.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    out.sort();
    out
}
