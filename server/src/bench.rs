//! `spark-server bench`: this binary started as a real server in `--train` mode against raw
//! TCP agents that answer every perception with a sine velocity on every joint and `(syn)`;
//! prints simulated cycles per wall second and the server's CPU time per cycle, next to the
//! bare physics step rate of the same world measured in-process, so the protocol's share shows.
//! Build with `--release`: `cargo run --release -p spark-server -- bench`.
//!
//! `spark-server bench --real-time` instead runs the server loop in this process in real-time
//! mode (SimSpark's default: no sync) and prints how late its cycles start ([`realtime`]).

mod realtime;
mod setup;

use std::io::{BufReader, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use clap::Args;
use spark_rsg::SearchPath;

use crate::child::{ChildError, ChildServer, frame, recv};
use crate::config::{Flags, LogFlags};
use crate::world::{World, WorldConfig};
pub use setup::Setup;

/// Bench options.
#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Agent counts to measure (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = vec![1usize, 22])]
    pub agents: Vec<usize>,
    /// Cycles measured per run (after a warm-up of 100).
    #[arg(long, default_value_t = 2000)]
    pub cycles: u64,
    /// Robot type of every robot (0-4).
    #[arg(long, default_value_t = 0)]
    pub robot_type: u8,
    /// Also measure each count as a game in play: types 0-4 in turn per team (within
    /// SimSpark's type limits), numbers 1-11, PlayOn set by the trainer, so the referee, the
    /// ball and vision of robots with teams all run.
    #[arg(long)]
    pub game: bool,
    /// Measure real-time mode instead: the server loop in this process on its 20 ms schedule,
    /// agents answering every perception without `(syn)`; prints cycles/s and how late the
    /// cycles started (p50/p99/max).
    #[arg(long)]
    pub real_time: bool,
    /// Wall seconds measured per real-time run (after the agents joined and a warm-up).
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
}

/// Why the bench failed.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// I/O with the server or the system.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The server did not start as expected.
    #[error("server: {0}")]
    Server(String),
    /// The robot model did not load or build.
    #[error("model: {0}")]
    Model(String),
}

const WARMUP: u64 = 100;

/// Every joint effector of the Nao (type 4 adds the toes).
fn effectors(robot_type: u8) -> Vec<String> {
    let mut v: Vec<String> = ["he1", "he2"].iter().map(|s| s.to_string()).collect();
    for side in ["l", "r"] {
        v.extend((1..=4).map(|i| format!("{side}ae{i}")));
        let legs = if robot_type == 4 { 7 } else { 6 };
        v.extend((1..=legs).map(|i| format!("{side}le{i}")));
    }
    v
}

/// Writes the framed command of one reply into `out` (reused, so the agents allocate
/// nothing per cycle): a sine velocity on every joint, and `(syn)` if asked.
fn sine_frame(out: &mut Vec<u8>, effectors: &[String], t: f64, phase: f64, syn: bool) {
    out.clear();
    out.extend_from_slice(&[0; 4]);
    for (i, e) in effectors.iter().enumerate() {
        let v = 1.5 * (std::f64::consts::TAU * 0.5 * t + phase + i as f64 * 0.3).cos();
        // Writing into a Vec cannot fail.
        let _ = write!(out, "({e} {v:.3})");
    }
    if syn {
        out.extend_from_slice(b"(syn)");
    }
    let len = (out.len() - 4) as u32;
    out[..4].copy_from_slice(&len.to_be_bytes());
}

/// Runs the bench and prints one line per agent count; its servers listen and log as the
/// network flags and the log level say ([`Setup`]).
pub fn run(args: &BenchArgs, flags: &Flags, log: &LogFlags) -> Result<(), BenchError> {
    let setup = Setup { flags, log };
    if args.real_time {
        return realtime::run(args, setup);
    }
    let robot_type = args.robot_type.min(4);
    println!(
        "spark-server bench: {} cycles per run, robot type {robot_type}, sine on every joint",
        args.cycles
    );
    for &n in &args.agents {
        let n = n.max(1);
        let bare = bare_physics(n, args.cycles, robot_type)?;
        let s = served(n, args.cycles, robot_type, false, setup)?;
        println!(
            "{n:>3} agents: {:>8.0} cycles/s over TCP, server CPU {:>7.1} µs/cycle (user {:.0}, sys {:.0}, {:.1} context switches{}); bare physics {:>8.0} steps/s, CPU {:.1} µs/step; served/bare {:.0}%, CPU overhead {:.1} µs/cycle",
            s.rate,
            s.cpu_us,
            s.user_us,
            s.sys_us,
            s.switches,
            awake_note(s.cpus_awake),
            bare.rate,
            bare.cpu_us,
            100.0 * s.rate / bare.rate,
            s.cpu_us - bare.cpu_us
        );
        if args.game {
            let g = served(n, args.cycles, robot_type, true, setup)?;
            println!(
                "{n:>3} agents, game in play (types 0-4): {:>8.0} cycles/s over TCP, server CPU {:>7.1} µs/cycle (user {:.0}, sys {:.0}, {:.1} context switches{})",
                g.rate,
                g.cpu_us,
                g.user_us,
                g.sys_us,
                g.switches,
                awake_note(g.cpus_awake)
            );
        }
    }
    Ok(())
}

