//! The learning subcommands: `train`, `eval`, `play`, `replay`, `bench` and `demo`.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::{Context as _, bail};
use clap::Args;
use spark_agent::a3c::Global;
use spark_agent::env::action::ActionMode;
use spark_agent::env::reward::RewardConfig;
use spark_agent::episode::{Episode, replay as run_replay};
use spark_agent::evaluate::{Driver, EvalWorld, Report, evaluate};
use spark_agent::servers::{ServerProcess, ServerSpec, find_server_binary};
use spark_agent::train::settings::ClipSource;
use spark_agent::train::{Budget, RunSettings, ServerAddress, TrainOptions, train as run_train};
use spark_motions::render::contact_sheet;

/// Settings shared by the commands that build a run.
#[derive(Debug, Args, Clone)]
pub struct RunArgs {
    /// Clip: a clip file, or a hand-made clip (wave, squat, walk-in-place, hands-opposite);
    /// required except with `train --resume`, which takes the run's (given with `--resume`, the
    /// run goes on with this clip instead: a curriculum step, such as the same walk played
    /// faster; its learned joints must be the run's).
    #[arg(long)]
    pub(crate) clip: Option<String>,
    /// Workers (default: the number of cores).
    #[arg(long)]
    pub(crate) workers: Option<usize>,
    /// Seed of weights, start frames and exploration.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Reward file (TOML; default: the built-in config/rewards.toml).
    #[arg(long)]
    pub(crate) rewards: Option<PathBuf>,
    /// Longest episode in steps of 0.02 s.
    #[arg(long, default_value_t = 250)]
    pub(crate) max_steps: usize,
    /// Start every episode at frame 0 instead of a random frame.
    #[arg(long)]
    pub(crate) no_random_start: bool,
    /// How actions drive the joints.
    #[arg(long, value_enum, default_value_t = ActionMode::Residual)]
    pub(crate) mode: ActionMode,
    /// Proportional gain of the baseline controller, 1/s.
    #[arg(long, default_value_t = 10.0)]
    pub(crate) kp: f64,
    /// Largest learned correction, rad/s (residual mode).
    #[arg(long, default_value_t = 1.0)]
    pub(crate) residual_scale: f64,
    /// Learn every joint, not only those the clip moves.
    #[arg(long)]
    pub(crate) all_joints: bool,
    /// Adam learning rate.
    #[arg(long)]
    pub(crate) learning_rate: Option<f64>,
}

impl RunArgs {
    /// The `--clip` given.
    fn clip(&self) -> anyhow::Result<&str> {
        self.clip.as_deref().context(
            "--clip is required (a clip file or wave, squat, walk-in-place, hands-opposite)",
        )
    }

    fn settings(&self) -> anyhow::Result<RunSettings> {
        let mut s = RunSettings::new(ClipSource::parse(self.clip()?));
        if let Some(w) = self.workers {
            if w == 0 {
                bail!("--workers must be at least 1");
            }
            s.workers = w;
        }
        s.seed = self.seed;
        if let Some(path) = &self.rewards {
            s.rewards = RewardConfig::load(path)?;
        }
        s.max_steps = self.max_steps.max(1);
        s.random_start = !self.no_random_start;
        s.control.mode = self.mode;
        s.control.kp = self.kp;
        s.control.residual_scale = self.residual_scale;
        s.control.all_joints = self.all_joints;
        if let Some(lr) = self.learning_rate {
            s.a3c.learning_rate = lr;
        }
        s.reference().map_err(anyhow::Error::msg)?;
        Ok(s)
    }
}

