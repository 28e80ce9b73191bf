//! `spark-agent bench`: environment steps per second with 1 and 2 workers, or, with
//! `--determinism N`, whether a seeded one-worker run is reproducible on a busy machine.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::bail;
use clap::Args;
use spark_agent::train::determinism::{DeterminismCheck, check_determinism};
use spark_agent::train::settings::ClipSource;
use spark_agent::train::{Budget, RunSettings, TrainOptions, train as run_train};

use super::learn::WorldArgs;

/// `bench [--clip CLIP] [--seconds S] [--determinism N [--load L] [--steps S]]`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Clip.
    #[arg(long, default_value = "wave")]
    clip: String,
    /// Seconds of training per worker count.
    #[arg(long, default_value_t = 20.0)]
    seconds: f64,
    /// Instead of speed: train one seeded worker N more times after a first run, with
    /// `--load` other trainings running, and count the runs whose weights equal the first's.
    #[arg(long, value_name = "N")]
    determinism: Option<usize>,
    /// With `--determinism`: other trainings running meanwhile.
    #[arg(long, default_value_t = 4, requires = "determinism")]
    load: usize,
    /// With `--determinism`: environment steps per run.
    #[arg(long, default_value_t = 3_000, requires = "determinism")]
    steps: u64,
    /// With `--determinism`: the seed.
    #[arg(long, default_value_t = 5, requires = "determinism")]
    seed: u64,
}

/// `bench`.
pub fn bench(a: BenchArgs, world: &WorldArgs) -> anyhow::Result<()> {
    let binary = world.binary()?;
    let dir = std::env::temp_dir().join(format!("spark-agent-bench-{}", std::process::id()));
    if let Some(runs) = a.determinism {
        let mut settings = RunSettings::new(ClipSource::parse(&a.clip));
        settings.seed = a.seed;
        let check = DeterminismCheck {
            settings,
            steps: a.steps,
            runs,
            load: a.load,
            server_binary: binary,
            dir: dir.clone(),
        };
        println!(
            "seed {} on the {} clip, one worker, {} steps a run, {} other trainings running",
            a.seed, a.clip, a.steps, a.load
        );
        let report = check_determinism(&check, |k, difference| match difference {
            None => println!("run {k:>3}/{runs}: identical to the first"),
            Some(d) => println!("run {k:>3}/{runs}: DIFFERS ({d})"),
        });
        let _ = std::fs::remove_dir_all(&dir);
        let report = report?;
        println!(
            "identical weights in {} of {} runs ({} updates a run; {} steps by the load trainings meanwhile)",
            report.identical, report.runs, report.updates, report.load_steps
        );
        if report.identical != report.runs {
            bail!("{} runs differed", report.runs - report.identical);
        }
        return Ok(());
    }
    println!(
        "environment steps per second, training the {} clip for {:.0} s each",
        a.clip, a.seconds
    );
    for workers in [1usize, 2] {
        let mut settings = RunSettings::new(ClipSource::parse(&a.clip));
        settings.workers = workers;
        let options = TrainOptions {
            out: dir.join(format!("w{workers}")),
            resume: false,
            budget: Budget {
                minutes: Some(a.seconds / 60.0),
                steps: None,
            },
            servers: Vec::new(),
            server_binary: Some(binary.clone()),
            checkpoint_every: u64::MAX,
            progress: false,
        };
        let s = run_train(&settings, &options, Arc::new(AtomicBool::new(false)))?;
        println!(
            "{workers} worker(s): {:.0} steps/s ({} steps, {} updates); per step and worker: {}",
            s.session_steps as f64 / s.seconds,
            s.counters.steps,
            s.counters.updates,
            s.timing.describe()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
