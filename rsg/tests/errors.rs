//! Broken inputs each give their documented, typed error.

use std::process::Command;

use spark_rsg::syntax::ParseErrorKind;
use spark_rsg::{RsgError, SearchPath, eval_source, parse_bytes};

fn eval(src: &str, args: &[&str]) -> Result<spark_rsg::Scene, RsgError> {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    eval_source(&SearchPath::new(), "test.rsg", src, &args)
}

#[test]
fn unbalanced_parentheses() {
    let err = eval(
        "(RSG 0 1)\n(\n (nd Transform\n   (setLocalPos 1 2 3)\n)",
        &[],
    )
    .unwrap_err();
    let RsgError::Parse(p) = &err else {
        panic!("{err:?}")
    };
    assert_eq!(p.kind, ParseErrorKind::UnclosedParen);
    assert_eq!((p.file.as_str(), p.line, p.column), ("test.rsg", 2, 1));
    assert!(err.to_string().contains("test.rsg:2:1"), "{err}");

    let err = spark_rsg::parse("(RSG 0 1) ) (").unwrap_err();
    assert_eq!(err.kind, ParseErrorKind::UnexpectedCloseParen);
}

#[test]
fn bad_header() {
    let err = spark_rsg::parse("(RDS 0 1) ()").unwrap_err();
    assert!(matches!(err.kind, ParseErrorKind::BadHeader { .. }));
}

