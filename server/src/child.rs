//! A real `spark-server` started from this same executable as a child on free loopback ports,
//! for the subcommands that measure one over TCP (`bench`, `fidelity`), and the framing they
//! speak to it.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use spark_protocol::startup::StartupLine;

/// Why the child server could not be started.
#[derive(Debug, thiserror::Error)]
pub enum ChildError {
    /// The process could not be started or its output read.
    #[error("cannot start the server: {0}")]
    Io(#[from] std::io::Error),
    /// Its first line on stdout was not the startup line (it failed to start, e.g. a bad
    /// flag; its log says why).
    #[error("the server did not start (first line {0:?}; its log is above)")]
    NoStartupLine(String),
}

/// The child; dropping it asks it to stop with `(killsim)` on the monitor port (so a wrapping
/// profiler writes its report) and kills it if it has not ended within a minute.
#[derive(Debug)]
pub struct ChildServer {
    child: Child,
    /// Its startup line: where agents and monitors connect, and its mode.
    pub startup: StartupLine,
}

impl ChildServer {
    /// Starts this executable with `args`, under the command line `wrap` when it is not
    /// empty (e.g. `valgrind --tool=callgrind`), its log on the inherited stderr; waits for
    /// its startup line. The caller's `args` say where it listens
    /// ([`spark_protocol::startup::LOOPBACK_FREE_PORTS`] for a private one) and how much it
    /// logs (`--log-level`).
    pub fn start(args: &[String], wrap: &[String]) -> Result<ChildServer, ChildError> {
        let exe = std::env::current_exe()?;
        let mut command = match wrap.split_first() {
            Some((tool, rest)) => {
                let mut c = Command::new(tool);
                c.args(rest).arg(exe);
                c
            }
            None => Command::new(exe),
        };
        let mut child = command
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()?;
        let Some(stdout) = child.stdout.take() else {
            let _ = child.kill();
            let _ = child.wait();
            return Err(ChildError::NoStartupLine(String::new()));
        };
        let mut line = String::new();
        let read = BufReader::new(stdout).read_line(&mut line);
        match (read, StartupLine::parse(&line)) {
            (Ok(_), Some(startup)) => Ok(ChildServer { child, startup }),
            (result, _) => {
                let _ = child.kill();
                let _ = child.wait();
                result?;
                Err(ChildError::NoStartupLine(line))
            }
        }
    }

    /// Its process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Connects to its agent port (no Nagle: perceptions and replies are latency-bound).
    pub fn agent(&self) -> std::io::Result<TcpStream> {
        connect(self.startup.agents)
    }

    /// Connects to its monitor port.
    pub fn monitor(&self) -> std::io::Result<TcpStream> {
        connect(self.startup.monitors)
    }
}

fn connect(addr: SocketAddr) -> std::io::Result<TcpStream> {
    let stream = TcpStream::connect(addr)?;
    stream.set_nodelay(true)?;
    Ok(stream)
}

impl Drop for ChildServer {
    fn drop(&mut self) {
        if let Ok(mut s) = TcpStream::connect(self.startup.monitors)
            && s.write_all(&frame("(killsim)")).is_ok()
        {
            let end = Instant::now() + Duration::from_secs(60);
            while Instant::now() < end {
                if let Ok(Some(_)) = self.child.try_wait() {
                    return;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// One message framed for the wire: its 4-byte big-endian length, then the payload.
pub fn frame(payload: &str) -> Vec<u8> {
    let mut f = Vec::with_capacity(4 + payload.len());
    // Messages here are far below 4 GiB.
    f.extend_from_slice(&(payload.len() as u32).to_be_bytes());
    f.extend_from_slice(payload.as_bytes());
    f
}

/// Reads one framed message's payload into `buf` (reused).
pub fn recv(stream: &mut impl Read, buf: &mut Vec<u8>) -> std::io::Result<()> {
    let mut len = [0u8; 4];
    stream.read_exact(&mut len)?;
    buf.resize(u32::from_be_bytes(len) as usize, 0);
    stream.read_exact(buf)
}
