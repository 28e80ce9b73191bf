//! `spark-server` processes the agent starts for itself: one `--train` server per worker on
//! free loopback ports, killed when dropped (at exit, on Ctrl-C and when a panic unwinds).

use std::io::BufRead as _;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use spark_protocol::startup::StartupLine;
use tracing::{debug, warn};

/// The servers this process started and has not stopped yet, so a panic anywhere can stop
/// them ([`stop_all`]) even when the thread owning them never unwinds.
static LIVE: std::sync::Mutex<std::collections::BTreeSet<u32>> =
    std::sync::Mutex::new(std::collections::BTreeSet::new());

/// Kills every server this process started (for a panic hook; dropping a
/// [`ServerProcess`] is the normal way).
pub fn stop_all() {
    let pids: Vec<u32> = LIVE
        .lock()
        .map(|l| l.iter().copied().collect())
        .unwrap_or_default();
    for pid in pids {
        let _ = Command::new("kill")
            .args(["-9", &pid.to_string()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
    }
}

/// How long a server may take to print its startup line.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(20);

/// Why a server could not be started.
#[derive(Debug, thiserror::Error)]
pub enum ServerError {
    /// No server binary found.
    #[error(
        "no spark-server binary: build it (cargo build --release -p spark-server), put it next to spark-agent or on PATH, or set SPARK_SERVER_BIN"
    )]
    NotFound,
    /// The process could not be started.
    #[error("cannot start {binary}: {source}")]
    Spawn {
        /// The binary.
        binary: String,
        /// Why.
        source: std::io::Error,
    },
    /// The process did not print its startup line.
    #[error("{binary} did not start: {reason}")]
    Startup {
        /// The binary.
        binary: String,
        /// What happened.
        reason: String,
    },
}

/// What to start.
#[derive(Debug, Clone)]
pub struct ServerSpec {
    /// The `spark-server` binary.
    pub binary: PathBuf,
    /// Flags after `--train --ground-truth` and the loopback ports.
    pub flags: Vec<String>,
    /// Where its log (stderr) goes; discarded when `None`.
    pub log: Option<PathBuf>,
}

impl ServerSpec {
    /// A spec for the server binary found by [`find_server_binary`].
    pub fn discover(flags: Vec<String>) -> Result<ServerSpec, ServerError> {
        Ok(ServerSpec {
            binary: find_server_binary().ok_or(ServerError::NotFound)?,
            flags,
            log: None,
        })
    }
}

/// Finds `spark-server`: `$SPARK_SERVER_BIN`, next to the running executable (or one folder
/// up, for test executables in `target/<profile>/deps`), then `PATH`.
pub fn find_server_binary() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("SPARK_SERVER_BIN") {
        return Some(PathBuf::from(p));
    }
    let name = format!("spark-server{}", std::env::consts::EXE_SUFFIX);
    if let Ok(exe) = std::env::current_exe() {
        for dir in exe.ancestors().skip(1).take(2) {
            let candidate = dir.join(&name);
            if candidate.is_file() {
                return Some(candidate);
            }
        }
    }
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join(&name))
            .find(|p| p.is_file())
    })
}

/// A running server, killed when dropped.
#[derive(Debug)]
pub struct ServerProcess {
    child: Child,
    /// Its agent port.
    pub agent: SocketAddr,
    /// Its monitor port.
    pub monitor: SocketAddr,
}

impl ServerProcess {
    /// Starts a server in training mode (`--train --ground-truth`) on free loopback ports
    /// and waits for its startup line.
    pub fn spawn(spec: &ServerSpec) -> Result<ServerProcess, ServerError> {
        let binary = spec.binary.display().to_string();
        let stderr = match &spec.log {
            Some(path) => open_log(path).map_or_else(|_| Stdio::null(), Stdio::from),
            None => Stdio::null(),
        };
        let mut child = Command::new(&spec.binary)
            .args([
                "--train",
                "--ground-truth",
                "--bind",
                "127.0.0.1",
                "--agent-port",
                "0",
                "--monitor-port",
                "0",
            ])
            .args(&spec.flags)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(stderr)
            .spawn()
            .map_err(|source| ServerError::Spawn {
                binary: binary.clone(),
                source,
            })?;
        let stdout = child.stdout.take().ok_or_else(|| ServerError::Startup {
            binary: binary.clone(),
            reason: "no stdout".into(),
        })?;
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let mut reader = std::io::BufReader::new(stdout);
            let _ = tx.send(reader.read_line(&mut line).map(|_| line));
            // Keep reading so the server never blocks on a full pipe.
            let mut sink = String::new();
            while reader.read_line(&mut sink).is_ok_and(|n| n > 0) {
                sink.clear();
            }
        });
        let fail = |child: &mut Child, reason: String| {
            let _ = child.kill();
            let _ = child.wait();
            ServerError::Startup {
                binary: binary.clone(),
                reason,
            }
        };
        let line = match rx.recv_timeout(STARTUP_TIMEOUT) {
            Ok(Ok(line)) => line,
            Ok(Err(e)) => return Err(fail(&mut child, e.to_string())),
            Err(_) => return Err(fail(&mut child, "no startup line in time".into())),
        };
        let Some(StartupLine {
            agents: agent,
            monitors: monitor,
            ..
        }) = StartupLine::parse(&line)
        else {
            return Err(fail(
                &mut child,
                format!("unexpected startup line {line:?}"),
            ));
        };
        debug!("started {binary}: agents {agent}, monitors {monitor}");
        if let Ok(mut live) = LIVE.lock() {
            live.insert(child.id());
        }
        Ok(ServerProcess {
            child,
            agent,
            monitor,
        })
    }

    /// Whether the process still runs.
    pub fn alive(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }

    /// The process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }
}

impl Drop for ServerProcess {
    fn drop(&mut self) {
        if let Err(e) = self.child.kill()
            && self.alive()
        {
            warn!("cannot stop server {}: {e}", self.child.id());
        }
        let _ = self.child.wait();
        if let Ok(mut live) = LIVE.lock() {
            live.remove(&self.child.id());
        }
    }
}

fn open_log(path: &Path) -> std::io::Result<std::fs::File> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
}
