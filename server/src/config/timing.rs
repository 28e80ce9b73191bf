//! Which cycle an agent's actions and its accelerometer belong to: exact, or SimSpark's.

use crate::world::WorldConfig;

/// The timing the server keeps towards agents (`--timing exact|simspark`, the file's
/// `timing` key).
///
/// Unchanged agents were tuned on SimSpark's timing, so it is the default wherever they meet
/// the server as they would meet SimSpark (no sync mode: the competition setting); sync mode
/// and `--train` default to exact timing, the clean setting for learning
/// ([`Timing::default_for`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Timing {
    /// The perception after an action shows its effect; ACC describes the last step, like
    /// GYR and the joints.
    Exact,
    /// SimSpark's: the one-cycle action lag (facts §1.5: the perception sent is the one made
    /// at the end of the previous cycle, so an action shows two perceptions later) and the
    /// accelerometer sampled before the step (§10 item 15).
    #[value(name = "simspark")]
    #[serde(rename = "simspark")]
    SimSpark,
}

impl Timing {
    /// The default when neither a flag nor the file chose: SimSpark's without sync mode,
    /// exact with it.
    pub fn default_for(sync: bool) -> Timing {
        if sync {
            Timing::Exact
        } else {
            Timing::SimSpark
        }
    }

    /// The simulation loop holds each perception for a cycle (SimSpark's action lag).
    pub fn lags_actions(self) -> bool {
        self == Timing::SimSpark
    }

    /// Its word in the startup line ([`spark_protocol::startup::TIMING_EXACT`] or
    /// [`spark_protocol::startup::TIMING_SIMSPARK`]).
    pub fn mode_word(self) -> &'static str {
        match self {
            Timing::Exact => spark_protocol::startup::TIMING_EXACT,
            Timing::SimSpark => spark_protocol::startup::TIMING_SIMSPARK,
        }
    }

    /// Sets what this timing means for the physics world. Everything the world does
    /// differently under SimSpark's timing is decided here, so that SimSpark's spawn (robots
    /// built in the air, §10 items 10-11) joins the accelerometer sampling in one place once
    /// the world has it.
    pub fn apply_to(self, world: &mut WorldConfig) {
        world.acc_lag = self == Timing::SimSpark;
    }
}
