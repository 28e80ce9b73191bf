//! Recorded episodes replay bit for bit against a fresh server, and a server with other
//! physics or timing is caught at the first perception that differs.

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

#[test]
fn a_recorded_episode_replays_exactly_and_other_settings_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let mut settings = RunSettings::new(ClipSource::Handmade("wave".into()));
    settings.max_steps = 60;
    let reference = Arc::new(settings.reference().unwrap());
    let report = evaluate(
        &Driver::Baseline,
        reference,
        settings.env_config(None),
        &EvalWorld::Spawn(spec(&[])),
        1,
        Some(dir.path()),
    )
    .unwrap();
    let path = report.episodes[0].recording.clone().expect("recorded");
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
