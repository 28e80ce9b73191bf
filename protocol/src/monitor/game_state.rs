//! The custom game-state predicates that open every monitor message (§6.1):
//! `((FieldLength 30)...(time 0)(half 1)(play_mode 0))`.

use crate::error::{ErrorKind, Found, ParseError};
use crate::number::write_g6;
use crate::play_mode::PlayMode;
use crate::sexp::{Expr, Sexp};
use crate::trainer::Team;

use super::util::{bare, integer, number, single, write_list_int};

macro_rules! field_params {
    ($($variant:ident = $name:literal, $doc:literal;)*) => {
        /// The soccer parameters a full state lists first, one float each, in this order.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum FieldParam {
            $(#[doc = $doc] $variant,)*
        }

        impl FieldParam {
            /// Every parameter, in the order SimSpark sends them.
            pub const ALL: [FieldParam; 17] = [$(FieldParam::$variant,)*];

            /// The predicate name.
            pub fn name(self) -> &'static str {
                match self { $(FieldParam::$variant => $name,)* }
            }

            /// Looks a parameter up by its predicate name.
            pub fn from_name(name: &str) -> Option<FieldParam> {
                match name { $($name => Some(FieldParam::$variant),)* _ => None }
            }
        }
    };
}

field_params! {
    FieldLength = "FieldLength", "Field length in metres (x).";
    FieldWidth = "FieldWidth", "Field width in metres (y).";
    FieldHeight = "FieldHeight", "Height of the field's bounding box.";
    GoalWidth = "GoalWidth", "Goal mouth width.";
    GoalDepth = "GoalDepth", "Goal depth.";
    GoalHeight = "GoalHeight", "Goal height.";
    BorderSize = "BorderSize", "Border around the field.";
    FreeKickDistance = "FreeKickDistance", "Distance opponents keep at a free kick.";
    WaitBeforeKickOff = "WaitBeforeKickOff", "Seconds before an automatic kick-off.";
    AgentRadius = "AgentRadius", "Agent radius used by the referee.";
    BallRadius = "BallRadius", "Ball radius.";
    BallMass = "BallMass", "Ball mass.";
    RuleGoalPauseTime = "RuleGoalPauseTime", "Pause after a goal.";
    RuleKickInPauseTime = "RuleKickInPauseTime", "Pause before a kick-in.";
    RuleHalfTime = "RuleHalfTime", "Length of a half in seconds.";
    PassModeMinOppBallDist = "PassModeMinOppBallDist", "Pass mode: minimum opponent distance.";
    PassModeDuration = "PassModeDuration", "Pass mode: duration.";
}

/// The kinds of foul in `(foul INDEX TYPE TEAM UNUM)`, with SimSpark's codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum FoulType {
    /// Code 0: too many players of a team near the ball.
    Crowding,
    /// Code 1: touching the ball too long / too many touching.
    Touching,
    /// Code 2: too many defenders in the own penalty area.
    IllegalDefence,
    /// Code 3: too many attackers in the opponent's penalty area.
    IllegalAttack,
    /// Code 4: the robot fell or did not move (incapable).
    Incapable,
    /// Code 5: kick-off rule broken (scoring directly from kick-off).
    KickOff,
    /// Code 6: charging an opponent.
    Charging,
    /// Code 7: self collision.
    SelfCollision,
    /// A code this crate does not know, kept so nothing is lost.
    Other(i64),
}

impl FoulType {
    /// The numeric code on the wire.
    pub fn code(self) -> i64 {
        match self {
            FoulType::Crowding => 0,
            FoulType::Touching => 1,
            FoulType::IllegalDefence => 2,
            FoulType::IllegalAttack => 3,
            FoulType::Incapable => 4,
            FoulType::KickOff => 5,
            FoulType::Charging => 6,
            FoulType::SelfCollision => 7,
            FoulType::Other(code) => code,
        }
    }