/// Where servers come from (before or after the subcommand: see `cli::Cli`).
#[derive(Debug, Args, Clone, Default)]
pub struct WorldArgs {
    /// Use running servers (HOST:PORT = agent port, monitor port + 100; or
    /// HOST:PORT/MONITOR_PORT), one worker each, instead of starting them; repeat the flag
    /// or separate them with commas for several.
    #[arg(
        long = "server",
        global = true,
        value_name = "HOST:PORT",
        value_delimiter = ','
    )]
    pub servers: Vec<ServerAddress>,
    /// The spark-server binary to start (default: next to spark-agent, then PATH).
    #[arg(long, global = true, value_name = "FILE")]
    pub server_bin: Option<PathBuf>,
}

impl WorldArgs {
    /// Whether any of these flags was given.
    pub fn given(&self) -> bool {
        !self.servers.is_empty() || self.server_bin.is_some()
    }
}

impl WorldArgs {
    pub(crate) fn binary(&self) -> anyhow::Result<PathBuf> {
        match &self.server_bin {
            Some(b) => Ok(b.clone()),
            None => find_server_binary().context(
                "no spark-server binary (build it with cargo build --release, or pass --server-bin)",
            ),
        }
    }

    /// Where evaluation episodes run: the first `--server`, or a fresh server each.
    pub(crate) fn eval_world(&self, log: Option<PathBuf>) -> anyhow::Result<EvalWorld> {
        Ok(match self.servers.first() {
            Some(a) => EvalWorld::External(*a),
            None => EvalWorld::Spawn(ServerSpec {
                binary: self.binary()?,
                flags: Vec::new(),
                log,
            }),
        })
    }
}

/// `train --clip CLIP [--workers N] [--minutes M | --steps S] [--out RUN_DIR] [--seed K]`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    #[command(flatten)]
    pub(crate) run: RunArgs,
    /// Stop after this many minutes.
    #[arg(long)]
    pub(crate) minutes: Option<f64>,
    /// Stop at this many environment steps (over the whole run).
    #[arg(long)]
    pub(crate) steps: Option<u64>,
    /// Run folder (default runs/<clip name>).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Continue the run in --out from its last checkpoint, with its settings.
    #[arg(long)]
    pub(crate) resume: bool,
    /// Checkpoint every this many updates.
    #[arg(long, default_value_t = 200)]
    pub(crate) checkpoint_every: u64,
}

/// `eval --policy RUN [--clip CLIP] [--episodes K]`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Run folder of a training run.
    #[arg(long)]
    pub(crate) policy: PathBuf,
    /// Clip to evaluate on (default: the run's).
    #[arg(long)]
    pub(crate) clip: Option<String>,
    /// Episodes.
    #[arg(long, default_value_t = 5)]
    pub(crate) episodes: usize,
    /// Folder for the recorded episodes and pictures (default RUN/eval).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Longest episode in steps of 0.02 s (default: the run's training episodes; a clip's
    /// episode also ends with the clip).
    #[arg(long)]
    pub(crate) max_steps: Option<usize>,
    /// Draw the policy's actions with its exploration noise (episode K seeded with K) instead of
    /// taking its mean: on the deterministic server every episode from frame 0 is otherwise the
    /// same, so this measures how robust the policy is.
    #[arg(long)]
    pub(crate) sample: bool,
}

/// `play --clip CLIP`: the open-loop baseline.
#[derive(Debug, Args)]
pub struct PlayArgs {
    #[command(flatten)]
    run: RunArgs,
    /// Episodes.
    #[arg(long, default_value_t = 1)]
    episodes: usize,
    /// Folder for the recorded episodes and pictures.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `replay EPISODE [--server HOST:PORT]`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// A recorded episode (`episode-K.json` from eval or play).
    episode: PathBuf,
    /// Extra flags for the server started for the replay (e.g. `--simspark-lag`).
    #[arg(long = "server-flag", allow_hyphen_values = true)]
    server_flags: Vec<String>,
}

/// `plot RUN`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Run folder.
    run: PathBuf,
}