/// Whether the served run's CPUs were held awake, for the result line.
fn awake_note(awake: bool) -> &'static str {
    if awake {
        ", CPUs held awake"
    } else {
        ", CPUs free to halt"
    }
}

/// The bare world's step rate and CPU time per step.
struct Bare {
    rate: f64,
    cpu_us: f64,
}

/// CPU time of the calling thread so far, ns (0 if unreadable).
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .map(|t| first_number(&t))
        .unwrap_or(0)
}

/// Steps per second of the world alone with `n` robots under the same commands.
fn bare_physics(n: usize, cycles: u64, robot_type: u8) -> Result<Bare, BenchError> {
    let model = spark_rsg::load_robot(
        &SearchPath::new(),
        spark_rsg::NAO_HETERO,
        &[robot_type.to_string()],
    )
    .map_err(|e| BenchError::Model(e.to_string()))?;
    let mut world = World::new(WorldConfig::default());
    let mut robots = Vec::new();
    for i in 0..n {
        let (x, y) = (-14.0 + 1.2 * (i % 20) as f64, -1.0 - 1.2 * (i / 20) as f64);
        robots.push(
            world
                .spawn_robot(&model, x, y, 0.0)
                .map_err(|e| BenchError::Model(e.to_string()))?,
        );
    }
    let eff = effectors(robot_type);
    let mut measure = |count: u64, offset: u64| {
        let start = Instant::now();
        for c in 0..count {
            let t = (c + offset) as f64 * 0.02;
            for (k, r) in robots.iter().enumerate() {
                for (i, e) in eff.iter().enumerate() {
                    let v =
                        1.5 * (std::f64::consts::TAU * 0.5 * t + k as f64 + i as f64 * 0.3).cos();
                    let _ = world.set_hinge_velocity(*r, e, v);
                }
            }
            world.step();
        }
        start.elapsed()
    };
    measure(WARMUP, 0);
    let cpu0 = thread_cpu_ns();
    let elapsed = measure(cycles, WARMUP);
    let cpu = thread_cpu_ns().saturating_sub(cpu0);
    Ok(Bare {
        rate: cycles as f64 / elapsed.as_secs_f64(),
        cpu_us: cpu as f64 * 1e-3 / cycles as f64,
    })
}

/// What the server process has used so far, summed over its threads.
#[derive(Debug, Clone, Copy, Default)]
struct Usage {
    /// Nanoseconds on a CPU (schedstat).
    cpu_ns: u64,
    /// User and system time in clock ticks (`/proc/PID/stat`, 100 per second on Linux).
    user_ticks: u64,
    sys_ticks: u64,
    /// Context switches (voluntary + involuntary): roughly the thread wake-ups.
    switches: u64,
}

/// Clock ticks per second of `/proc/PID/stat` (USER_HZ, 100 on every Linux build).
const TICKS_PER_S: f64 = 100.0;