    /// The type for a wire code (unknown codes become [`FoulType::Other`]).
    pub fn from_code(code: i64) -> FoulType {
        match code {
            0 => FoulType::Crowding,
            1 => FoulType::Touching,
            2 => FoulType::IllegalDefence,
            3 => FoulType::IllegalAttack,
            4 => FoulType::Incapable,
            5 => FoulType::KickOff,
            6 => FoulType::Charging,
            7 => FoulType::SelfCollision,
            other => FoulType::Other(other),
        }
    }
}

/// A foul record `(foul INDEX TYPE TEAM UNUM)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Foul {
    /// Running index, increasing from 1.
    pub index: i64,
    /// What kind of foul.
    pub kind: FoulType,
    /// The offending team (wire code 1 = left, 2 = right; 0 reads as [`Team::None`]).
    pub team: Team,
    /// The offending player's uniform number.
    pub unum: i64,
}

/// One predicate of the game-state list, in the order it was sent.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum GameStateItem {
    /// `(FieldLength 30)` and the other soccer parameters.
    Param(FieldParam, f64),
    /// `(play_modes BeforeKickOff ...)`: the names of play-mode codes 0, 1, ...
    PlayModes(Vec<String>),
    /// `(time T)`: game time in seconds.
    Time(f64),
    /// `(team_left NAME)`.
    TeamLeft(String),
    /// `(team_right NAME)`.
    TeamRight(String),
    /// `(half 1|2)`.
    Half(i64),
    /// `(score_left N)`.
    ScoreLeft(i64),
    /// `(score_right N)`.
    ScoreRight(i64),
    /// `(play_mode CODE)`, the code as sent; see [`GameStateItem::play_mode`].
    PlayMode(i64),
    /// `(pass_mode_score_wait_left S)`.
    PassModeScoreWaitLeft(f64),
    /// `(pass_mode_score_wait_right S)`.
    PassModeScoreWaitRight(f64),
    /// `(foul INDEX TYPE TEAM UNUM)`.
    Foul(Foul),
    /// Anything else, kept as it was so nothing is lost (written back with single spaces).
    Other(Sexp),
}

impl GameStateItem {
    /// For [`GameStateItem::PlayMode`], the play mode its code names (if it is a known code).
    pub fn play_mode(&self) -> Option<PlayMode> {
        match self {
            GameStateItem::PlayMode(code) => PlayMode::from_code(*code),
            _ => None,
        }
    }

    /// The `play_modes` list SimSpark sends: every mode's name in code order.
    pub fn standard_play_modes() -> GameStateItem {
        GameStateItem::PlayModes(PlayMode::ALL.iter().map(|m| m.name().to_owned()).collect())
    }

    /// Parses one predicate of the list.
    pub fn parse(e: Expr<'_, '_>) -> Result<GameStateItem, ParseError> {
        let Some(name) = e.head() else {
            return if e.is_list() {
                Ok(GameStateItem::Other(e.to_sexp()))
            } else {
                Err(e.expected("a game-state predicate"))
            };
        };
        if let Some(param) = FieldParam::from_name(name) {
            return Ok(GameStateItem::Param(
                param,
                number(single(e, param.name())?, param.name())?,
            ));
        }
        Ok(match name {
            "play_modes" => GameStateItem::PlayModes(
                e.args()
                    .map(|a| bare(a, "play mode name").map(str::to_owned))
                    .collect::<Result<_, _>>()?,
            ),
            "time" => GameStateItem::Time(number(single(e, "time")?, "time")?),
            "team_left" => GameStateItem::TeamLeft(team_name(e)?),
            "team_right" => GameStateItem::TeamRight(team_name(e)?),
            "half" => GameStateItem::Half(integer(single(e, "half")?, "half")?),
            "score_left" => GameStateItem::ScoreLeft(integer(single(e, "score")?, "score")?),
            "score_right" => GameStateItem::ScoreRight(integer(single(e, "score")?, "score")?),
            "play_mode" => {
                GameStateItem::PlayMode(integer(single(e, "play mode code")?, "play mode code")?)
            }
            "pass_mode_score_wait_left" => GameStateItem::PassModeScoreWaitLeft(number(
                single(e, "pass mode wait")?,
                "pass mode wait",
            )?),
            "pass_mode_score_wait_right" => GameStateItem::PassModeScoreWaitRight(number(
                single(e, "pass mode wait")?,
                "pass mode wait",
            )?),
            "foul" => GameStateItem::Foul(foul(e)?),
            _ => GameStateItem::Other(e.to_sexp()),
        })
    }

