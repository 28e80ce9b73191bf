//! The soccer game: play mode, game time, halves, scores and the automated referee (§5.4-§5.6).
//!
//! [`Game`] is pure game state plus the rules; it acts on the [`World`] only through its public
//! calls (ball placement, robot moves). The simulation calls [`Game::update`] once per cycle
//! after the physics step, with the registered players, and reads the state for `GS`, the
//! monitors and the beam rule.
//!
//! * [`rules`]: the §5.1 parameters.
//! * [`referee`]: the per-cycle referee (time and halves, kick-off, goals, ball out, set
//!   pieces, drop ball).
//! * [`place`]: where set pieces put the ball and how players are cleared from it.
//! * [`pass`]: pass mode.
//! * [`selfcol`]: the self-collision rule (joints frozen).
//! * [`charging`]: the charging foul.
//! * [`fouls`]: fallen robots, illegal defence, touching and charging, with the monitor's foul
//!   records.

pub mod charging;
pub mod fouls;
pub mod pass;
pub mod place;
pub mod referee;
pub mod rules;
pub mod selfcol;

use nalgebra::Vector3;
use spark_protocol::PlayMode;
use spark_protocol::agent::Side;
use spark_protocol::monitor::Foul;
use spark_protocol::trainer::Team;
use tracing::info;

pub use rules::Rules;

use crate::monitor::game::GameView;
use crate::world::{RobotId, World};

/// A registered player the referee looks after.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Player {
    /// Its robot.
    pub robot: RobotId,
    /// Its team.
    pub side: Side,
    /// Its uniform number (1 = goalie).
    pub unum: i64,
}

/// The other side.
pub fn other(side: Side) -> Side {
    match side {
        Side::Left => Side::Right,
        Side::Right => Side::Left,
    }
}

/// −1 for the left team, +1 for the right team: the sign of x on a team's own half.
pub fn own_sign(side: Side) -> f64 {
    match side {
        Side::Left => -1.0,
        Side::Right => 1.0,
    }
}

fn index(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

/// A ball touch by a player.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Touch {
    pub(crate) side: Side,
    pub(crate) unum: i64,
    pub(crate) time: f64,
}

/// The kick that restarted play, until someone other than its taker touches the ball.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Kick {
    pub(crate) side: Side,
    pub(crate) unum: i64,
    /// Game-mode clock when it was taken.
    pub(crate) at: f64,
    /// A goal straight from it does not count.
    pub(crate) indirect: bool,
    /// The taker has let go of the ball since (a new touch is then a double touch).
    pub(crate) released: bool,
}

/// A set piece waiting to be taken: where its ball goes and whether it was placed yet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SetPiece {
    pub(crate) ball: Vector3<f64>,
    pub(crate) placed: bool,
    /// Taken (touched by the kicking team); a goal kick then waits for the ball to leave
    /// the penalty area.
    pub(crate) taken: bool,
}

/// The game state.
#[derive(Debug, Clone)]
pub struct Game {
    pub(crate) rules: Rules,
    pub(crate) mode: PlayMode,
    /// Game time, s (stopped in BeforeKickOff and GameOver).
    pub(crate) time: f64,
    /// Simulated time since the last mode change, s (runs in every mode).
    pub(crate) since: f64,
    /// Simulated time since the first cycle with players, s.
    pub(crate) clock: f64,
    pub(crate) half: i64,
    pub(crate) score: [i64; 2],
    pub(crate) last_touch: Option<Touch>,
    /// Last ball position on the field (the kick-in spot).
    pub(crate) last_on_field: Vector3<f64>,
    pub(crate) kick: Option<Kick>,
    /// After a kick-off with more than two players, that team cannot score until an
    /// opponent touched the ball or one of its players did outside the centre circle.
    pub(crate) kick_off_restricted: Option<Side>,
    pub(crate) piece: Option<SetPiece>,
    /// Foul bookkeeping and the records for monitors.
    pub(crate) fouls: fouls::Fouls,
    /// Pass-mode bookkeeping.
    pub(crate) pass: pass::PassState,
    /// Joints frozen by the self-collision rule.
    pub(crate) frozen: selfcol::Frozen,
    /// Movement history for the charging rule.
    pub(crate) charge: charging::Charging,
    /// Players at the last update (for the kick-off rule's "more than two agents").
    pub(crate) players: usize,
    /// The trainer's selected player (`(select ...)`).
    pub(crate) selected: Option<(Side, i64)>,
}

impl Default for Game {
    fn default() -> Self {
        Game::new(Rules::default())
    }
}

impl Game {
    /// A game before kick-off, first half, 0:0.
    pub fn new(rules: Rules) -> Game {
        let r = rules.ball_radius;
        Game {
            rules,
            mode: PlayMode::BeforeKickOff,
            time: 0.0,
            since: 0.0,
            clock: 0.0,
            half: 1,
            score: [0, 0],
            last_touch: None,
            last_on_field: Vector3::new(0.0, 0.0, r),
            kick: None,
            kick_off_restricted: None,
            piece: None,
            fouls: fouls::Fouls::default(),
            pass: pass::PassState::default(),
            frozen: selfcol::Frozen::default(),
            charge: charging::Charging::default(),
            players: 0,
            selected: None,
        }
    }

