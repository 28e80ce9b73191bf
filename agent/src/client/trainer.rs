//! A trainer connection on the monitor port: the training controls (ground truth, robot pose
//! and joint pose for reference state initialisation).
//!
//! The monitor stream the server sends on this connection is not needed; it is thrown away
//! before every command so the server never sees a stalled reader.

use std::net::SocketAddr;
use std::time::Duration;

use spark_protocol::trainer::{
    AgentCommand, AgentMove, JointAngles, Target, Team, TrainerCommand, write_commands,
};

use super::{ClientError, Wire};

/// A trainer connection.
#[derive(Debug)]
pub struct TrainerLink {
    wire: Wire,
    out: String,
}

impl TrainerLink {
    /// Connects to the monitor port.
    pub fn connect(addr: SocketAddr, timeout: Duration) -> Result<TrainerLink, ClientError> {
        Ok(TrainerLink {
            wire: Wire::connect(addr, timeout)?,
            out: String::with_capacity(1024),
        })
    }

    /// Sends commands in one message (they run at the start of the next cycle, in order).
    pub fn send(&mut self, commands: &[TrainerCommand]) -> Result<(), ClientError> {
        self.wire.discard_pending()?;
        self.out.clear();
        write_commands(&mut self.out, commands);
        self.wire.send(self.out.as_bytes())
    }

    /// Sends a message as it is (replaying a recording).
    pub fn send_raw(&mut self, message: &[u8]) -> Result<(), ClientError> {
        self.wire.discard_pending()?;
        self.wire.send(message)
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
