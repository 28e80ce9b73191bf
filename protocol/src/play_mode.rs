//! Play modes: their names in GS messages and their codes in the monitor stream (§5.4).

use std::fmt;

macro_rules! play_modes {
    ($($variant:ident = $code:literal, $name:literal, $doc:literal;)*) => {
        /// A play mode of the soccer game.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum PlayMode {
            $(#[doc = $doc] $variant = $code,)*
        }

        impl PlayMode {
            /// Every play mode, in code order (the monitor's `play_modes` list).
            pub const ALL: [PlayMode; 21] = [$(PlayMode::$variant,)*];

            /// The name SimSpark uses in GS (`pm`) and in trainer `playMode` commands.
            pub fn name(self) -> &'static str {
                match self { $(PlayMode::$variant => $name,)* }
            }

            /// Looks a mode up by its name (case-sensitive, as SimSpark does).
            pub fn from_name(name: &str) -> Option<PlayMode> {
                match name { $($name => Some(PlayMode::$variant),)* _ => None }
            }
        }
    };
}

play_modes! {
    BeforeKickOff = 0, "BeforeKickOff", "Before the kick-off; also after half time.";
    KickOffLeft = 1, "KickOff_Left", "Kick-off for the left team.";
    KickOffRight = 2, "KickOff_Right", "Kick-off for the right team.";
    PlayOn = 3, "PlayOn", "Normal play.";
    KickInLeft = 4, "KickIn_Left", "Kick-in for the left team.";
    KickInRight = 5, "KickIn_Right", "Kick-in for the right team.";
    CornerKickLeft = 6, "corner_kick_left", "Corner kick for the left team.";
    CornerKickRight = 7, "corner_kick_right", "Corner kick for the right team.";
    GoalKickLeft = 8, "goal_kick_left", "Goal kick for the left team.";
    GoalKickRight = 9, "goal_kick_right", "Goal kick for the right team.";
    OffsideLeft = 10, "offside_left", "Offside against the left team (never set automatically).";
    OffsideRight = 11, "offside_right", "Offside against the right team (never set automatically).";
    GameOver = 12, "GameOver", "The game is over.";
    GoalLeft = 13, "Goal_Left", "The left team scored.";
    GoalRight = 14, "Goal_Right", "The right team scored.";
    FreeKickLeft = 15, "free_kick_left", "Indirect free kick for the left team.";
    FreeKickRight = 16, "free_kick_right", "Indirect free kick for the right team.";
    DirectFreeKickLeft = 17, "direct_free_kick_left", "Direct free kick for the left team.";
    DirectFreeKickRight = 18, "direct_free_kick_right", "Direct free kick for the right team.";
    PassLeft = 19, "pass_left", "Pass mode for the left team.";
    PassRight = 20, "pass_right", "Pass mode for the right team.";
}

impl PlayMode {
    /// The numeric code used by the monitor's `(play_mode N)`.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// Looks a mode up by its monitor code.
    pub fn from_code(code: i64) -> Option<PlayMode> {
        usize::try_from(code)
            .ok()
            .and_then(|i| Self::ALL.get(i).copied())
    }
}

impl fmt::Display for PlayMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_codes_agree() {
        for (i, mode) in PlayMode::ALL.iter().enumerate() {
            assert_eq!(mode.code() as usize, i);
            assert_eq!(PlayMode::from_code(i as i64), Some(*mode));
            assert_eq!(PlayMode::from_name(mode.name()), Some(*mode));
        }
        assert_eq!(PlayMode::from_code(21), None);
        assert_eq!(PlayMode::from_code(-1), None);
        assert_eq!(PlayMode::from_name("playon"), None);
    }
}
