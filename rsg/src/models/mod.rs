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

builtin_files!();

/// Looks up a builtin file by scene name (`rsg/agent/nao/nao.rsg`); a leading `./` is ignored.
pub fn builtin(name: &str) -> Option<(&'static str, &'static str)> {
    let name = name.strip_prefix("./").unwrap_or(name);
    BUILTIN_FILES.iter().find(|(n, _)| *n == name).copied()
}