/// `plot`: redraws `learning_curve.png` from `progress.csv`.
pub fn plot(a: PlotArgs) -> anyhow::Result<()> {
    let rows = spark_agent::train::stats::read_log(&a.run.join("progress.csv"));
    if rows.is_empty() {
        bail!("{}: no progress.csv rows", a.run.display());
    }
    let title = RunSettings::load(&a.run)
        .ok()
        .and_then(|s| s.reference().ok())
        .map_or_else(|| "run".to_string(), |r| r.name);
    let out = a.run.join("learning_curve.png");
    spark_agent::train::plot::learning_curve(&out, &title, &rows)?;
    println!("{}", out.display());
    Ok(())
}

fn stop_flag() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    if let Err(e) = ctrlc::set_handler(move || {
        tracing::warn!("interrupted: stopping after the current updates (checkpoint follows)");
        flag.store(true, std::sync::atomic::Ordering::Relaxed);
    }) {
        tracing::warn!("no Ctrl-C handler: {e}");
    }
    stop
}

fn clip_stem(clip: &str) -> String {
    Path::new(clip)
        .file_stem()
        .map_or_else(|| clip.to_string(), |s| s.to_string_lossy().into_owned())
}

/// `train`.
pub fn train(a: TrainArgs, world: &WorldArgs) -> anyhow::Result<()> {
    let out = match (&a.out, a.resume) {
        (Some(out), _) => out.clone(),
        (None, true) => bail!("--resume needs the run's --out folder"),
        (None, false) => PathBuf::from("runs").join(clip_stem(a.run.clip()?)),
    };
    let settings = if a.resume {
        let mut s = RunSettings::load(&out).map_err(anyhow::Error::msg)?;
        if let Some(c) = &a.run.clip {
            s.clip = ClipSource::parse(c);
        }
        s
    } else {
        a.run.settings()?
    };
    let options = TrainOptions {
        out: out.clone(),
        resume: a.resume,
        budget: Budget {
            minutes: a.minutes,
            steps: a.steps,
        },
        servers: world.servers.clone(),
        server_binary: if world.servers.is_empty() {
            Some(world.binary()?)
        } else {
            None
        },
        checkpoint_every: a.checkpoint_every.max(1),
        progress: true,
    };
    if a.minutes.is_none() && a.steps.is_none() {
        tracing::info!("no --minutes or --steps: training until Ctrl-C");
    }
    let s = run_train(&settings, &options, stop_flag())?;
    println!(
        "trained {} updates, {} steps, {} episodes in {:.0} s ({:.0} steps/s this session); mean return {:.3}, tracking {:.2}°; {} failures healed, {} servers restarted",
        s.counters.updates,
        s.counters.steps,
        s.counters.episodes,
        s.seconds,
        s.session_steps as f64 / s.seconds.max(1e-9),
        s.mean_return,
        s.tracking_deg,
        s.heals,
        s.restarts
    );
    println!("run folder: {}", out.display());
    Ok(())
}

fn print_report(label: &str, r: &Report) {
    if let Some(reset) = &r.reset {
        for l in reset.limitations() {
            println!("{label}: could not reset exactly: {l}");
        }
    }
    let [left, right] = r.foot_lift();
    let (travel, clip_travel) = r.travel_m();
    println!(
        "{label}: {} episodes of {:.1} s, tracking error {:.2}°, falls {:.0}%, mean return {:.3}, foot lift left {:.1} cm, right {:.1} cm, travelled {:.2} m (clip {:.2} m)",
        r.episodes.len(),
        r.seconds(),
        r.tracking_deg(),
        100.0 * r.fall_rate(),
        r.mean_return(),
        100.0 * left,
        100.0 * right,
        travel,
        clip_travel
    );
}