#[test]
fn missing_imported_file_names_file_and_importer() {
    let err = eval("(RSG 0 1)\n(\n  (importScene rsg/no/such.rsg 1 2)\n)", &[]).unwrap_err();
    match &err {
        RsgError::FileNotFound { name, imported_at } => {
            assert_eq!(name, "rsg/no/such.rsg");
            let at = imported_at.as_ref().unwrap();
            assert_eq!((at.file.as_str(), at.line, at.column), ("test.rsg", 3, 3));
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("rsg/no/such.rsg"));
    assert!(err.to_string().contains("test.rsg:3:3"));
}

#[test]
fn template_arity() {
    let src = "(RSG 0 1)\n((templ $a $b))";
    match eval(src, &["1"]).unwrap_err() {
        RsgError::TemplateArity { params, given, at } => {
            assert_eq!(params, ["$a", "$b"]);
            assert_eq!(given, 1);
            assert_eq!(at.line, 2);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        eval(src, &["1", "2", "3"]),
        Err(RsgError::TemplateArity { given: 3, .. })
    ));
    assert!(eval(src, &["1", "2"]).is_ok());
    // Through the search path too: hingejoint-like helper called with too few args.
    let err = eval(
        "(RSG 0 1)\n((importScene rsg/agent/nao/nao_hetero.rsg))",
        &[],
    )
    .unwrap_err();
    assert!(err.to_string().contains("$kind"), "{err}");
}

#[test]
fn unknown_variable() {
    let err = eval("(RSG 0 1)\n(\n (nd Transform (setLocalPos $x 0 0))\n)", &[]).unwrap_err();
    match err {
        RsgError::UnknownVariable { name, at } => {
            assert_eq!(name, "$x");
            assert_eq!((at.line, at.column), (3, 29));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn variables_are_not_inherited_by_imports() {
    // nao_hetero's helpers only see their positional parameters; a robot type
    // without a table row fails inside the first lookup.
    let err = eval(
        "(RSG 0 1)\n((importScene rsg/agent/nao/nao_hetero.rsg 7))",
        &[],
    )
    .unwrap_err();
    assert!(matches!(err, RsgError::Expression { .. }), "{err:?}");
}

#[test]
fn switch_without_matching_case() {
    let err = eval(
        "(RSG 0 1)\n((def $v maybe) (switch $v (true (nd A)) (false (nd B))))",
        &[],
    )
    .unwrap_err();
    assert!(
        matches!(err, RsgError::NoMatchingCase { ref value, .. } if value == "maybe"),
        "{err:?}"
    );
}

#[test]
fn switch_runs_only_the_first_statement() {
    let s = eval("(RSG 0 1)\n((switch true (true (nd A) (nd B))))", &[]).unwrap();
    let classes: Vec<_> = s.nodes.iter().map(|n| n.class.as_str()).collect();
    assert_eq!(classes, ["Scene", "A"]);
}

#[test]
fn non_utf8_bytes() {
    let err = parse_bytes("bin.rsg", b"(RSG 0 1)\n(\n (nd \xc3\x28))").unwrap_err();
    assert_eq!(err.kind, ParseErrorKind::InvalidUtf8 { offset: 17 });
    assert_eq!((err.line, err.column), (3, 6));
}

#[test]
fn lenient_mode_keeps_nodes_created_before_the_error() {
    let dir = std::env::temp_dir().join(format!("spark-rsg-lenient-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("rsg")).unwrap();
    std::fs::write(
        dir.join("rsg/bad.rsg"),
        "(RSG 0 1)\n((nd Before) (nd X (setName $nope)) (nd After))",
    )
    .unwrap();
    std::fs::write(
        dir.join("rsg/top.rsg"),
        "(RSG 0 1)\n((importScene rsg/bad.rsg) (nd Later))",
    )
    .unwrap();
    let search = SearchPath::dirs_only([dir.clone()]);
    let opts = spark_rsg::EvalOptions {
        mode: spark_rsg::Mode::Lenient,
        ..Default::default()
    };
    let scene = spark_rsg::load_scene_with(&search, "rsg/top.rsg", &[], &opts).unwrap();
    let classes: Vec<_> = scene.nodes.iter().map(|n| n.class.as_str()).collect();
    assert_eq!(classes, ["Scene", "Before", "X", "Later"]);
    assert!(matches!(
        scene.diagnostics.as_slice(),
        [RsgError::UnknownVariable { .. }]
    ));
    assert!(spark_rsg::load_scene(&search, "rsg/top.rsg", &[]).is_err());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn deferred_methods_see_nodes_created_later() {
    let src = "(RSG 0 1)\n(\n (nd Transform (setName a)\n  (nd HingeJoint (attach ../b/body ../../c/body) (setAnchor 0 0 1) (setAxis 1 0 0))\n  (nd Transform (setName b) (nd RigidBody (setName body) (setSphereTotal 1 0.1))))\n (nd Transform (setName c) (setLocalPos 0 0 5) (setLocalRotation 0 0 90) (nd RigidBody (setName body) (setSphereTotal 1 0.1)))\n)";
    let scene = eval(src, &[]).unwrap();
    let view = spark_rsg::PhysicsView::from_scene(&scene);
    let j = &view.joints[0];
    assert_eq!(j.child.map(|i| view.bodies[i].name.as_str()), Some("b"));
    assert_eq!(j.parent.map(|i| view.bodies[i].name.as_str()), Some("c"));
    assert!(view.warnings.is_empty(), "{:?}", view.warnings);
}

#[test]
fn anchor_and_axis_use_the_parent_transform() {
    let src = "(RSG 0 1)\n((nd Transform (setLocalPos 1 2 3) (setLocalRotation 0 0 90)\n  (nd HingeJoint (setAnchor 1 0 0) (setAxis 1 0 0))))";
    let view = spark_rsg::PhysicsView::from_scene(&eval(src, &[]).unwrap());
    let j = &view.joints[0];
    let a = j.anchor.unwrap();
    assert!(
        (a - nalgebra::Point3::new(1.0, 3.0, 3.0)).norm() < 1e-12,
        "{a:?}"
    );
    let d = j.axes[0].direction.unwrap();
    assert!(
        (d - nalgebra::Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12,
        "{d:?}"
    );
}

#[test]
fn rotation_composes_x_then_y_then_z() {
    let src = "(RSG 0 1)\n((nd Transform (setLocalRotation 90 90 0)))";
    let scene = eval(src, &[]).unwrap();
    let r = scene.nodes[1].local.rotation;
    // Rx(90)·Ry(90) applied to +z: Ry sends z to x, Rx keeps x.
    let v = r * nalgebra::Vector3::z();
    assert!((v - nalgebra::Vector3::x()).norm() < 1e-12, "{v:?}");
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_spark-rsg"))
}

#[test]
fn binary_exit_code_2_on_broken_file() {
    let path = std::env::temp_dir().join(format!("spark-rsg-broken-{}.rsg", std::process::id()));
    std::fs::write(&path, "(RSG 0 1)\n(\n  (nd Transform\n").unwrap();
    let out = bin().arg("dump").arg(&path).output().unwrap();
    let _ = std::fs::remove_file(&path);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(":3:3:") && err.contains("unbalanced"), "{err}");
    assert!(err.contains("spark-rsg-broken"), "{err}");
}

#[test]
fn binary_dumps_types() {
    let out = bin()
        .args(["dump", "rsg/agent/nao/nao_hetero.rsg", "--type", "4"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["joints"].as_array().unwrap().len(), 24);
    assert_eq!(v["bodies"].as_array().unwrap().len(), 25);
    let j = &v["joints"][0];
    for key in [
        "name",
        "perceptor",
        "effector",
        "kind",
        "parent",
        "child",
        "anchor",
        "axis",
        "min_deg",
        "max_deg",
        "max_speed",
    ] {
        assert!(j.get(key).is_some(), "{key}");
    }
    assert!(v["sensors"].as_array().unwrap().len() >= 9);

    let reference = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/reference/simspark-rsg"
    );
    let out = bin()
        .args(["dump", "rsg/agent/nao/naoleg.rsg", "--path", reference])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("template"));
}
