//! Every SimSpark reference file parses and evaluates through the search path.

mod common;

use common::{reference_dir, reference_only, rsg_files};
use spark_rsg::syntax::ItemKind;
use spark_rsg::{EvalOptions, Mode, RsgError, load_scene, load_scene_with, parse_bytes};

/// Template arguments for files whose parameters must be more than a number.
/// Every other template file gets `0` for each parameter: enough for sizes,
/// masses, positions, names and `NaoType` indices.
fn args_for(file: &str, params: usize) -> Vec<String> {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    match file {
        // $loadObj is switched on (true/false).
        "rsg/agent/nao/naoarm.rsg" | "rsg/agent/nao/naoleg.rsg" => {
            s(&["1", "r", "0", "-1", "1.5", "true", "0"])
        }
        // The toe leg looks up `ToeLength`, which only robot type 4 has.
        "rsg/agent/nao/naolegtoe.rsg" => s(&["-1", "l", "0", "-1", "1.5", "false", "4"]),
        "rsg/agent/nao/naoneckhead.rsg" => s(&["0", "-1", "1.5", "false", "0"]),
        _ => vec!["0".to_string(); params],
    }
}

fn template_params(tree: &spark_rsg::SyntaxTree) -> usize {
    tree.body
        .iter()
        .filter_map(|i| i.list())
        .find(|l| matches!(l.first().and_then(|h| h.atom()), Some("templ" | "template")))
        .map(|l| l.len() - 1)
        .unwrap_or(0)
}

/// Legacy soccerbot 0.5.8 files call `rsg/agent/nao/hingejoint.rsg` and
/// `universaljoint.rsg` with the arity those templates had before
/// `$MaxAbsSpeed` was added, so they cannot evaluate in strict mode (in
/// SimSpark the joint imports fail too). The test checks that exactly this
/// error happens, and that lenient mode loads the rest of the scene.
const LEGACY_ARITY: &[&str] = &[
    "rsg/agent/soccerbot058/box_with_hj.rsg",
    "rsg/agent/soccerbot058/box_with_hj_with_capsule.rsg",
    "rsg/agent/soccerbot058/box_with_uj.rsg",
    "rsg/agent/soccerbot058/foot.rsg",
    "rsg/agent/soccerbot058/head.rsg",
    "rsg/agent/soccerbot058/lowerarm.rsg",
    "rsg/agent/soccerbot058/soccerbot.rsg",
];

#[test]
fn every_reference_file_parses_and_evaluates() {
    let root = reference_dir();
    let files = rsg_files(&root);
    assert!(
        files.len() >= 70,
        "reference folder not found or incomplete: {root:?}"
    );
    let search = reference_only();
    let mut failures = Vec::new();
    for f in &files {
        let bytes = std::fs::read(root.join(f)).expect("read");
        let tree = match parse_bytes(f, &bytes) {
            Ok(t) => t,
            Err(e) => {
                failures.push(format!("parse {f}: {e}"));
                continue;
            }
        };
        assert!(
            tree.body
                .iter()
                .all(|i| matches!(i.kind, ItemKind::List(_)))
        );
        let args = args_for(f, template_params(&tree));
        let result = load_scene(&search, f, &args);
        if LEGACY_ARITY.contains(&f.as_str()) {
            match result {
                Err(RsgError::TemplateArity { .. }) => {}
                other => failures.push(format!(
                    "{f}: expected a template arity error, got {other:?}"
                )),
            }
            let options = EvalOptions {
                mode: Mode::Lenient,
                ..EvalOptions::default()
            };
            match load_scene_with(&search, f, &args, &options) {
                Ok(scene) => {
                    let ok = !scene.diagnostics.is_empty()
                        && scene
                            .diagnostics
                            .iter()
                            .all(|d| matches!(d, RsgError::TemplateArity { .. }));
                    if !ok || scene.nodes.len() < 2 {
                        failures.push(format!("{f}: lenient load: {:?}", scene.diagnostics));
                    }
                }
                Err(e) => failures.push(format!("{f}: lenient load failed: {e}")),
            }
        } else if let Err(e) = result {
            failures.push(format!("eval {f} {args:?}: {e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