fn pictures(dir: &Path, settings: &RunSettings, report: &Report) -> anyhow::Result<()> {
    let reference = settings.reference().map_err(anyhow::Error::msg)?;
    if let Some(first) = report.episodes.first() {
        let sheet = dir.join("motion_sheet.png");
        contact_sheet(&sheet, &first.motion, &reference.model, None, 8)?;
        let clip = settings
            .clip
            .load(settings.robot_type)
            .map_err(anyhow::Error::msg)?;
        contact_sheet(
            dir.join("reference_sheet.png"),
            &clip,
            &reference.model,
            None,
            8,
        )?;
        println!(
            "contact sheets: {} (robot), {} (clip)",
            sheet.display(),
            dir.join("reference_sheet.png").display()
        );
    }
    Ok(())
}

/// `eval`.
pub fn eval(a: EvalArgs, world: &WorldArgs) -> anyhow::Result<()> {
    tch::set_num_threads(1);
    let mut settings = RunSettings::load(&a.policy).map_err(anyhow::Error::msg)?;
    if let Some(c) = &a.clip {
        settings.clip = ClipSource::parse(c);
    }
    if let Some(m) = a.max_steps {
        settings.max_steps = m.max(1);
    }
    let global = Global::load(&a.policy.join("checkpoint"))?;
    let reference = Arc::new(settings.reference().map_err(anyhow::Error::msg)?);
    let out = a.out.clone().unwrap_or_else(|| a.policy.join("eval"));
    let world = world.eval_world(Some(out.join("server.log")))?;
    let (driver, label) = if a.sample {
        (Driver::Sampled(global.model(), 0), "policy (sampled)")
    } else {
        (Driver::Policy(global.model()), "policy")
    };
    let report = evaluate(
        &driver,
        Arc::clone(&reference),
        settings.env_config(None),
        &world,
        a.episodes,
        Some(&out),
    )?;
    print_report(label, &report);
    let baseline = evaluate(
        &Driver::Baseline,
        reference,
        settings.env_config(None),
        &world,
        a.episodes.clamp(1, 2),
        None,
    )?;
    print_report("open-loop baseline", &baseline);
    pictures(&out, &settings, &report)?;
    println!("recorded episodes: {}", out.display());
    Ok(())
}

/// `play`.
pub fn play(a: PlayArgs, world: &WorldArgs) -> anyhow::Result<()> {
    let settings = a.run.settings()?;
    let reference = Arc::new(settings.reference().map_err(anyhow::Error::msg)?);
    let out = match &a.out {
        Some(out) => out.clone(),
        None => PathBuf::from("runs").join(format!("{}-play", clip_stem(a.run.clip()?))),
    };
    let world = world.eval_world(Some(out.join("server.log")))?;
    let report = evaluate(
        &Driver::Baseline,
        reference,
        settings.env_config(None),
        &world,
        a.episodes.max(1),
        Some(&out),
    )?;
    print_report("open-loop baseline", &report);
    pictures(&out, &settings, &report)?;
    Ok(())
}

/// `replay`.
pub fn replay(a: ReplayArgs, world: &WorldArgs) -> anyhow::Result<()> {
    let episode = Episode::load(&a.episode)?;
    let _server;
    let address = match world.servers.first() {
        Some(s) => *s,
        None => {
            let spec = ServerSpec {
                binary: world.binary()?,
                flags: a.server_flags.clone(),
                log: None,
            };
            let s = ServerProcess::spawn(&spec)?;
            let addr = ServerAddress {
                agent: s.agent,
                monitor: s.monitor,
            };
            _server = s;
            addr
        }
    };
    let report = run_replay(
        &episode,
        address.agent,
        address.monitor,
        Duration::from_secs(10),
    )?;
    match report.mismatch {
        None => {
            println!(
                "replay matches: {} perceptions identical to the recording ({} steps)",
                report.compared,
                episode.steps()
            );
            Ok(())
        }
        Some(m) => {
            println!(
                "replay differs at step {} (after {} identical perceptions):\n  recorded: {}\n  replayed: {}",
                m.step,
                report.compared - 1,
                m.expected,
                m.got
            );
            bail!("replay does not match the recording")
        }
    }
}
