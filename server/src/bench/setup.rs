//! How the bench's servers listen and log: the network flags and the log level given on the
//! command line (`spark-server bench --agent-port 3300`, `spark-server --bind ::1 bench`),
//! over the bench's own defaults (loopback, free ports, warnings only).

use std::net::{IpAddr, Ipv4Addr};

use crate::config::{Config, Flags, LogFlags};

/// The shared server flags of one bench run.
#[derive(Debug, Clone, Copy)]
pub struct Setup<'a> {
    /// The server flags (only the network ones are used: [`crate::config::subcommand_flags`]).
    pub flags: &'a Flags,
    /// The log level for the servers.
    pub log: &'a LogFlags,
}

impl Setup<'_> {
    /// Flags of the `--train` server child: the network flags given, the bench's defaults
    /// for the others.
    pub fn child_args(&self) -> Vec<String> {
        let f = self.flags;
        let mut args = vec!["--train".to_string()];
        let mut put = |name: &str, value: String| {
            args.push(format!("--{name}"));
            args.push(value);
        };
        put("bind", self.bind().to_string());
        put("agent-port", f.agent_port.unwrap_or(0).to_string());
        put("monitor-port", f.monitor_port.unwrap_or(0).to_string());
        if let Some(a) = f.monitor_bind {
            put("monitor-bind", a.to_string());
        }
        if let Some(n) = f.max_frame_len {
            put("max-frame-len", n.to_string());
        }
        if let Some(n) = f.send_queue {
            put("send-queue", n.to_string());
        }
        if let Some(n) = f.net_threads {
            put("net-threads", n.to_string());
        }
        put("log-level", self.log_level());
        args
    }

    /// The in-process server's configuration (`--real-time`): real time without sync, the
    /// network flags given over the bench's defaults.
    pub fn config(&self) -> Config {
        let f = self.flags;
        let d = Config::default();
        Config {
            bind: self.bind(),
            agent_port: f.agent_port.unwrap_or(0),
            monitor_port: f.monitor_port.unwrap_or(0),
            monitor_bind: f.monitor_bind,
            max_frame_len: f.max_frame_len.unwrap_or(d.max_frame_len),
            send_queue: f.send_queue.unwrap_or(d.send_queue).max(1),
            net_threads: f.net_threads.unwrap_or(d.net_threads).clamp(1, 64),
            sync: false,
            real_time: true,
            ..d
        }
    }

    fn bind(&self) -> IpAddr {
        self.flags.bind.unwrap_or(IpAddr::V4(Ipv4Addr::LOCALHOST))
    }

    /// The child's log level: `--log-level`, else warnings only (its lines would interleave
    /// with the results).
    fn log_level(&self) -> String {
        self.log.log_level.clone().unwrap_or_else(|| "warn".into())
    }
}
