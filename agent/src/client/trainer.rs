//! A trainer connection on the monitor port: the training controls (ground truth, robot pose
//! and joint pose for reference state initialisation).
//!
//! The monitor stream the server sends on this connection is not needed; it is thrown away
//! before every command so the server never sees a stalled reader.
//!
//! **Order against the agent's `(syn)`.** The trainer's commands travel on another socket
//! than the agent's, so on their own they may land in the cycle the agent's `(syn)` ends or
//! in the next one. Every message therefore ends with Spark-RS's `(ack ID)` and
//! [`TrainerLink::send`] returns only once the server answered it, that is once the commands
//! were taken into the cycle the agent's next `(syn)` ends (protocol/README.md,
//! "Acknowledgements"). The first message finds out whether the server answers at all:
//! SimSpark ignores `(ack ...)`, and after [`ACK_PROBE`] without an answer the link sends
//! plain messages, whose cycle is then left to the race, as on SimSpark.

use std::net::SocketAddr;
use std::time::Duration;

use spark_protocol::monitor::MonitorMessage;
use spark_protocol::trainer::{
    AgentCommand, AgentMove, JointAngles, Target, Team, TrainerCommand, write_commands,
};
use tracing::warn;

use super::{ClientError, Wire};

/// How long the first message waits for the server's acknowledgement before the link
/// concludes the server sends none (SimSpark). Spark-RS answers within a cycle's collection,
/// milliseconds even on a loaded machine.
pub const ACK_PROBE: Duration = Duration::from_secs(2);

/// A trainer connection.
#[derive(Debug)]
pub struct TrainerLink {
    wire: Wire,
    out: String,
    /// Whether the server answers `(ack ID)`: unknown until the first message.
    acks: Option<bool>,
    /// The last acknowledgement id sent.
    id: u64,
}

impl TrainerLink {
    /// Connects to the monitor port.
    pub fn connect(addr: SocketAddr, timeout: Duration) -> Result<TrainerLink, ClientError> {
        Ok(TrainerLink {
            wire: Wire::connect(addr, timeout)?,
            out: String::with_capacity(1024),
            acks: None,
            id: 0,
        })
    }

    /// Sends commands in one message and, where the server acknowledges, returns once they
    /// were taken in: they run in the cycle the agent's next `(syn)` ends, in order.
    pub fn send(&mut self, commands: &[TrainerCommand]) -> Result<(), ClientError> {
        self.out.clear();
        write_commands(&mut self.out, commands);
        self.send_ordered()
    }

    /// Sends a message as it is (replaying a recording), in order as [`TrainerLink::send`].
    pub fn send_raw(&mut self, message: &str) -> Result<(), ClientError> {
        self.out.clear();
        self.out.push_str(message);
        self.send_ordered()
    }

    /// Sends `self.out` with an acknowledgement request and waits for the answer.
    fn send_ordered(&mut self) -> Result<(), ClientError> {
        self.wire.discard_pending()?;
        if self.acks == Some(false) {
            return self.wire.send(self.out.as_bytes());
        }
        self.id += 1;
        let id = self.id.to_string();
        self.out.push_str("(ack ");
        self.out.push_str(&id);
        self.out.push(')');
        self.wire.send(self.out.as_bytes())?;
        if self.acks.is_none() {
            let answered = self.wait_ack(&id, Some(ACK_PROBE))?;
            self.acks = Some(answered);
            if !answered {
                warn!(
                    "the server at {} does not acknowledge trainer commands (not Spark-RS): they may land a cycle late",
                    self.wire.peer()
                );
            }
            return Ok(());
        }
        if self.wait_ack(&id, None)? {
            Ok(())
        } else {
            Err(ClientError::Timeout)
        }
    }

    /// Reads the monitor stream until the acknowledgement `id` (true) or, with a `limit`,
    /// until it passed without one (false); without a limit the read deadline applies.
    fn wait_ack(&mut self, id: &str, limit: Option<Duration>) -> Result<bool, ClientError> {
        let until = limit.map(|l| std::time::Instant::now() + l);
        loop {
            let message = match until {
                Some(until) => {
                    let left = until.saturating_duration_since(std::time::Instant::now());
                    match self.wire.recv_within(left)? {
                        Some(m) => m,
                        None => return Ok(false),
                    }
                }
                None => self.wire.recv()?,
            };
            // Full and partial states are large and never acknowledgements: only a message
            // that opens with the ack predicate is parsed.
            if message.starts_with(b"((ack ")
                && MonitorMessage::parse_bytes(&message)
                    .ok()
                    .is_some_and(|m| m.ack_id() == Some(id))
            {
                return Ok(true);
            }
        }
    }

    /// The commands that put robot `(team, unum)` at `pos` (torso centre) facing `yaw_deg`
    /// (world frame, 0 facing +y) with the joint angles given in degrees and the torso
    /// orientation `torso` (`[w, x, y, z]`, world frame), zero velocities, re-seated on the
    /// ground.
    pub fn pose_commands(
        team: Team,
        unum: i64,
        pos: [f64; 3],
        yaw_deg: f64,
        angles_deg: &[(String, f64)],
        torso: Option<[f64; 4]>,
    ) -> Vec<TrainerCommand> {
        let target = Target::player(team, unum);
        vec![
            Self::move_command(team, unum, pos, yaw_deg),
            TrainerCommand::SetJoints(JointAngles {
                target,
                angles: angles_deg
                    .iter()
                    .map(|(n, a)| (n.as_str().into(), *a))
                    .collect(),
                standing: true,
                torso,
            }),
        ]
    }

    /// SimSpark's own rigid move: robot `(team, unum)` upright with its torso centre at `pos`,
    /// facing `yaw_deg` (world frame, 0 facing +y), zero velocities; the joints stay as they are.
    pub fn move_command(team: Team, unum: i64, pos: [f64; 3], yaw_deg: f64) -> TrainerCommand {
        TrainerCommand::Agent(AgentCommand {
            target: Target::player(team, unum),
            move_to: Some(AgentMove { pos, rot: yaw_deg }),
            ..AgentCommand::default()
        })
    }

    /// Turns ground truth on for one robot.
    pub fn ground_truth(team: Team, unum: i64) -> TrainerCommand {
        TrainerCommand::GroundTruth {
            target: Target::player(team, unum),
            enable: true,
        }
    }
}
