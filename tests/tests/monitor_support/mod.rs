//! Shared by the recording, replay, snapshot and monitor-flag tests: playing agents, a
//! recorded game, the replay server, and reading a game log the way a log player does.

#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::Duration;

use spark_e2e::{Client, Server, handshake, mypos, server_binary};
use spark_protocol::monitor::{MonitorMessage, SceneState};
use spark_protocol::trainer::Team;

/// An agent answering every perception with `(syn)`; counts perceptions and keeps the last
/// ground truth.
pub struct Bot {
    /// Perceptions received.
    pub seen: Arc<AtomicU64>,
    /// Last ground-truth torso position.
    pub last: Arc<Mutex<Option<[f64; 3]>>>,
    /// The bot withholds its `(syn)` once it has seen this many perceptions, so a sync-mode
    /// server stops there until it is raised.
    hold: Arc<AtomicU64>,
    stop: Arc<AtomicBool>,
    handle: Option<thread::JoinHandle<()>>,
}

impl Bot {
    /// Builds a robot of `kind`, inits it as `unum` of `team`, and keeps it answering.
    pub fn start(server: &Server, kind: u32, unum: u32, team: &str) -> Bot {
        let scene = format!("rsg/agent/nao/nao_hetero.rsg {kind}");
        let (mut a, _) = handshake(server, &scene, unum, team);
        let seen = Arc::new(AtomicU64::new(0));
        let last = Arc::new(Mutex::new(None));
        let stop = Arc::new(AtomicBool::new(false));
        let hold = Arc::new(AtomicU64::new(u64::MAX));
        let (n, l, s, h) = (
            Arc::clone(&seen),
            Arc::clone(&last),
            Arc::clone(&stop),
            Arc::clone(&hold),
        );
        let handle = thread::spawn(move || {
            while !s.load(Ordering::Relaxed) {
                let Ok(raw) = a.recv_raw() else { return };
                if let Ok(p) = spark_protocol::agent::Perception::parse(&raw) {
                    *l.lock().unwrap() = mypos(&p);
                }
                let now = n.fetch_add(1, Ordering::Relaxed) + 1;
                while now >= h.load(Ordering::Relaxed) && !s.load(Ordering::Relaxed) {
                    thread::sleep(Duration::from_millis(1));
                }
                if a.try_send(b"(syn)").is_err() {
                    return;
                }
            }
        });
        Bot {
            seen,
            last,
            hold,
            stop,
            handle: Some(handle),
        }
    }

    /// Perceptions so far.
    pub fn count(&self) -> u64 {
        self.seen.load(Ordering::Relaxed)
    }

    /// Waits (polling) until the bot has seen `n` perceptions.
    pub fn wait_for(&self, n: u64) {
        while self.count() < n {
            thread::sleep(Duration::from_millis(5));
        }
    }

    /// Lets a sync-mode game run to exactly `n` perceptions of this bot and holds it there
    /// (the bot withholds its `(syn)`) until the next `run_to`. Polling alone overshoots: a
    /// fast server runs dozens of cycles while the test thread sleeps.
    pub fn run_to(&self, n: u64) {
        self.hold.store(n, Ordering::Relaxed);
        self.wait_for(n);
    }

    /// Last ground truth.
    pub fn position(&self) -> [f64; 3] {
        self.last.lock().unwrap().expect("ground truth")
    }
}

