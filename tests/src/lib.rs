//! Harness for the end-to-end tests: start the real `spark-server` binary on free ports and
//! talk to it over real sockets, as an agent (port 3100) or a monitor (port 3200).
//!
//! The binary is found next to the test executable (`target/<profile>/spark-server`), or
//! named by `SPARK_SERVER_BIN`; if it is missing, `cargo build -p spark-server` runs once.
//! Each server's log (stderr) goes to a file in the temp folder, so tests can look for the
//! lines the server writes about bad clients; `SPARK_E2E_LOG=1` prints its path.

use std::io::{self, BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use spark_protocol::agent::Perception;
use spark_protocol::monitor::MonitorMessage;
use spark_protocol::startup::StartupLine;

/// How long a test waits for one message before it fails.
pub const RECV_TIMEOUT: Duration = Duration::from_secs(20);

/// Path of the server binary (building it once if needed).
pub fn server_binary() -> PathBuf {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        if let Some(p) = std::env::var_os("SPARK_SERVER_BIN") {
            return PathBuf::from(p);
        }
        let exe = std::env::current_exe().expect("test executable path");
        // target/<profile>/deps/<test> → target/<profile>/spark-server
        let profile_dir = exe
            .parent()
            .and_then(Path::parent)
            .expect("test executable inside target/<profile>/deps");
        let bin = profile_dir.join(format!("spark-server{}", std::env::consts::EXE_SUFFIX));
        if !bin.exists() || stale(&bin) {
            let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
            let mut cmd = Command::new(cargo);
            cmd.args(["build", "-p", "spark-server", "--bin", "spark-server"]);
            if profile_dir.file_name().is_some_and(|n| n == "release") {
                cmd.arg("--release");
            }
            let status = cmd.status().expect("run cargo build");
            assert!(status.success(), "cargo build -p spark-server failed");
        }
        assert!(bin.exists(), "no server binary at {}", bin.display());
        bin
    })
    .clone()
}

