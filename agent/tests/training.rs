//! Training end to end with real servers: a short run beats the untrained policy, and a
//! worker whose server is killed mid-run heals while training goes on and resumes later.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use spark_agent::a3c::{Global, ModelShape, read_checkpoint};
use spark_agent::env::Env;
use spark_agent::evaluate::{Driver, EvalWorld, evaluate};
use spark_agent::servers::ServerSpec;
use spark_agent::train::determinism::{DeterminismCheck, check_determinism};
use spark_agent::train::settings::ClipSource;
use spark_agent::train::{Budget, RunSettings, TrainOptions, train};

fn settings(seed: u64) -> RunSettings {
    let mut s = RunSettings::new(ClipSource::Handmade("wave".into()));
    s.workers = 2;
    s.seed = seed;
    s
}

fn options(out: &Path, steps: u64, resume: bool) -> TrainOptions {
    TrainOptions {
        out: out.to_path_buf(),
        resume,
        budget: Budget {
            minutes: Some(4.0),
            steps: Some(steps),
        },
        servers: Vec::new(),
        server_binary: Some(spark_e2e::server_binary()),
        checkpoint_every: 100,
        progress: false,
    }
}

fn eval_return(s: &RunSettings, global: &Global) -> f64 {
    let reference = Arc::new(s.reference().unwrap());
    let world = EvalWorld::Spawn(ServerSpec {
        binary: spark_e2e::server_binary(),
        flags: Vec::new(),
        log: None,
    });
    evaluate(
        &Driver::Policy(global.model()),
        reference,
        s.env_config(None),
        &world,
        1,
        None,
    )
    .unwrap()
    .mean_return()
}

#[test]
fn a_short_run_beats_the_untrained_policy() {
    tch::set_num_threads(1);
    let s = settings(7);
    let reference = Arc::new(s.reference().unwrap());
    let env = Env::new(s.env_config(None), reference, 0);
    let shape = ModelShape {
        observation: env.observation_len() as i64,
        actor_observation: env.actor_observation_len() as i64,
        action: env.action_len() as i64,
        hidden: s.a3c.hidden,
    };
    // The untrained policies of several seeds: how far returns spread without learning
    // (evaluation itself is deterministic: exact sync, no noise, the policy's mean).
    let untrained: Vec<f64> = [1i64, 2, 3]
        .iter()
        .map(|&seed| eval_return(&s, &Global::seeded(shape, s.a3c, seed).unwrap()))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let summary = train(
        &s,
        &options(dir.path(), 100_000, false),
        Arc::new(AtomicBool::new(false)),
    )
    .unwrap();
    assert!(summary.counters.steps >= 100_000);
    let trained = eval_return(&s, &Global::load(&dir.path().join("checkpoint")).unwrap());
    let best = untrained.iter().cloned().fold(f64::MIN, f64::max);
    let worst = untrained.iter().cloned().fold(f64::MAX, f64::min);
    let spread = (best - worst).max(0.5);
    assert!(
        trained > best + 2.0 * spread,
        "trained return {trained:.3} vs untrained {untrained:?}"
    );
    assert!(dir.path().join("learning_curve.png").is_file());
    assert!(dir.path().join("progress.csv").is_file());
}

/// The pids of this process's children (every thread's).
fn children() -> Vec<u32> {
    let mut pids = Vec::new();
    if let Ok(tasks) = std::fs::read_dir("/proc/self/task") {
        for t in tasks.flatten() {
            if let Ok(text) = std::fs::read_to_string(t.path().join("children")) {
                pids.extend(
                    text.split_whitespace()
                        .filter_map(|p| p.parse::<u32>().ok()),
                );
            }
        }
    }
    pids
}

/// The servers a run into `out` started: `spark-server` children whose log (stderr) is in
/// `out/servers/` (other tests of this file run at the same time with servers of their own).
fn server_children(out: &Path) -> Vec<u32> {
    let logs = out.join("servers");
    let logs = std::fs::canonicalize(&logs).unwrap_or(logs);
    children()
        .into_iter()
        .filter(|pid| {
            std::fs::read_to_string(format!("/proc/{pid}/comm"))
                .is_ok_and(|c| c.trim() == "spark-server")
                && std::fs::read_link(format!("/proc/{pid}/fd/2"))
                    .is_ok_and(|log| log.starts_with(&logs))
        })
        .collect()
}

#[test]
fn a_killed_server_is_restarted_and_training_resumes_from_its_checkpoint() {
    tch::set_num_threads(1);
    let s = settings(11);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_path_buf();
    let killer = std::thread::spawn(move || {
        let deadline = Instant::now() + Duration::from_secs(120);
        // Wait for both servers and the first progress row, then kill one server.
        while Instant::now() < deadline {
            let servers = server_children(&out);
            let rows = std::fs::read_to_string(out.join("progress.csv"))
                .map(|t| t.lines().count())
                .unwrap_or(0);
            if servers.len() == 2 && rows >= 2 {
                let status = std::process::Command::new("kill")
                    .args(["-9", &servers[0].to_string()])
                    .status()
                    .unwrap();
                return status.success();
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        false
    });
    let first = train(
        &s,
        &options(dir.path(), 30_000, false),
        Arc::new(AtomicBool::new(false)),
    )
    .unwrap();
    assert!(killer.join().unwrap(), "no server was killed");
    assert!(first.heals >= 1, "{first:?}");
    assert!(first.restarts >= 1, "{first:?}");
    assert!(first.counters.steps >= 30_000, "{first:?}");
    // Every update is in the final checkpoint.
    let saved = read_checkpoint(&dir.path().join("checkpoint")).unwrap();
    assert_eq!(saved.counters.updates, first.counters.updates);
    assert_eq!(saved.counters.steps, first.counters.steps);
    // And so is the optimiser's state, one Adam step per update.
    let checkpoint = dir.path().join("checkpoint");
    let steps = Global::load(&checkpoint).unwrap().optimizer_steps();
    assert_eq!(steps, first.counters.updates as i64);

    let second = train(
        &s,
        &options(dir.path(), first.counters.steps + 5_000, true),
        Arc::new(AtomicBool::new(false)),
    )
    .unwrap();
    assert!(
        second.counters.updates > first.counters.updates,
        "{second:?}"
    );
    assert!(second.counters.steps >= first.counters.steps + 5_000);
    assert!(second.counters.episodes >= first.counters.episodes);
    // The resumed run's Adam counted on from the first run's state instead of starting over.
    let resumed = Global::load(&checkpoint).unwrap();
    assert_eq!(resumed.optimizer_steps(), second.counters.updates as i64);
}

/// Two trainings compete for the cores (each a worker and a server) while the seed is
/// trained three times: the episode resets are acknowledged before the agent's `(syn)`, so
/// every cycle, and so every weight, is the same each time.
#[test]
fn one_worker_with_a_seed_is_deterministic_on_a_busy_machine() {
    let dir = tempfile::tempdir().unwrap();
    let check = DeterminismCheck {
        settings: settings(5),
        steps: 3_000,
        runs: 2,
        load: 2,
        server_binary: spark_e2e::server_binary(),
        dir: dir.path().to_path_buf(),
    };
    let report = check_determinism(&check, |_, _| {}).unwrap();
    assert_eq!(report.differences, Vec::new(), "{report:?}");
    assert_eq!(report.identical, 2);
    assert!(report.updates > 0, "{report:?}");
    assert!(report.load_steps > 0, "the load trained meanwhile");
}
