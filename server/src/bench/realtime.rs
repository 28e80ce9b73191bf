//! `spark-server bench --real-time`: the server loop in this process in real-time mode
//! (SimSpark's default: no sync), the real listeners and network threads on loopback, and raw
//! TCP agents that answer every perception with a sine velocity on every joint, as a team
//! running on its own clock would (no `(syn)`). After the agents joined and a warm-up, the
//! loop's cycle start lateness ([`crate::sim::Lateness`]) is restarted and measured for
//! `--seconds` of wall time; vision is on, as always. Prints per case: cycles per wall second,
//! perceptions per second reaching agent 0, lateness p50/p99/max, the cycles 2 ms late or
//! more, the simulation thread's CPU per cycle and the CPU time the hypervisor stole
//! (`/proc/stat`); the load average before and after.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::{Agents, BenchArgs, BenchError, WARMUP, play_on, thread_cpu_ns};
use crate::config::Config;
use crate::net::{Doorbell, Listeners};
use crate::sim::{Lateness, PHASE_NAMES, Phases, Sim, SimConfig};
use crate::world::World;

/// The lateness the target allows at the 99th percentile.
const TARGET: Duration = Duration::from_millis(2);

/// Runs the real-time cases and prints one line per case.
pub(super) fn run(args: &BenchArgs, setup: super::Setup<'_>) -> Result<(), BenchError> {
    let robot_type = args.robot_type.min(4);
    // A day at most; nonsense (negative, NaN) means the default.
    let seconds = if args.seconds.is_finite() && args.seconds > 0.0 {
        args.seconds.min(86_400.0)
    } else {
        10.0
    };
    println!(
        "spark-server bench --real-time: {seconds} s per run, robot type {robot_type}, no sync, \
         agents answer every perception (sine on every joint), vision on; load average {}",
        load_average()
    );
    for &n in &args.agents {
        let n = n.max(1);
        let r = measure(n, seconds, robot_type, false, &setup.config())?;
        println!("{n:>3} agents: {}", r.describe());
        println!("     phases, mean/max ms: {}", r.describe_phases());
        if args.game {
            let g = measure(n, seconds, robot_type, true, &setup.config())?;
            println!("{n:>3} agents, game in play (types 0-4): {}", g.describe());
            println!("     phases, mean/max ms: {}", g.describe_phases());
        }
    }
    println!("load average after: {}", load_average());
    Ok(())
}

/// `/proc/loadavg`'s first three fields (`?` if unreadable).
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|t| t.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// Time stolen from this VM's CPUs by the hypervisor so far (`/proc/stat`'s steal, all
/// CPUs summed), ns; 0 if unreadable (not a VM, or no such field).
fn steal_ns() -> u64 {
    std::fs::read_to_string("/proc/stat")
        .ok()
        .and_then(|t| {
            let line = t.lines().next()?.to_owned();
            // cpu user nice system idle iowait irq softirq steal ...
            line.split_whitespace().nth(8)?.parse::<u64>().ok()
        })
        .map_or(0, |ticks| ticks * 10_000_000)
}

/// What one real-time run measured.
struct RealTime {
    /// Cycles run in the window.
    cycles: u64,
    /// The window, wall time.
    wall: Duration,
    /// Perceptions agent 0 received in the window.
    perceptions: u64,
    /// Cycle start lateness in the window.
    lateness: Lateness,
    /// Wall time of each cycle's work in the window.
    work: Lateness,
    /// The same per phase.
    phases: Phases,
    /// CPU time of the simulation thread in the window, ns.
    sim_cpu_ns: u64,
    /// CPU time stolen by the hypervisor in the window (all CPUs), ns.
    steal_ns: u64,
}

