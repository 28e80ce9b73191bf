//! A training run: the global model, one worker thread per world, progress on the terminal,
//! `progress.csv`, checkpoints and the learning curve in the run folder.
//!
//! Run folder:
//!
//! | file | what |
//! |---|---|
//! | `run.json` | the settings (clip, controller, rewards, learning), read by `eval` and `--resume` |
//! | `checkpoint/` | the latest weights (`model.safetensors`) and counters (`checkpoint.json`) |
//! | `progress.csv` | one row every two seconds |
//! | `learning_curve.png` | the curve drawn from `progress.csv` |
//! | `servers/worker-N.log` | the logs of the servers the workers started |

pub mod determinism;
pub mod plot;
pub mod settings;
pub mod stats;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};
use tracing::{info, warn};

use crate::a3c::{Counters, Global, ModelShape, Worker, WorkerEvent, WorldSource};
use crate::env::Env;
pub use settings::{RunSettings, ServerAddress};
use stats::{Recent, Row};

/// How long a run goes on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Budget {
    /// Stop after this many minutes of this session.
    pub minutes: Option<f64>,
    /// Stop once the run (over all its sessions) has this many environment steps.
    pub steps: Option<u64>,
}

/// What a finished session reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Counters at the end.
    pub counters: Counters,
    /// Wall seconds of this session.
    pub seconds: f64,
    /// Environment steps of this session (a resumed run's counters include earlier ones).
    pub session_steps: u64,
    /// Failures the workers healed in this session.
    pub heals: u64,
    /// Servers restarted in this session.
    pub restarts: u64,
    /// Mean return of the last episodes.
    pub mean_return: f64,
    /// Mean tracking error of the last episodes, degrees.
    pub tracking_deg: f64,
    /// Where the workers' time went.
    pub timing: stats::TimingSums,
}

/// Why a run could not go on.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// Settings or files.
    #[error("{0}")]
    Setup(String),
    /// A checkpoint failed.
    #[error(transparent)]
    Checkpoint(#[from] crate::a3c::CheckpointError),
    /// tch failed.
    #[error("torch: {0}")]
    Torch(#[from] tch::TchError),
}

/// Options of one session of a run.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// The run folder.
    pub out: PathBuf,
    /// Continue from the run's last checkpoint.
    pub resume: bool,
    /// When to stop.
    pub budget: Budget,
    /// Servers to use instead of starting them (one worker each).
    pub servers: Vec<ServerAddress>,
    /// The `spark-server` binary for spawned servers.
    pub server_binary: Option<PathBuf>,
    /// Checkpoint every this many updates.
    pub checkpoint_every: u64,
    /// Draw a progress bar.
    pub progress: bool,
}