fn usage(pid: u32) -> Result<Usage, BenchError> {
    let mut u = Usage::default();
    for task in std::fs::read_dir(format!("/proc/{pid}/task"))? {
        let dir = task?.path();
        // A thread may end between the listing and the read: skip it.
        if let Ok(text) = std::fs::read_to_string(dir.join("schedstat")) {
            u.cpu_ns += first_number(&text);
        }
        if let Ok(text) = std::fs::read_to_string(dir.join("stat")) {
            // Fields after the parenthesised name: state is field 3, utime 14, stime 15.
            if let Some(rest) = text.rsplit_once(')').map(|(_, r)| r) {
                let f: Vec<&str> = rest.split_whitespace().collect();
                u.user_ticks += f.get(11).and_then(|v| v.parse().ok()).unwrap_or(0);
                u.sys_ticks += f.get(12).and_then(|v| v.parse().ok()).unwrap_or(0);
            }
        }
        if let Ok(text) = std::fs::read_to_string(dir.join("status")) {
            for line in text.lines() {
                if line.starts_with("voluntary_ctxt_switches")
                    || line.starts_with("nonvoluntary_ctxt_switches")
                {
                    u.switches += line.split(':').nth(1).map(first_number).unwrap_or_default();
                }
            }
        }
    }
    Ok(u)
}

fn first_number(text: &str) -> u64 {
    text.split_whitespace()
        .next()
        .and_then(|v| v.parse::<u64>().ok())
        .unwrap_or(0)
}

/// Environment variable with a command line the server is started under (split at
/// spaces), e.g. `valgrind --tool=callgrind` or `strace -c -f -o FILE`, for profiling the
/// served path.
pub const WRAP_ENV: &str = "SPARK_BENCH_WRAP";
/// Environment variable with extra server flags (split at spaces), e.g. `--net-threads 1`.
pub const ARGS_ENV: &str = "SPARK_BENCH_SERVER_ARGS";

/// The server under test: this binary in `--train` mode with the bench's network flags
/// ([`Setup::child_args`]) and those of [`ARGS_ENV`], under the command of [`WRAP_ENV`].
fn start_server(setup: Setup<'_>) -> Result<ChildServer, BenchError> {
    let words = |var| -> Vec<String> {
        std::env::var(var)
            .unwrap_or_default()
            .split_whitespace()
            .map(str::to_owned)
            .collect()
    };
    let mut args = setup.child_args();
    args.extend(words(ARGS_ENV));
    let server = ChildServer::start(&args, &words(WRAP_ENV)).map_err(|e| match e {
        ChildError::Io(e) => BenchError::Io(e),
        other => BenchError::Server(other.to_string()),
    })?;
    tracing::info!(
        "bench: server listening: agents {}, monitors {}",
        server.startup.agents,
        server.startup.monitors
    );
    Ok(server)
}

/// What one served run measured, per cycle.
struct Served {
    rate: f64,
    cpu_us: f64,
    user_us: f64,
    sys_us: f64,
    switches: f64,
    cpus_awake: bool,
}

/// Raw TCP agents, one thread each: each builds a robot with `scene`, sends `init`, then
/// answers every perception with a sine velocity on every joint (and `(syn)` if asked).
struct Agents {
    threads: Vec<std::thread::JoinHandle<std::io::Result<()>>>,
    /// Perceptions agent 0 received.
    counter: Arc<AtomicU64>,
    stop: Arc<AtomicBool>,
}

impl Agents {
    /// Connects `n` agents to `addr`, 20 ms apart. In a `game` each team's robots take types
    /// 0-4 in turn (SimSpark refuses an eighth robot of one type) and numbers 1-11.
    fn spawn(
        addr: SocketAddr,
        n: usize,
        robot_type: u8,
        game: bool,
        syn: bool,
    ) -> Result<Agents, BenchError> {
        let counter = Arc::new(AtomicU64::new(0));
        let stop = Arc::new(AtomicBool::new(false));
        let mut threads = Vec::new();
        for k in 0..n {
            let (robot_type, unum) = if game {
                (((k / 2) % 5) as u8, k / 2 + 1)
            } else {
                (robot_type, 0)
            };
            let eff = effectors(robot_type);
            let mut stream = TcpStream::connect(addr)?;
            stream.set_nodelay(true)?;
            stream.set_read_timeout(Some(Duration::from_secs(30)))?;
            let (counter, stop) = (Arc::clone(&counter), Arc::clone(&stop));
            threads.push(std::thread::spawn(move || -> std::io::Result<()> {
                stream.write_all(&frame(&format!(
                    "(scene rsg/agent/nao/nao_hetero.rsg {robot_type})"
                )))?;
                let mut buf = Vec::new();
                recv(&mut stream, &mut buf)?;
                // Outside a game the robots join no team: SimSpark's type limits would
                // refuse all but seven robots of one type.
                let init = if game {
                    let team = if k % 2 == 0 { "BenchL" } else { "BenchR" };
                    format!("(init (unum {unum})(teamname {team}))")
                } else {
                    String::new()
                };
                let first = format!("{init}{}", if syn { "(syn)" } else { "" });
                if !first.is_empty() {
                    stream.write_all(&frame(&first))?;
                }
                // Buffered reads: a perception usually arrives whole, so one read syscall
                // takes in its header and body.
                let mut reader = BufReader::with_capacity(1 << 16, stream.try_clone()?);
                let mut reply = Vec::with_capacity(1024);
                let mut c = 0u64;
                while !stop.load(Ordering::Relaxed) {
                    recv(&mut reader, &mut buf)?;
                    c += 1;
                    if k == 0 {
                        counter.fetch_add(1, Ordering::Relaxed);
                    }
                    sine_frame(&mut reply, &eff, c as f64 * 0.02, k as f64, syn);
                    stream.write_all(&reply)?;
                }
                Ok(())
            }));
            // Let each robot be built before the next agent joins (sync mode never waits
            // for an agent without a robot, so this only spreads the builds over a few
            // cycles).
            std::thread::sleep(Duration::from_millis(20));
        }
        Ok(Agents {
            threads,
            counter,
            stop,
        })
    }

