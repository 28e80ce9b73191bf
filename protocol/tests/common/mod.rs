//! Reading the transcripts recorded from the real SimSpark (`../shared/reference`).
#![allow(dead_code)]

use std::path::PathBuf;

/// One recorded message: its kind (`P` perception, `C` command, `M` monitor) and payload.
pub struct Recorded {
    pub file: String,
    pub line: usize,
    pub kind: char,
    pub payload: String,
}

/// The shared reference folder, next to the workspace.
pub fn reference_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/reference")
}

/// Every message of every transcript and trajectory file.
pub fn all_recorded() -> Vec<Recorded> {
    let mut out = Vec::new();
    for sub in ["transcripts", "trajectories"] {
        let dir = reference_dir().join(sub);
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "txt"))
            .collect();
        files.sort();
        for path in files {
            let text = std::fs::read_to_string(&path).unwrap();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            for (i, line) in text.lines().enumerate() {
                if line.starts_with('#') || line.is_empty() {
                    continue;
                }
                let (kind, payload) = line
                    .split_once('\t')
                    .unwrap_or_else(|| panic!("{name}:{}: no tab", i + 1));
                out.push(Recorded {
                    file: name.clone(),
                    line: i + 1,
                    kind: kind.chars().next().unwrap(),
                    payload: payload.to_owned(),
                });
            }
        }
    }
    assert!(out.len() > 1000, "reference transcripts missing or empty");
    out
}