/// Runs (or resumes) a training run until the budget is spent or `stop` is set; saves a
/// checkpoint and the learning curve at the end.
pub fn train(
    settings: &RunSettings,
    options: &TrainOptions,
    stop: Arc<AtomicBool>,
) -> Result<Summary, TrainError> {
    tch::set_num_threads(1);
    std::fs::create_dir_all(&options.out)
        .map_err(|e| TrainError::Setup(format!("{}: {e}", options.out.display())))?;
    let checkpoint_dir = options.out.join("checkpoint");
    let reference = Arc::new(settings.reference().map_err(TrainError::Setup)?);
    let probe = Env::new(settings.env_config(None), Arc::clone(&reference), 0);
    let shape = ModelShape {
        observation: probe.observation_len() as i64,
        actor_observation: probe.actor_observation_len() as i64,
        action: probe.action_len() as i64,
        hidden: settings.a3c.hidden,
    };
    drop(probe);
    let global = if options.resume {
        let g = Global::load(&checkpoint_dir)?;
        if g.model().shape() != shape {
            return Err(TrainError::Setup(format!(
                "the checkpoint's network {:?} does not fit this run's {shape:?}",
                g.model().shape()
            )));
        }
        info!(
            "resuming at {} updates, {} steps",
            g.counters.updates, g.counters.steps
        );
        g
    } else {
        Global::seeded(shape, settings.a3c, settings.seed as i64)?
    };
    settings.save(&options.out).map_err(TrainError::Setup)?;
    let log_path = options.out.join("progress.csv");
    if !options.resume {
        let _ = std::fs::remove_file(&log_path);
    }
    let previous_seconds = stats::read_log(&log_path).last().map_or(0.0, |r| r.seconds);
    let global = Arc::new(Mutex::new(global));
    let (tx, rx) = std::sync::mpsc::channel();
    let workers = if options.servers.is_empty() {
        settings.workers
    } else {
        options.servers.len()
    };
    let mut handles = Vec::with_capacity(workers);
    for w in 0..workers {
        let source = match options.servers.get(w) {
            Some(a) => WorldSource::External {
                agent: a.agent,
                monitor: a.monitor,
            },
            None => {
                let binary = match &options.server_binary {
                    Some(b) => b.clone(),
                    None => crate::servers::find_server_binary().ok_or_else(|| {
                        TrainError::Setup(crate::servers::ServerError::NotFound.to_string())
                    })?,
                };
                WorldSource::Spawn(crate::servers::ServerSpec {
                    binary,
                    flags: settings.server_flags.clone(),
                    log: Some(options.out.join("servers").join(format!("worker-{w}.log"))),
                })
            }
        };
        let seed = settings
            .seed
            .wrapping_add(1000 * w as u64 + global_updates(&global));
        let env = Env::new(settings.env_config(None), Arc::clone(&reference), seed);
        let worker = Worker::new(
            w,
            Arc::clone(&global),
            env,
            source,
            seed,
            tx.clone(),
            Arc::clone(&stop),
        )
        .with_step_budget(options.budget.steps);
        let handle = std::thread::Builder::new()
            .name(format!("worker-{w}"))
            .spawn(move || worker.run())
            .map_err(|e| TrainError::Setup(format!("cannot start worker {w}: {e}")))?;
        handles.push(handle);
    }
    drop(tx);

    let bar = if options.progress {
        let b = ProgressBar::new_spinner();
        b.set_style(
            ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        b.enable_steady_tick(Duration::from_millis(200));
        b
    } else {
        ProgressBar::hidden()
    };
    let start = Instant::now();
    let deadline = options
        .budget
        .minutes
        .map(|m| start + Duration::from_secs_f64(m * 60.0));
    let mut recent = Recent::default();
    let mut counters = global_counters(&global);
    let steps_before = counters.steps;
    let mut episodes_this_session = 0u64;
    let (mut heals, mut restarts) = (0u64, 0u64);
    let mut last_row = (Instant::now(), counters.steps);
    let mut last_checkpoint = counters.updates;
    let mut timing = stats::TimingSums::default();
    let mut open_workers = workers;
    while open_workers > 0 {
        match rx.recv_timeout(Duration::from_millis(200)) {
            Ok(WorkerEvent::Episode {
                ret,
                tracking_deg,
                fallen,
                ..
            }) => {
                recent.push(ret, tracking_deg, fallen);
                episodes_this_session += 1;
                let mut g = global.lock().unwrap_or_else(|p| p.into_inner());
                g.counters.episodes += 1;
            }
            Ok(WorkerEvent::Update {
                counters: c,
                timing: t,
                steps,
                ..
            }) => {
                counters = c;
                timing.add(&t, steps);
            }
            Ok(WorkerEvent::Healed { worker, heal }) => {
                heals += 1;
                restarts += u64::from(heal.restarted_server);
                info!("worker {worker} healed: {}", heal.reason);
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => open_workers = 0,
        }
        let done = deadline.is_some_and(|d| Instant::now() >= d)
            || options.budget.steps.is_some_and(|s| counters.steps >= s);
        if done {
            stop.store(true, Ordering::Relaxed);
        }
        let (mean_return, tracking, falls) = recent.means();
        if last_row.0.elapsed() >= Duration::from_secs(2) {
            counters = global_counters(&global);
            let dt = last_row.0.elapsed().as_secs_f64();
            let row = Row {
                updates: counters.updates,
                steps: counters.steps,
                episodes: counters.episodes,
                seconds: previous_seconds + start.elapsed().as_secs_f64(),
                steps_per_second: (counters.steps - last_row.1) as f64 / dt,
                mean_return,
                tracking_deg: tracking,
                fall_rate: falls,
                reconnects: heals,
            };
            if let Err(e) = stats::append(&log_path, &row) {
                warn!("cannot write {}: {e}", log_path.display());
            }
            bar.set_message(format!(
                "updates {} | steps {} ({:.0}/s) | episodes {} ({:.1}/s) | return {:.2} | tracking {:.1}° | falls {:.0}% | heals {} | {}",
                row.updates,
                row.steps,
                row.steps_per_second,
                row.episodes,
                episodes_this_session as f64 / start.elapsed().as_secs_f64().max(1e-9),
                mean_return,
                tracking,
                100.0 * falls,
                heals,
                timing.describe(),
            ));
            last_row = (Instant::now(), counters.steps);
        }
        if counters.updates >= last_checkpoint + options.checkpoint_every {
            save(&global, &checkpoint_dir)?;
            last_checkpoint = counters.updates;
        }
        if stop.load(Ordering::Relaxed) && handles.iter().all(|h| h.is_finished()) {
            break;
        }
    }
    for h in handles {
        if h.join().is_err() {
            warn!("a worker panicked");
        }
    }
    bar.finish_and_clear();
    save(&global, &checkpoint_dir)?;
    let counters = global_counters(&global);
    let rows = stats::read_log(&log_path);
    if let Err(e) = plot::learning_curve(
        &options.out.join("learning_curve.png"),
        &reference.name,
        &rows,
    ) {
        warn!("{e}");
    }
    let (mean_return, tracking_deg, _) = recent.means();
    Ok(Summary {
        counters,
        seconds: start.elapsed().as_secs_f64(),
        session_steps: counters.steps - steps_before,
        heals,
        restarts,
        mean_return,
        tracking_deg,
        timing,
    })
}

fn global_counters(global: &Mutex<Global>) -> Counters {
    global.lock().unwrap_or_else(|p| p.into_inner()).counters
}

fn global_updates(global: &Mutex<Global>) -> u64 {
    global_counters(global).updates
}

fn save(global: &Mutex<Global>, dir: &Path) -> Result<(), TrainError> {
    global.lock().unwrap_or_else(|p| p.into_inner()).save(dir)?;
    Ok(())
}