impl RealTime {
    /// Mean and maximum wall time of each phase, ms.
    fn describe_phases(&self) -> String {
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        PHASE_NAMES
            .iter()
            .enumerate()
            .map(|(i, name)| {
                format!(
                    "{name} {:.2}/{:.2}",
                    ms(self.phases.mean(i)),
                    ms(self.phases.max[i])
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn describe(&self) -> String {
        let s = self.wall.as_secs_f64().max(1e-9);
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        let l = &self.lateness;
        format!(
            "{:.1} cycles/s over {:.1} s ({:.1} perceptions/s to agent 0); cycle start lateness \
             p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms; {} of {} cycles 2 ms late or more \
             ({} of them overran; p99 target {}); simulation thread CPU {:.2} ms/cycle; \
             cycle work p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms; vCPU steal {:.0} ms",
            self.cycles as f64 / s,
            s,
            self.perceptions as f64 / s,
            ms(l.percentile(0.5)),
            ms(l.percentile(0.99)),
            ms(l.max()),
            l.at_least(TARGET),
            l.cycles(),
            l.late_overruns(),
            if l.percentile(0.99) < TARGET {
                "met"
            } else {
                "missed"
            },
            self.sim_cpu_ns as f64 * 1e-6 / self.cycles.max(1) as f64,
            ms(self.work.percentile(0.5)),
            ms(self.work.percentile(0.99)),
            ms(self.work.max()),
            self.steal_ns as f64 * 1e-6
        )
    }
}

/// The simulation thread's side of the measurement: where the window started.
struct Window {
    start: Instant,
    cycles: u64,
    cpu_ns: u64,
}

/// Signals from the bench to the simulation thread, looked at after every cycle.
#[derive(Default)]
struct Control {
    /// Start the window (restart the lateness) after this cycle.
    mark: AtomicBool,
    /// Stop after this cycle.
    stop: AtomicBool,
}

/// The server in this process: the network runtime and the simulation thread.
struct InProcess {
    runtime: tokio::runtime::Runtime,
    sim: JoinHandle<(crate::sim::SimStats, Option<Window>, Instant, u64)>,
    control: Arc<Control>,
    agent: SocketAddr,
    monitor: SocketAddr,
}

/// Starts the server as `spark-server` does (listeners, doorbell, simulation thread), in
/// real-time mode without sync, where `config` says (the bench: free loopback ports).
fn start(config: &Config) -> Result<InProcess, BenchError> {
    let runtime = crate::app::runtime(config.net_threads, "spark-net")?;
    let listeners =
        runtime.block_on(Listeners::bind(config.agent_addr(), config.monitor_addr()))?;
    let (agent, monitor) = listeners.local_addrs()?;
    let (events_tx, events_rx) = std::sync::mpsc::channel();
    let bell = Doorbell::new();
    {
        let _guard = runtime.enter();
        listeners.serve(events_tx, config.net_config(), Arc::clone(&bell));
    }
    let control = Arc::new(Control::default());
    let ctl = Arc::clone(&control);
    let (sim_config, world) = (SimConfig::from(config), World::new(config.world_config()));
    let sim = std::thread::Builder::new()
        .name("spark-sim".into())
        .spawn(move || {
            let mut window = None;
            let stats = Sim::new(sim_config, world, events_rx)
                .with_doorbell(bell)
                .run_while(|sim| {
                    if ctl.mark.swap(false, Ordering::AcqRel) {
                        sim.restart_lateness();
                        window = Some(Window {
                            start: Instant::now(),
                            cycles: sim.stats().cycles,
                            cpu_ns: thread_cpu_ns(),
                        });
                    }
                    !ctl.stop.load(Ordering::Acquire)
                });
            (stats, window, Instant::now(), thread_cpu_ns())
        })?;
    Ok(InProcess {
        runtime,
        sim,
        control,
        agent,
        monitor,
    })
}

/// One real-time run with `n` agents (a game in play if `game`).
fn measure(
    n: usize,
    seconds: f64,
    robot_type: u8,
    game: bool,
    config: &Config,
) -> Result<RealTime, BenchError> {
    let server = start(config)?;
    let agents = Agents::spawn(server.agent, n, robot_type, game, false);
    let measured = agents.map(|agents| {
        let r = window(&server, &agents, seconds, game);
        agents.stop();
        (agents, r)
    });
    server.control.stop.store(true, Ordering::Release);
    let joined = server.sim.join();
    // Closing the sockets ends the agents blocked on a read.
    server.runtime.shutdown_background();
    let (agents, r) = measured?;
    agents.join();
    let (perceptions, steal_ns) = r?;
    let (stats, window, end, cpu_end) =
        joined.map_err(|_| BenchError::Server("the simulation thread panicked".into()))?;
    let w = window.ok_or_else(|| BenchError::Server("the window never started".into()))?;
    Ok(RealTime {
        cycles: stats.cycles.saturating_sub(w.cycles),
        wall: end.saturating_duration_since(w.start),
        perceptions,
        lateness: stats.lateness,
        work: stats.work,
        phases: stats.phases,
        sim_cpu_ns: cpu_end.saturating_sub(w.cpu_ns),
        steal_ns,
    })
}

/// Warms up, measures for `seconds` and returns the perceptions agent 0 received meanwhile
/// and the CPU time the hypervisor stole meanwhile, ns.
fn window(
    server: &InProcess,
    agents: &Agents,
    seconds: f64,
    game: bool,
) -> Result<(u64, u64), BenchError> {
    // The trainer connection stays open for the run and is read, as a monitor would.
    let _trainer = if game {
        Some(play_on(Some(server.monitor))?)
    } else {
        None
    };
    agents.wait_for(agents.perceptions() + WARMUP)?;
    let (p0, steal0) = (agents.perceptions(), steal_ns());
    server.control.mark.store(true, Ordering::Release);
    std::thread::sleep(Duration::from_secs_f64(seconds));
    Ok((
        agents.perceptions().saturating_sub(p0),
        steal_ns().saturating_sub(steal0),
    ))
}