impl Drop for Bot {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// A fresh temp path for this test process.
pub fn temp_path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("spark-e2e-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// Records a scripted game into `path`: robot Left 1 (type 0) and Right 2 (type 4); the
/// trainer moves Left 1 to each of `left_moves` (x, y) and Right 2 to (4, -3), one move every
/// 50 cycles; then the server is stopped with `(killsim)` after `cycles` cycles.
/// Returns the robots' last ground truth, left then right.
pub fn record_game(path: &Path, left_moves: &[(f64, f64)], cycles: u64) -> [[f64; 3]; 2] {
    record_game_after(path, "", left_moves, cycles)
}

/// [`record_game`], the trainer sending `first` once both robots are registered.
pub fn record_game_after(
    path: &Path,
    first: &str,
    left_moves: &[(f64, f64)],
    cycles: u64,
) -> [[f64; 3]; 2] {
    let mut server = Server::start(&[
        "--sync",
        "--no-real-time",
        "--ground-truth",
        "--record",
        path.to_str().expect("utf-8 path"),
    ]);
    let left = Bot::start(&server, 0, 1, "Home");
    let right = Bot::start(&server, 4, 2, "Away");
    let mut trainer = server.monitor();
    // After both inits have been applied (a trainer command for an unregistered robot is
    // ignored).
    right.wait_for(5);
    trainer.send(&format!(
        "{first}(agent (team Right) (unum 2) (move 4 -3 0.4 90))"
    ));
    let mut at = left.count();
    for (x, y) in left_moves {
        at += 50;
        left.run_to(at);
        trainer.send(&format!(
            "(agent (team Left) (unum 1) (move {x} {y} 0.4 -90))"
        ));
    }
    left.run_to(cycles);
    let truth = [left.position(), right.position()];
    trainer.send("(killsim)");
    assert!(
        server.wait_exit(Duration::from_secs(30)),
        "killsim stops the server"
    );
    truth
}

/// The lines of a game log, without their newlines.
pub fn log_lines(path: &Path) -> Vec<Vec<u8>> {
    let data = std::fs::read(path).expect("read the game log");
    assert!(data.ends_with(b"\n"), "the log ends with a whole line");
    data.split(|&b| b == b'\n')
        .filter(|l| !l.is_empty())
        .map(<[u8]>::to_vec)
        .collect()
}

/// What a log player shows after lines `0..=k`.
pub fn state_at(lines: &[Vec<u8>], k: usize) -> SceneState {
    let mut state = SceneState::new();
    for (i, line) in lines[..=k].iter().enumerate() {
        let m =
            MonitorMessage::parse_bytes(line).unwrap_or_else(|e| panic!("log line {}: {e}", i + 1));
        state
            .update(m)
            .unwrap_or_else(|e| panic!("log line {}: {e}", i + 1));
    }
    state
}

/// Each robot the RoboViz way, with its torso's world position.
pub fn torsos(state: &SceneState) -> Vec<(Team, i64, [f64; 3])> {
    state
        .torsos()
        .into_iter()
        .map(|(r, p)| (r.team, r.unum, p))
        .collect()
}

/// `spark-server replay`, killed when dropped.
pub struct Replay {
    child: Child,
    /// The monitor port.
    pub addr: SocketAddr,
    /// The startup line.
    pub startup_line: String,
}

impl Replay {
    /// Starts `spark-server --bind 127.0.0.1 --monitor-port 0 replay FILE ARGS...`.
    pub fn start(file: &Path, args: &[&str]) -> Replay {
        let mut child = Command::new(server_binary())
            .args(["--bind", "127.0.0.1", "--monitor-port", "0", "replay"])
            .arg(file)
            .args(args)
            .env("RUST_LOG", "info")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("start spark-server replay");
        let stdout = child.stdout.take().expect("piped stdout");
        let mut lines = BufReader::new(stdout).lines();
        let startup_line = lines
            .next()
            .expect("a startup line")
            .expect("readable stdout");
        thread::spawn(move || for _ in lines {});
        let key = "monitors ";
        let rest = &startup_line[startup_line.find(key).expect("monitor address") + key.len()..];
        let addr = rest
            .split(',')
            .next()
            .unwrap_or("")
            .parse()
            .expect("socket address");
        Replay {
            child,
            addr,
            startup_line,
        }
    }

    /// A monitor connection.
    pub fn monitor(&self) -> Client {
        Client::connect(self.addr)
    }

    /// Waits for the process to end by itself.
    pub fn wait_exit(&mut self, timeout: Duration) -> bool {
        let end = std::time::Instant::now() + timeout;
        while std::time::Instant::now() < end {
            if let Ok(Some(_)) = self.child.try_wait() {
                return true;
            }
            thread::sleep(Duration::from_millis(20));
        }
        false
    }
}

impl Drop for Replay {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
