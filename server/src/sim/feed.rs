//! The simulation's side of the monitor stream: what it knows of the game and the robots,
//! handed to [`crate::monitor::Feed`] every second cycle and to a monitor when it connects.

use spark_protocol::agent::Side;

use super::Sim;
use crate::monitor::RobotEntry;
use crate::monitor::game::GameView;
use crate::net::ClientId;
use crate::record::Recorder;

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

    /// Writes the game log with `recorder` (`--record`).
    pub fn with_recorder(mut self, recorder: Recorder) -> Self {
        self.feed.set_recorder(recorder);
        self
    }

    /// After a cycle: the monitors' update every [`MONITOR_INTERVAL`] cycles and the game
    /// log's line every record step, from one scene.
    pub(super) fn feed_cycle(&mut self) {
        let cycle = self.stats.cycles;
        let monitors = cycle % MONITOR_INTERVAL == 0 && !self.monitors.is_empty();
        let record = self.feed.record_due(cycle).then_some(cycle);
        if monitors || record.is_some() {
            self.send_scene(None, monitors, record);
        }
    }

    /// Sends the monitors their update (all of them, or only `only`, a monitor that just
    /// connected). A new monitor gets its full state at once only while the loop idles (no
    /// robots, no real time: no update may come for a while); otherwise the next regular
    /// update, at most two cycles away, brings it, so monitors connecting in a flood cost
    /// one full state per update, not one each.
    pub(super) fn update_monitors(&mut self, only: Option<ClientId>) {
        let cycling = self.cfg.real_time || self.has_robots();
        if self.monitors.is_empty() || only.is_some() && cycling {
            return;
        }
        self.send_scene(only, true, None);
    }

    fn send_scene(&mut self, only: Option<ClientId>, to_monitors: bool, record: Option<u64>) {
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
                .filter(|(id, _)| to_monitors && only.is_none_or(|o| o == **id)),
            record,
        );
    }
}