    /// The rules in force.
    pub fn rules(&self) -> &Rules {
        &self.rules
    }

    /// The play mode.
    pub fn play_mode(&self) -> PlayMode {
        self.mode
    }

    /// Game time, s (GS `t`).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// 1 or 2.
    pub fn half(&self) -> i64 {
        self.half
    }

    /// (left, right) scores.
    pub fn scores(&self) -> (i64, i64) {
        (self.score[0], self.score[1])
    }

    /// Whether `beam` is allowed now (§3.4: BeforeKickOff and after a goal).
    pub fn beam_allowed(&self) -> bool {
        matches!(
            self.mode,
            PlayMode::BeforeKickOff | PlayMode::GoalLeft | PlayMode::GoalRight
        )
    }

    /// Whether the game is paused (no fouls): before kick-off, after a goal, game over.
    pub fn paused(&self) -> bool {
        matches!(
            self.mode,
            PlayMode::BeforeKickOff | PlayMode::GoalLeft | PlayMode::GoalRight | PlayMode::GameOver
        )
    }

    /// The monitor's view of the game (`team_left`/`team_right` are the registered names).
    pub fn view(&self, team_left: Option<String>, team_right: Option<String>) -> GameView {
        GameView {
            time: self.time,
            team_left,
            team_right,
            half: self.half,
            score_left: self.score[0],
            score_right: self.score[1],
            play_mode: self.mode,
            pass_wait: self.pass_score_wait(),
            fouls: self
                .recent_fouls()
                .iter()
                .map(|f| Foul {
                    index: f.index,
                    kind: f.kind,
                    team: match f.side {
                        Side::Left => Team::Left,
                        Side::Right => Team::Right,
                    },
                    unum: f.unum,
                })
                .collect(),
        }
    }

    /// Changes the play mode (logged), restarting the mode clock.
    pub(crate) fn set_mode(&mut self, mode: PlayMode) {
        if mode != self.mode {
            info!(
                "play mode {} -> {} at t = {:.2}",
                self.mode.name(),
                mode.name(),
                self.time
            );
        }
        self.mode = mode;
        self.since = 0.0;
    }

    /// Trainer `(kickOff Left|Right|None)` and the referee's own kick-offs: the ball to the
    /// centre and KickOff for `side` (None: the left team in the first half, the right team
    /// in the second, §5.5).
    pub fn kick_off(&mut self, world: &mut World, side: Option<Side>) {
        let side = side.unwrap_or(if self.half == 1 {
            Side::Left
        } else {
            Side::Right
        });
        let r = self.rules.ball_radius;
        world.place_ball([0.0, 0.0, r]);
        self.last_on_field = Vector3::new(0.0, 0.0, r);
        self.clear_kicks();
        self.set_mode(place::mode_for(PlayMode::KickOffLeft, side));
    }

    /// Trainer `(playMode MODE)`: sets the mode; kick-offs and set pieces are set up as the
    /// referee would (ball spot from the ball's current position).
    pub fn trainer_play_mode(&mut self, world: &mut World, mode: PlayMode) {
        match mode {
            PlayMode::KickOffLeft => self.kick_off(world, Some(Side::Left)),
            PlayMode::KickOffRight => self.kick_off(world, Some(Side::Right)),
            m if place::is_set_piece(m) => {
                let ball = world.ball_position().coords;
                let spot = place::spot(&self.rules, m, ball, self.last_on_field);
                self.start_piece(m, spot);
            }
            m => {
                self.clear_kicks();
                self.set_mode(m);
            }
        }
    }

    /// Trainer `(dropBall)`: a drop ball at the ball's current position.
    pub fn trainer_drop_ball(&mut self, world: &mut World, players: &[Player]) {
        let at = world.ball_position().coords;
        self.drop_ball(world, players, at);
    }

    /// Trainer `(time T)`.
    pub fn set_time(&mut self, t: f64) {
        if t.is_finite() && t >= 0.0 {
            self.time = t;
        }
    }

    /// Trainer `(score (left L) (right R))`.
    pub fn set_score(&mut self, left: Option<i64>, right: Option<i64>) {
        if let Some(l) = left {
            self.score[0] = l;
        }
        if let Some(r) = right {
            self.score[1] = r;
        }
    }

    /// Starts a set piece with its ball at `spot`.
    pub(crate) fn start_piece(&mut self, mode: PlayMode, spot: Vector3<f64>) {
        self.kick = None;
        self.piece = Some(SetPiece {
            ball: spot,
            placed: false,
            taken: false,
        });
        self.set_mode(mode);
    }

    /// A goal for `side`.
    pub(crate) fn score_goal(&mut self, side: Side) {
        self.score[index(side)] += 1;
        self.clear_kicks();
        self.set_mode(place::mode_for(PlayMode::GoalLeft, side));
    }

    /// Forgets the kick in progress, the set piece and the kick-off restriction.
    pub(crate) fn clear_kicks(&mut self) {
        self.kick = None;
        self.piece = None;
        self.kick_off_restricted = None;
    }
}

#[cfg(test)]
mod tests;
