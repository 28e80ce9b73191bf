//! The simulation's side of the monitor stream: what it knows of the game and the robots,
//! handed to [`crate::monitor::Feed`] every second cycle and to a monitor when it connects.

use spark_protocol::agent::Side;

use super::Sim;
use crate::monitor::RobotEntry;
use crate::monitor::game::GameView;
use crate::net::ClientId;

/// Cycles between monitor updates (§6.1: every second cycle, 25 Hz of simulated time).
pub const MONITOR_INTERVAL: u64 = 2;

impl Sim {
    /// The game as monitors see it (the referee's state, see `crate::game`).
    fn game_view(&self) -> GameView {
        self.game.view(
            self.teams.name(Side::Left).map(|n| n.to_string()),
            self.teams.name(Side::Right).map(|n| n.to_string()),
        )
    }

    fn robot_entries(&self) -> Vec<RobotEntry> {
        self.agents
            .values()
            .filter(|a| !a.closed)
            .filter_map(|a| {
                Some(RobotEntry {
                    robot: a.robot?,
                    template: a.visual.clone()?,
                    registration: a.registration,
                })
            })
            .collect()
    }

    /// Sends the monitors their update (all of them, or only `only`, a monitor that just
    /// connected and gets its full state at once).
    pub(super) fn update_monitors(&mut self, only: Option<ClientId>) {
        if self.monitors.is_empty() {
            return;
        }
        let robots = self.robot_entries();
        let game = self.game_view();
        let Sim {
            feed,
            world,
            monitors,
            ..
        } = self;
        feed.update(
            world,
            &robots,
            &game,
            monitors
                .iter_mut()
                .filter(|(id, _)| only.is_none_or(|o| o == **id)),
        );
    }
}