/// Whether a source file of the server or its libraries is newer than the binary (a plain
/// `cargo test -p spark-e2e` does not rebuild another package's binary).
fn stale(bin: &Path) -> bool {
    fn newest(dir: &Path) -> Option<std::time::SystemTime> {
        let mut best = None;
        for entry in std::fs::read_dir(dir).ok()?.flatten() {
            let path = entry.path();
            let t = if path.is_dir() {
                newest(&path)
            } else {
                entry.metadata().ok()?.modified().ok()
            };
            best = best.max(t);
        }
        best
    }
    let Ok(built) = std::fs::metadata(bin).and_then(|m| m.modified()) else {
        return true;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    ["server/src", "protocol/src", "rsg/src", "rsg/scenes"]
        .iter()
        .filter_map(|d| newest(&root.join(d)))
        .any(|t| t > built)
}

/// A recording from the real SimSpark in `../shared/reference/trajectories/` (read in place,
/// never copied into the project).
pub fn trajectory(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/reference/trajectories")
        .join(file)
}

/// A running server, killed when dropped.
pub struct Server {
    child: Child,
    /// Agent port address.
    pub agent_addr: SocketAddr,
    /// Monitor port address.
    pub monitor_addr: SocketAddr,
    /// The startup line.
    pub startup_line: String,
    /// The server's log file.
    pub log_path: PathBuf,
}

impl Server {
    /// Starts `spark-server` on free loopback ports with extra flags, waiting for the startup line.
    pub fn start(flags: &[&str]) -> Server {
        static N: AtomicUsize = AtomicUsize::new(0);
        let log_path = std::env::temp_dir().join(format!(
            "spark-e2e-{}-{}.log",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let log = std::fs::File::create(&log_path).expect("create log file");
        if std::env::var_os("SPARK_E2E_LOG").is_some() {
            eprintln!("server log: {}", log_path.display());
        }
        let mut child = Command::new(server_binary())
            .args(spark_protocol::startup::LOOPBACK_FREE_PORTS)
            .args(flags)
            .env("RUST_LOG", "info")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(log)
            .spawn()
            .expect("start spark-server");
        let stdout = child.stdout.take().expect("piped stdout");
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut lines = BufReader::new(stdout).lines();
            if let Some(Ok(line)) = lines.next() {
                let _ = tx.send(line);
            }
            // Keep draining so the server never blocks on a full pipe.
            for _ in lines {}
        });
        let startup_line = rx
            .recv_timeout(Duration::from_secs(60))
            .expect("server printed its startup line");
        let line = StartupLine::parse(&startup_line).expect("a startup line with two addresses");
        Server {
            agent_addr: line.agents,
            monitor_addr: line.monitors,
            startup_line,
            child,
            log_path,
        }
    }

    /// The log so far.
    pub fn log(&self) -> String {
        std::fs::read_to_string(&self.log_path).unwrap_or_default()
    }

    /// Whether the process is still running.
    pub fn is_running(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }

    /// Connects an agent.
    pub fn agent(&self) -> Client {
        Client::connect(self.agent_addr)
    }

    /// Connects a monitor.
    pub fn monitor(&self) -> Client {
        Client::connect(self.monitor_addr)
    }

    /// Waits for the process to end by itself (e.g. after `killsim`).
    pub fn wait_exit(&mut self, timeout: Duration) -> bool {
        let end = Instant::now() + timeout;
        while Instant::now() < end {
            if let Ok(Some(_)) = self.child.try_wait() {
                return true;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        false
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        if std::env::var_os("SPARK_E2E_LOG").is_none() {
            let _ = std::fs::remove_file(&self.log_path);
        }
    }
}

/// A client connection speaking SimSpark's framing.
pub struct Client {
    /// The socket.
    pub stream: TcpStream,
}

impl Client {
    /// Connects (blocking, with a read timeout of [`RECV_TIMEOUT`]).
    pub fn connect(addr: SocketAddr) -> Client {
        let stream = TcpStream::connect(addr).expect("connect");
        stream.set_nodelay(true).expect("nodelay");
        stream
            .set_read_timeout(Some(RECV_TIMEOUT))
            .expect("read timeout");
        Client { stream }
    }

    /// Sends one framed message.
    pub fn send(&mut self, payload: &str) {
        self.try_send(payload.as_bytes()).expect("send");
    }

    /// Sends one framed message, reporting errors.
    pub fn try_send(&mut self, payload: &[u8]) -> io::Result<()> {
        let mut frame = Vec::with_capacity(4 + payload.len());
        frame.extend_from_slice(&(payload.len() as u32).to_be_bytes());
        frame.extend_from_slice(payload);
        self.stream.write_all(&frame)
    }

    /// Sends raw bytes (no framing).
    pub fn send_raw(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.stream.write_all(bytes)
    }

    /// Receives one frame's payload.
    pub fn recv_raw(&mut self) -> io::Result<Vec<u8>> {
        let mut len = [0u8; 4];
        self.stream.read_exact(&mut len)?;
        let mut payload = vec![0u8; u32::from_be_bytes(len) as usize];
        self.stream.read_exact(&mut payload)?;
        Ok(payload)
    }

    /// Receives and parses one perception.
    pub fn recv(&mut self) -> Perception {
        let raw = self.recv_raw().expect("receive a perception");
        Perception::parse(&raw).unwrap_or_else(|e| {
            panic!(
                "perception does not parse ({e}): {}",
                String::from_utf8_lossy(&raw)
            )
        })
    }

    /// Whether the server closed the connection within `timeout`.
    pub fn closed_within(&mut self, timeout: Duration) -> bool {
        let _ = self.stream.set_read_timeout(Some(timeout));
        let end = Instant::now() + timeout;
        let mut buf = [0u8; 4096];
        while Instant::now() < end {
            match self.stream.read(&mut buf) {
                Ok(0) => return true,
                Ok(_) => {}
                Err(e)
                    if e.kind() == io::ErrorKind::WouldBlock
                        || e.kind() == io::ErrorKind::TimedOut =>
                {
                    return false;
                }
                Err(_) => return true,
            }
        }
        false
    }
}

/// Reads a monitor connection in a thread until it ends, handing `each` every raw message
/// and what it parses to. The read timeout is lifted: a monitor may wait long between cycles.
pub fn read_monitor<F>(mut m: Client, mut each: F) -> std::thread::JoinHandle<()>
where
    F: FnMut(&[u8], Result<MonitorMessage, spark_protocol::ParseError>) + Send + 'static,
{
    let _ = m.stream.set_read_timeout(None);
    std::thread::spawn(move || {
        while let Ok(raw) = m.recv_raw() {
            each(&raw, MonitorMessage::parse_bytes(&raw));
        }
    })
}

/// An agent that has built a robot: `(scene ...)`, the first perception, `(init ...)`.
/// Returns the client and the first perception.
pub fn handshake(server: &Server, scene: &str, unum: u32, team: &str) -> (Client, Perception) {
    let mut c = server.agent();
    c.send(&format!("(scene {scene})"));
    let first = c.recv();
    c.send(&format!("(init (unum {unum})(teamname {team}))(syn)"));
    (c, first)
}

/// Connects and inits agents `(team, unum)` one after another on a sync-mode server (each
/// built robot is stepped along until the next one is in), every one with a type-0 Nao.
pub fn agents(server: &Server, who: &[(&str, u32)]) -> Vec<Client> {
    let mut clients: Vec<Client> = Vec::new();
    for (team, unum) in who {
        let mut c = server.agent();
        c.send("(scene rsg/agent/nao/nao.rsg)");
        std::thread::sleep(Duration::from_millis(50));
        for o in &mut clients {
            o.send("(syn)");
        }
        for o in &mut clients {
            o.recv();
        }
        c.recv();
        c.send(&format!("(init (unum {unum})(teamname {team}))(syn)"));
        for o in &mut clients {
            o.send("(syn)");
        }
        for o in &mut clients {
            o.recv();
        }
        c.recv();
        clients.push(c);
    }
    clients
}

/// One sync cycle: every agent sends its commands (and `(syn)`), then every perception is
/// read.
pub fn step(clients: &mut [Client], commands: &[&str]) -> Vec<Perception> {
    for (i, c) in clients.iter_mut().enumerate() {
        c.send(&format!("{}(syn)", commands.get(i).copied().unwrap_or("")));
    }
    clients.iter_mut().map(|c| c.recv()).collect()
}

/// The value of hinge joint `name` in a perception, degrees.
pub fn joint(p: &Perception, name: &str) -> f64 {
    p.joint_angle(name)
        .unwrap_or_else(|| panic!("no HJ {name} in perception"))
}

/// Ground-truth torso position `(mypos X Y Z)` of a perception, if present.
pub fn mypos(p: &Perception) -> Option<[f64; 3]> {
    use spark_protocol::agent::Percept;
    use spark_protocol::sexp::Sexp;
    p.percepts.iter().find_map(|pc| match pc {
        Percept::Other(Sexp::List(items)) => match items.as_slice() {
            [Sexp::Atom(h), Sexp::Atom(x), Sexp::Atom(y), Sexp::Atom(z)] if h == "mypos" => {
                Some([x.parse().ok()?, y.parse().ok()?, z.parse().ok()?])
            }
            _ => None,
        },
        _ => None,
    })
}

/// Ground-truth torso orientation `(myquat W X Y Z)`, if present.
pub fn myquat(p: &Perception) -> Option<[f64; 4]> {
    use spark_protocol::agent::Percept;
    use spark_protocol::sexp::Sexp;
    p.percepts.iter().find_map(|pc| match pc {
        Percept::Other(Sexp::List(items)) => match items.as_slice() {
            [
                Sexp::Atom(h),
                Sexp::Atom(w),
                Sexp::Atom(x),
                Sexp::Atom(y),
                Sexp::Atom(z),
            ] if h == "myquat" => Some([
                w.parse().ok()?,
                x.parse().ok()?,
                y.parse().ok()?,
                z.parse().ok()?,
            ]),
            _ => None,
        },
        _ => None,
    })
}

/// Tilt of the torso's up axis from vertical, degrees, from a `myquat` quaternion.
pub fn tilt_deg(q: [f64; 4]) -> f64 {
    let [_w, x, y, _z] = q;
    // z component of the rotated up axis: 1 - 2(x² + y²).
    let up_z = 1.0 - 2.0 * (x * x + y * y);
    up_z.clamp(-1.0, 1.0).acos().to_degrees()
}
