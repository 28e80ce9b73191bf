//! The referee's parameters a run may change (SimSpark reads them from `naosoccersim.rb`,
//! §5.1): the `[rules]` table of the config file and the few flags teams use most.
//!
//! Field geometry (lengths, goal and penalty area sizes, ball and agent radius) is not among
//! them: the physical field is built from the same numbers, and a referee judging a field other
//! than the one simulated would be wrong.

use serde::Deserialize;

use super::ConfigError;
use crate::game::Rules;

/// Declares [`RuleSettings`] (every field optional) and how it overrides [`Rules`], from one
/// list of `field: type` pairs, so the table, its defaults and its application cannot drift
/// apart.
macro_rules! rule_settings {
    ($($(#[$doc:meta])* $field:ident: $ty:ty,)*) => {
        /// Rule parameters from the config file's `[rules]` table (kebab-case keys, as the
        /// rest of the file; unknown keys refused). Unset keys keep SimSpark's values.
        #[derive(Debug, Clone, Default, PartialEq, Deserialize)]
        #[serde(deny_unknown_fields, rename_all = "kebab-case")]
        pub struct RuleSettings {
            $($(#[$doc])* pub $field: Option<$ty>,)*
        }

        impl RuleSettings {
            /// Overrides `rules` with every key that is set.
            pub fn apply(&self, rules: &mut Rules) {
                $(if let Some(v) = self.$field {
                    rules.$field = v;
                })*
            }
        }
    };
}

rule_settings! {
    /// Pause after a goal, s (GoalPauseTime).
    goal_pause_time: f64,
    /// Pause before a set piece's ball is placed, s (KickInPauseTime).
    kick_in_pause_time: f64,
    /// Length of a half, s (HalfTime).
    half_time: f64,
    /// An untouched set piece becomes a drop ball after this long, s (DropBallTime).
    drop_ball_time: f64,
    /// Kick off automatically (AutomaticKickOff).
    automatic_kick_off: bool,
    /// Seconds before the automatic kick-off (WaitBeforeKickOff).
    wait_before_kick_off: f64,
    /// Play one half only (SingleHalfTime).
    single_half_time: bool,
    /// Touch group size before a touching foul (MaxTouchGroupSize).
    max_touch_group_size: usize,
    /// Players allowed in their own penalty area (MaxPlayersInsideOwnArea).
    max_players_inside_own_area: usize,
    /// Not standing this long is a foul, s (NotStandingMaxTime).
    not_standing_max_time: f64,
    /// The goalie's limit for not standing, s (GoalieNotStandingMaxTime).
    goalie_not_standing_max_time: f64,
    /// Lying on the ground this long is a foul, s (GroundMaxTime).
    ground_max_time: f64,
    /// The goalie's limit for lying on the ground, s (GoalieGroundMaxTime).
    goalie_ground_max_time: f64,
    /// Overlap of two boxes that counts as a self-collision, m (SelfCollisionsTolerance).
    self_collisions_tolerance: f64,
    /// Self-collisions freeze the colliding joints (FoulOnSelfCollisions).
    foul_on_self_collisions: bool,
    /// Judge charging (UseCharging).
    use_charging: bool,
    /// At most this many robots of one type per team (MaxRobotTypeCount).
    max_robot_type_count: usize,
    /// At least this many distinct types per full team (MinRobotTypesCount).
    min_robot_types_count: usize,
    /// At most this many robots of any two types together (MaxSumTwoRobotTypes).
    max_sum_two_robot_types: usize,
    /// Pass mode length, s (PassModeDuration).
    pass_mode_duration: f64,
}

/// Checks what the referee divides by or counts with: times finite and not negative, a half
/// longer than zero, type limits within a team of eleven.
pub fn validate(rules: &Rules) -> Result<(), ConfigError> {
    let times = [
        ("goal-pause-time", rules.goal_pause_time),
        ("kick-in-pause-time", rules.kick_in_pause_time),
        ("drop-ball-time", rules.drop_ball_time),
        ("wait-before-kick-off", rules.wait_before_kick_off),
        ("not-standing-max-time", rules.not_standing_max_time),
        (
            "goalie-not-standing-max-time",
            rules.goalie_not_standing_max_time,
        ),
        ("ground-max-time", rules.ground_max_time),
        ("goalie-ground-max-time", rules.goalie_ground_max_time),
        ("self-collisions-tolerance", rules.self_collisions_tolerance),
        ("pass-mode-duration", rules.pass_mode_duration),
    ];
    for (name, v) in times {
        if !(v.is_finite() && (0.0..1e9).contains(&v)) {
            return Err(ConfigError::Invalid {
                name,
                why: "must be a finite number, at least 0",
            });
        }
    }
    if !(rules.half_time.is_finite() && rules.half_time > 0.0 && rules.half_time < 1e9) {
        return Err(ConfigError::Invalid {
            name: "half-time",
            why: "must be a positive number of seconds",
        });
    }
    let types_ok = (1..=11).contains(&rules.max_robot_type_count)
        && rules.min_robot_types_count <= 5
        && (1..=22).contains(&rules.max_sum_two_robot_types);
    if !types_ok {
        return Err(ConfigError::Invalid {
            name: "robot type limits",
            why: "need max-robot-type-count 1-11, min-robot-types-count 0-5, \
                  max-sum-two-robot-types 1-22",
        });
    }
    if rules.max_touch_group_size == 0 {
        return Err(ConfigError::Invalid {
            name: "max-touch-group-size",
            why: "must be at least 1",
        });
    }
    Ok(())
}
