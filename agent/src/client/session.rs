//! An agent connection in sync mode: `(scene ...)`, `(init ...)`, then one message of
//! commands ending in `(syn)` and one perception per cycle.

use std::net::SocketAddr;
use std::time::Duration;

use bytes::Bytes;
use spark_protocol::agent::{Command, Perception};

use super::{ClientError, Wire};

/// What an agent announces when it connects.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Handshake {
    /// Robot type 0-4 (`nao_hetero.rsg N`).
    pub robot_type: u8,
    /// Team name.
    pub team: String,
    /// Uniform number 1-11.
    pub unum: u8,
}

impl Handshake {
    /// The `(scene ...)` message.
    pub fn scene_message(&self) -> String {
        format!("(scene rsg/agent/nao/nao_hetero.rsg {})", self.robot_type)
    }

    /// The `(init ...)` message, with the first `(syn)`.
    pub fn init_message(&self) -> String {
        format!("(init (unum {})(teamname {}))(syn)", self.unum, self.team)
    }
}

/// A connected agent that has built and named its robot.
#[derive(Debug)]
pub struct AgentSession {
    wire: Wire,
    out: String,
}

impl AgentSession {
    /// Connects, builds the robot and inits it; returns the session and the first
    /// perception after `init` (the robot standing where the server placed it).
    pub fn connect(
        addr: SocketAddr,
        handshake: &Handshake,
        timeout: Duration,
    ) -> Result<(AgentSession, Perception, Bytes), ClientError> {
        let mut wire = Wire::connect(addr, timeout)?;
        wire.send(handshake.scene_message().as_bytes())?;
        let _built = wire.recv()?;
        wire.send(handshake.init_message().as_bytes())?;
        let raw = wire.recv()?;
        let first = parse(&raw)?;
        Ok((
            AgentSession {
                wire,
                out: String::with_capacity(512),
            },
            first,
            raw,
        ))
    }

    /// The server's agent address.
    pub fn peer(&self) -> SocketAddr {
        self.wire.peer()
    }

    /// Sends this cycle's commands with `(syn)` and returns the perception of the cycle
    /// they ran in, with its raw bytes (for recording).
    pub fn step(&mut self, commands: &[Command]) -> Result<(Perception, Bytes), ClientError> {
        self.out.clear();
        Command::write_message(commands, &mut self.out);
        self.out.push_str("(syn)");
        self.wire.send(self.out.as_bytes())?;
        let raw = self.wire.recv()?;
        Ok((parse(&raw)?, raw))
    }

    /// Sends a message as it is (for replaying recorded messages), returns the perception.
    pub fn step_raw(&mut self, message: &[u8]) -> Result<(Perception, Bytes), ClientError> {
        self.wire.send(message)?;
        let raw = self.wire.recv()?;
        Ok((parse(&raw)?, raw))
    }

    /// The message [`AgentSession::step`] sent last.
    pub fn last_message(&self) -> &str {
        &self.out
    }
}

/// Parses a perception, naming what was wrong.
pub fn parse(raw: &[u8]) -> Result<Perception, ClientError> {
    Perception::parse(raw).map_err(ClientError::Malformed)
}