    /// Appends the predicate in SimSpark's layout.
    pub fn write(&self, out: &mut String) {
        match self {
            GameStateItem::Param(param, value) => write_float(out, param.name(), *value),
            GameStateItem::PlayModes(names) => {
                out.push_str("(play_modes");
                for name in names {
                    out.push(' ');
                    out.push_str(name);
                }
                out.push(')');
            }
            GameStateItem::Time(t) => write_float(out, "time", *t),
            GameStateItem::TeamLeft(name) => write_atom(out, "team_left", name),
            GameStateItem::TeamRight(name) => write_atom(out, "team_right", name),
            GameStateItem::Half(half) => write_list_int(out, "half", *half),
            GameStateItem::ScoreLeft(n) => write_list_int(out, "score_left", *n),
            GameStateItem::ScoreRight(n) => write_list_int(out, "score_right", *n),
            GameStateItem::PlayMode(code) => write_list_int(out, "play_mode", *code),
            GameStateItem::PassModeScoreWaitLeft(s) => {
                write_float(out, "pass_mode_score_wait_left", *s)
            }
            GameStateItem::PassModeScoreWaitRight(s) => {
                write_float(out, "pass_mode_score_wait_right", *s)
            }
            GameStateItem::Foul(foul) => {
                use crate::number::write_i64;
                out.push_str("(foul ");
                write_i64(out, foul.index);
                out.push(' ');
                write_i64(out, foul.kind.code());
                out.push(' ');
                write_i64(out, i64::from(foul.team.code()));
                out.push(' ');
                write_i64(out, foul.unum);
                out.push(')');
            }
            GameStateItem::Other(sexp) => {
                use std::fmt::Write as _;
                let _ = write!(out, "{sexp}");
            }
        }
    }
}

fn team_name(e: Expr<'_, '_>) -> Result<String, ParseError> {
    bare(single(e, "team name")?, "team name").map(str::to_owned)
}

fn foul(e: Expr<'_, '_>) -> Result<Foul, ParseError> {
    let mut args = e.args();
    let mut next = |what| crate::decode::next(&mut args, e, what).and_then(|a| integer(a, what));
    let index = next("foul index")?;
    let kind = FoulType::from_code(next("foul type")?);
    let team_at = e.args().nth(2);
    let team_code = next("foul team")?;
    let team = u8::try_from(team_code)
        .ok()
        .and_then(Team::from_code)
        .ok_or_else(|| {
            ParseError::new(
                team_at.map_or(e.offset(), |t| t.offset()),
                ErrorKind::OutOfRange {
                    what: "foul team",
                    value: Found::new(team_at.map_or("", |t| t.text())),
                },
            )
        })?;
    let unum = next("foul unum")?;
    crate::decode::finish(&mut args, "end of list")?;
    Ok(Foul {
        index,
        kind,
        team,
        unum,
    })
}

fn write_float(out: &mut String, name: &str, value: f64) {
    out.push('(');
    out.push_str(name);
    out.push(' ');
    write_g6(out, value);
    out.push(')');
}

fn write_atom(out: &mut String, name: &str, value: &str) {
    out.push('(');
    out.push_str(name);
    out.push(' ');
    out.push_str(value);
    out.push(')');
}

/// Parses the game-state list `((...)(...))`.
pub(crate) fn parse_list(list: Expr<'_, '_>) -> Result<Vec<GameStateItem>, ParseError> {
    if !list.is_list() {
        return Err(list.expected("game-state list"));
    }
    list.items().map(GameStateItem::parse).collect()
}

/// Writes the game-state list.
pub(crate) fn write_list(out: &mut String, items: &[GameStateItem]) {
    out.push('(');
    for item in items {
        item.write(out);
    }
    out.push(')');
}
