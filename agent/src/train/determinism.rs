//! Whether a seeded one-worker run is reproducible while the machine is busy: the same seed
//! trained again and again, with other trainings competing for the cores, must give the same
//! weights bit for bit.
//!
//! Reproducibility rests on every cycle of the run being the same on every try. What could
//! break it is the trainer's episode reset racing the agent's `(syn)` (two sockets), which the
//! acknowledged trainer commands close ([`crate::client::TrainerLink::send`]); this check
//! is how that is shown, under the load that would expose a race.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::a3c::Global;
use crate::train::{Budget, RunSettings, TrainError, TrainOptions, train};

/// What to check.
#[derive(Debug, Clone)]
pub struct DeterminismCheck {
    /// The seeded run (its `workers` is set to 1).
    pub settings: RunSettings,
    /// Environment steps per run.
    pub steps: u64,
    /// Runs compared with the first.
    pub runs: usize,
    /// Other trainings (one worker and one server each) running meanwhile.
    pub load: usize,
    /// The `spark-server` binary.
    pub server_binary: PathBuf,
    /// Folder for the runs (one sub-folder each).
    pub dir: PathBuf,
}

/// What the check found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DeterminismReport {
    /// Runs compared with the first.
    pub runs: usize,
    /// Runs whose counters and weights equal the first run's.
    pub identical: usize,
    /// The runs that differed: run index and the first variable (or counter) that did.
    pub differences: Vec<(usize, String)>,
    /// Optimiser updates of each run (weights that never changed would match trivially).
    pub updates: u64,
    /// Environment steps the load trainings made meanwhile.
    pub load_steps: u64,
}

/// Trains the seed once as the reference and `runs` times more with `load` other trainings
/// running; `each(run, difference)` is called after every compared run.
pub fn check_determinism(
    check: &DeterminismCheck,
    mut each: impl FnMut(usize, Option<&str>),
) -> Result<DeterminismReport, TrainError> {
    let stop = Arc::new(AtomicBool::new(false));
    let load: Vec<_> = (0..check.load)
        .map(|i| {
            let mut settings = check.settings.clone();
            settings.workers = 1;
            settings.seed = settings.seed.wrapping_add(1_000 + i as u64);
            let options = options(check, format!("load-{i}"), None);
            let stop = Arc::clone(&stop);
            std::thread::spawn(move || train(&settings, &options, stop))
        })
        .collect();
    let result = compare(check, &mut each);
    stop.store(true, Ordering::Relaxed);
    let mut load_steps = 0;
    for handle in load {
        match handle.join() {
            Ok(Ok(summary)) => load_steps += summary.counters.steps,
            Ok(Err(e)) => return Err(e),
            Err(_) => return Err(TrainError::Setup("a load training panicked".into())),
        }
    }
    result.map(|mut r| {
        r.load_steps = load_steps;
        r
    })
}

fn compare(
    check: &DeterminismCheck,
    each: &mut impl FnMut(usize, Option<&str>),
) -> Result<DeterminismReport, TrainError> {
    let mut settings = check.settings.clone();
    settings.workers = 1;
    let run = |name: String| -> Result<Global, TrainError> {
        let options = options(check, name, Some(check.steps));
        train(&settings, &options, Arc::new(AtomicBool::new(false)))?;
        Ok(Global::load(&options.out.join("checkpoint"))?)
    };
    let reference = run("reference".into())?;
    let mut report = DeterminismReport {
        runs: check.runs,
        updates: reference.counters.updates,
        ..DeterminismReport::default()
    };
    for k in 1..=check.runs {
        let g = run(format!("run-{k}"))?;
        let difference = if g.counters != reference.counters {
            Some(format!(
                "counters {:?} against {:?}",
                g.counters, reference.counters
            ))
        } else {
            g.first_difference(&reference)
        };
        each(k, difference.as_deref());
        match difference {
            Some(d) => report.differences.push((k, d)),
            None => report.identical += 1,
        }
    }
    Ok(report)
}

/// One run's options: its own folder, no intermediate checkpoints, `steps` or unbounded.
fn options(check: &DeterminismCheck, name: String, steps: Option<u64>) -> TrainOptions {
    TrainOptions {
        out: check.dir.join(name),
        resume: false,
        budget: Budget {
            minutes: None,
            steps,
        },
        servers: Vec::new(),
        server_binary: Some(check.server_binary.clone()),
        checkpoint_every: u64::MAX,
        progress: false,
    }
}