    /// Perceptions agent 0 has received.
    fn perceptions(&self) -> u64 {
        self.counter.load(Ordering::Relaxed)
    }

    /// Waits until agent 0 has received `target` perceptions (10 minutes at most).
    fn wait_for(&self, target: u64) -> Result<(), BenchError> {
        let end = Instant::now() + Duration::from_secs(600);
        while self.perceptions() < target {
            if Instant::now() > end {
                return Err(BenchError::Server("no progress".into()));
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        Ok(())
    }

    /// Asks the agents to stop; they end at their next perception or when the server closes.
    fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Waits for every agent thread (after [`Agents::stop`] and the server gone).
    fn join(self) {
        for t in self.threads {
            let _ = t.join();
        }
    }
}

/// Opens the trainer connection that sets PlayOn (kept open for the run by the caller).
/// Sets PlayOn through a trainer connection, which then reads the monitor stream as a monitor
/// such as RoboViz would (so the server builds and sends every update instead of skipping them
/// for a full queue); the reader ends when the server closes the connection, and the returned
/// stream keeps it open until dropped.
fn play_on(monitor: Option<SocketAddr>) -> Result<TcpStream, BenchError> {
    let monitor = monitor.ok_or_else(|| BenchError::Server("no monitor port".into()))?;
    let mut m = TcpStream::connect(monitor)?;
    m.write_all(&frame("(playMode PlayOn)"))?;
    let mut reader = m.try_clone()?;
    std::thread::spawn(move || std::io::copy(&mut reader, &mut std::io::sink()));
    Ok(m)
}

/// Cycles per second and the server's use per cycle with `n` agents over TCP.
fn served(
    n: usize,
    cycles: u64,
    robot_type: u8,
    game: bool,
    setup: Setup<'_>,
) -> Result<Served, BenchError> {
    let server = start_server(setup)?;
    let pid = server.pid();
    let agents = Agents::spawn(server.startup.agents, n, robot_type, game, true)?;
    // The trainer connection stays open for the run.
    let _trainer = if game {
        Some(play_on(Some(server.startup.monitors))?)
    } else {
        None
    };
    agents.wait_for(agents.perceptions() + WARMUP)?;
    let (c0, u0, t0) = (agents.perceptions(), usage(pid)?, Instant::now());
    agents.wait_for(c0 + cycles)?;
    let (c1, u1, t1) = (agents.perceptions(), usage(pid)?, Instant::now());
    agents.stop();
    let cpus_awake = server
        .startup
        .has_mode(spark_protocol::startup::CPUS_HELD_AWAKE);
    drop(server);
    agents.join();
    let done = (c1 - c0) as f64;
    let per = |a: u64, b: u64| b.saturating_sub(a) as f64 / done;
    Ok(Served {
        rate: done / (t1 - t0).as_secs_f64(),
        cpu_us: per(u0.cpu_ns, u1.cpu_ns) * 1e-3,
        user_us: per(u0.user_ticks, u1.user_ticks) * 1e6 / TICKS_PER_S,
        sys_us: per(u0.sys_ticks, u1.sys_ticks) * 1e6 / TICKS_PER_S,
        switches: per(u0.switches, u1.switches),
        cpus_awake,
    })
}
