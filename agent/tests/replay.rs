//! Recorded episodes replay bit for bit against a fresh server, and a server with other
//! physics or timing is caught at the first perception that differs; `spark-agent replay`
//! through the real binary takes its server flags wherever a user types them.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Arc;
use std::time::Duration;

use spark_agent::episode::{Episode, replay};
use spark_agent::evaluate::{Driver, EvalWorld, evaluate};
use spark_agent::servers::{ServerProcess, ServerSpec};
use spark_agent::train::RunSettings;
use spark_agent::train::settings::ClipSource;

fn spec(flags: &[&str]) -> ServerSpec {
    ServerSpec {
        binary: spark_e2e::server_binary(),
        flags: flags.iter().map(|s| s.to_string()).collect(),
        log: None,
    }
}

/// Records one baseline episode of the wave of `steps` steps into `dir`; its file.
fn recorded(dir: &Path, steps: usize) -> PathBuf {
    let mut settings = RunSettings::new(ClipSource::Handmade("wave".into()));
    settings.max_steps = steps;
    let reference = Arc::new(settings.reference().unwrap());
    let report = evaluate(
        &Driver::Baseline,
        reference,
        settings.env_config(None),
        &EvalWorld::Spawn(spec(&[])),
        1,
        Some(dir),
    )
    .unwrap();
    report.episodes[0].recording.clone().expect("recorded")
}

#[test]
fn a_recorded_episode_replays_exactly_and_other_settings_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let path = recorded(dir.path(), 60);
    let episode = Episode::load(&path).unwrap();
    assert!(episode.steps() >= 60, "{} steps", episode.steps());

    let fresh = ServerProcess::spawn(&spec(&[])).unwrap();
    let same = replay(
        &episode,
        fresh.agent,
        fresh.monitor,
        Duration::from_secs(10),
    )
    .unwrap();
    assert_eq!(same.mismatch, None);
    assert_eq!(same.compared, episode.steps() + 1);

    // SimSpark's one-cycle lag changes what every perception after an action shows.
    let lagged = ServerProcess::spawn(&spec(&["--simspark-lag"])).unwrap();
    let other = replay(
        &episode,
        lagged.agent,
        lagged.monitor,
        Duration::from_secs(10),
    )
    .unwrap();
    let m = other.mismatch.expect("a mismatch");
    assert!(m.step < episode.steps(), "{m:?}");
    assert_ne!(m.expected, m.got);
}

#[test]
fn a_file_that_is_not_an_episode_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.json");
    std::fs::write(&path, "{\"format\": \"something\"}").unwrap();
    assert!(Episode::load(&path).is_err());
    std::fs::write(&path, "not json").unwrap();
    assert!(Episode::load(&path).is_err());
}

fn agent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spark-agent"))
        .args(args)
        .env_remove("RUST_LOG")
        .output()
        .expect("spark-agent runs")
}

#[test]
fn server_flags_reach_replay_wherever_they_stand() {
    let dir = tempfile::tempdir().unwrap();
    let path = recorded(dir.path(), 10);
    let episode = path.to_str().unwrap();

    // A running server with SimSpark's lag: a replay that reaches it differs from the
    // recording (one against a server it started itself would match).
    for order in [
        ["replay", episode, "--server", "ADDR"],
        ["--server", "ADDR", "replay", episode],
        ["replay", "--server", "ADDR", episode],
    ] {
        let lagged = ServerProcess::spawn(&spec(&["--simspark-lag"])).unwrap();
        let addr = format!("{}/{}", lagged.agent, lagged.monitor.port());
        let args: Vec<&str> = order
            .iter()
            .map(|a| if *a == "ADDR" { addr.as_str() } else { a })
            .collect();
        let o = agent(&args);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(!o.status.success(), "{args:?}: {out}");
        assert!(out.contains("replay differs"), "{args:?}: {out}");
    }

    // --server-bin on either side, with the log level on the other: the server it starts is
    // logged at debug, and the replay matches.
    let bin = spark_e2e::server_binary();
    let bin = bin.to_str().unwrap();
    for args in [
        vec![
            "--server-bin",
            bin,
            "replay",
            episode,
            "--log-level",
            "debug",
        ],
        vec![
            "--log-level",
            "debug",
            "replay",
            episode,
            "--server-bin",
            bin,
        ],
    ] {
        let o = agent(&args);
        let (out, err) = (
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr),
        );
        assert!(o.status.success(), "{args:?}: {out}{err}");
        assert!(out.contains("replay matches"), "{args:?}: {out}");
        assert!(err.contains(&format!("started {bin}")), "{args:?}: {err}");
    }
    // At the default level (info) that line is not written.
    let o = agent(&["replay", episode, "--server-bin", bin]);
    assert!(o.status.success());
    assert!(!String::from_utf8_lossy(&o.stderr).contains("started"));
}

#[test]
fn server_flags_where_they_have_no_effect_are_a_clear_error() {
    for (args, says) in [
        (
            vec!["--server", "127.0.0.1:3100", "plot", "runs/none"],
            "`spark-agent plot` starts no server",
        ),
        (
            vec!["clip", "info", "x.json", "--server-bin", "/bin/true"],
            "`spark-agent clip` starts no server",
        ),
        (
            vec!["bench", "--server", "127.0.0.1:3100"],
            "--server has no effect on it",
        ),
        (
            vec![
                "replay",
                "e.json",
                "--server",
                "127.0.0.1:3100",
                "--server",
                "127.0.0.1:3101",
            ],
            "uses one server, 2 given",
        ),
    ] {
        let o = agent(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
