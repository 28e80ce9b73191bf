//! Team registration for `init` (§3.3), with SimSpark's bugs fixed (§10.2 items 12-13): a
//! missing team name, a third team, a uniform number outside 1-11 or one already taken is
//! refused and leaves the agent as it was; nothing stays reserved after a refusal (also after
//! a refusal by the heterogeneous robot-type limits, §3.3, which SimSpark gets wrong).

use std::collections::{BTreeMap, BTreeSet};

use smol_str::SmolStr;
use spark_protocol::agent::Side;

/// Why an `init` was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum InitError {
    /// `(teamname ...)` missing (SimSpark registers a team named "").
    #[error("init without a team name")]
    NoTeamName,
    /// Two teams exist already.
    #[error("third team {0:?} refused: teams are {1:?} and {2:?}")]
    ThirdTeam(SmolStr, SmolStr, SmolStr),
    /// Uniform number outside 0 (= any) and 1-11.
    #[error("uniform number {0} outside 1-11")]
    UnumOutOfRange(i64),
    /// Uniform number already used in that team.
    #[error("uniform number {0} already taken in team {1:?}")]
    UnumTaken(i64, SmolStr),
    /// The team has 11 players.
    #[error("team {0:?} is full")]
    TeamFull(SmolStr),
    /// The agent already has a team and asked for another one or another number.
    #[error("already registered as {0:?} {1}")]
    AlreadyRegistered(SmolStr, i64),
    /// The team's robot types would break a limit of §5.1.
    #[error("robot type {0} refused: {1}")]
    RobotType(i64, &'static str),
}

/// SimSpark's heterogeneous-robot limits (§3.3, §5.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TypeLimits {
    /// At most this many robots of one type (MaxRobotTypeCount).
    pub max_of_one: usize,
    /// At least this many distinct types in a full team (MinRobotTypesCount).
    pub min_types: usize,
    /// At most this many robots of any two types together (MaxSumTwoRobotTypes).
    pub max_two: usize,
}

impl Default for TypeLimits {
    fn default() -> Self {
        TypeLimits {
            max_of_one: 7,
            min_types: 3,
            max_two: 9,
        }
    }
}

impl TypeLimits {
    /// Whether a team whose robots have `types` may add one of type `t` (§3.3's three rules).
    pub fn check(&self, types: &BTreeMap<i64, usize>, t: i64) -> Result<(), InitError> {
        let count = |k: i64| types.get(&k).copied().unwrap_or(0);
        let mine = count(t);
        if mine >= self.max_of_one {
            return Err(InitError::RobotType(t, "too many robots of this type"));
        }
        if types
            .iter()
            .any(|(&j, &n)| j != t && mine + 1 + n > self.max_two)
            || mine + 1 > self.max_two
        {
            return Err(InitError::RobotType(
                t,
                "too many robots of two types together",
            ));
        }
        let robots: usize = types.values().sum();
        let distinct = types.values().filter(|&&n| n > 0).count();
        let free = 11usize.saturating_sub(robots);
        if mine > 0 && free <= self.min_types.saturating_sub(distinct) {
            return Err(InitError::RobotType(
                t,
                "the team needs more distinct robot types",
            ));
        }
        Ok(())
    }
}

#[derive(Debug, Clone)]
struct Team {
    name: SmolStr,
    unums: BTreeSet<i64>,
    /// Robot type of each uniform number.
    types: BTreeMap<i64, i64>,
    /// Init slots handed out so far (SimSpark's "next init slot" counter).
    next_slot: usize,
}

/// The two sides' registrations.
#[derive(Debug, Clone, Default)]
pub struct Teams {
    left: Option<Team>,
    right: Option<Team>,
    limits: TypeLimits,
}

/// A successful registration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Registration {
    /// The side.
    pub side: Side,
    /// The uniform number.
    pub unum: i64,
    /// Where to place the robot: (x, y, yaw in degrees, world frame).
    pub place: (f64, f64, f64),
}

impl Teams {
    /// No teams, SimSpark's type limits.
    pub fn new() -> Self {
        Self::default()
    }

    /// No teams, the type limits of `rules`.
    pub fn with_rules(rules: &crate::game::Rules) -> Self {
        Teams {
            limits: TypeLimits {
                max_of_one: rules.max_robot_type_count,
                min_types: rules.min_robot_types_count,
                max_two: rules.max_sum_two_robot_types,
            },
            ..Self::default()
        }
    }

    fn slot(&mut self, side: Side) -> Option<&mut Option<Team>> {
        Some(match side {
            Side::Left => &mut self.left,
            Side::Right => &mut self.right,
        })
    }

    /// The team name of a side.
    pub fn name(&self, side: Side) -> Option<&SmolStr> {
        match side {
            Side::Left => self.left.as_ref().map(|t| &t.name),
            Side::Right => self.right.as_ref().map(|t| &t.name),
        }
    }

    /// Registers an agent of robot type `robot_type`; `current` is its registration so far
    /// (a repeated init).
    pub fn register(
        &mut self,
        team: Option<&str>,
        unum: Option<i64>,
        robot_type: i64,
        current: Option<(Side, i64)>,
    ) -> Result<Registration, InitError> {
        let name = team.ok_or(InitError::NoTeamName)?;
        let unum = unum.unwrap_or(0);
        if !(0..=11).contains(&unum) {
            return Err(InitError::UnumOutOfRange(unum));
        }
        if let Some((side, have)) = current {
            // A repeated init for the same team and number re-places the robot, as SimSpark.
            let same_team = self.name(side).is_some_and(|n| n == name);
            if same_team && (unum == 0 || unum == have) {
                let place = self.next_place(side);
                return Ok(Registration {
                    side,
                    unum: have,
                    place,
                });
            }
            let team_name = self.name(side).cloned().unwrap_or_default();
            return Err(InitError::AlreadyRegistered(team_name, have));
        }
        let side = if self.name(Side::Left).is_some_and(|n| n == name) {
            Side::Left
        } else if self.name(Side::Right).is_some_and(|n| n == name) {
            Side::Right
        } else if self.left.is_none() {
            Side::Left
        } else if self.right.is_none() {
            Side::Right
        } else {
            return Err(InitError::ThirdTeam(
                SmolStr::new(name),
                self.name(Side::Left).cloned().unwrap_or_default(),
                self.name(Side::Right).cloned().unwrap_or_default(),
            ));
        };
        let existing = self.slot(side).and_then(|s| s.as_ref());
        let used = existing.map(|t| t.unums.clone()).unwrap_or_default();
        let unum = if unum == 0 {
            (1..=11)
                .find(|n| !used.contains(n))
                .ok_or_else(|| InitError::TeamFull(SmolStr::new(name)))?
        } else if used.contains(&unum) {
            return Err(InitError::UnumTaken(unum, SmolStr::new(name)));
        } else {
            unum
        };
        let mut counts: BTreeMap<i64, usize> = BTreeMap::new();
        for t in existing.map(|t| t.types.values()).into_iter().flatten() {
            *counts.entry(*t).or_default() += 1;
        }
        self.limits.check(&counts, robot_type)?;
        let Some(slot) = self.slot(side) else {
            return Err(InitError::NoTeamName);
        };
        let team = slot.get_or_insert_with(|| Team {
            name: SmolStr::new(name),
            unums: BTreeSet::new(),
            types: BTreeMap::new(),
            next_slot: 0,
        });
        team.unums.insert(unum);
        team.types.insert(unum, robot_type);
        let place = self.next_place(side);
        Ok(Registration { side, unum, place })
    }

    /// Frees a number; a side whose last player left is free for a new team name.
    pub fn release(&mut self, side: Side, unum: i64) {
        if let Some(slot) = self.slot(side) {
            if let Some(team) = slot {
                team.unums.remove(&unum);
                team.types.remove(&unum);
                if team.unums.is_empty() {
                    *slot = None;
                }
            }
        }
    }

    /// SimSpark's init slots (§3.3): left from (-14.2, 9.2), y -= 1.2 per player, wrapping
    /// to the next column 0.8 m further in when y < -10; right mirrored in x. Left faces +x
    /// (yaw -90 in the world frame, where 0 faces +y), right faces -x.
    fn next_place(&mut self, side: Side) -> (f64, f64, f64) {
        let n = match self.slot(side).and_then(|s| s.as_mut()) {
            Some(team) => {
                let n = team.next_slot;
                team.next_slot += 1;
                n
            }
            None => 0,
        };
        const ROWS: usize = 17;
        let (col, row) = (n / ROWS, n % ROWS);
        let x = 14.2 - 0.8 * col as f64;
        let y = 9.2 - 1.2 * row as f64;
        match side {
            Side::Left => (-x, y, -90.0),
            Side::Right => (x, y, 90.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_numbers_and_refusals() {
        let mut t = Teams::new();
        let a = t.register(Some("A"), Some(0), 0, None).unwrap();
        assert_eq!((a.side, a.unum), (Side::Left, 1));
        assert_eq!(a.place, (-14.2, 9.2, -90.0));
        let b = t.register(Some("B"), Some(7), 0, None).unwrap();
        assert_eq!((b.side, b.unum, b.place.0), (Side::Right, 7, 14.2));
        let a2 = t.register(Some("A"), None, 0, None).unwrap();
        assert_eq!((a2.side, a2.unum), (Side::Left, 2));
        assert!((a2.place.1 - 8.0).abs() < 1e-12);
        assert!(matches!(
            t.register(Some("C"), Some(1), 0, None),
            Err(InitError::ThirdTeam(..))
        ));
        assert_eq!(
            t.register(Some("A"), Some(12), 0, None),
            Err(InitError::UnumOutOfRange(12))
        );
        assert_eq!(
            t.register(Some("A"), Some(-1), 0, None),
            Err(InitError::UnumOutOfRange(-1))
        );
        assert!(matches!(
            t.register(Some("B"), Some(7), 0, None),
            Err(InitError::UnumTaken(7, _))
        ));
        assert_eq!(
            t.register(None, Some(3), 0, None),
            Err(InitError::NoTeamName)
        );
        // A repeated init keeps the number.
        let again = t
            .register(Some("A"), Some(0), 0, Some((Side::Left, 1)))
            .unwrap();
        assert_eq!(again.unum, 1);
        assert!(
            t.register(Some("B"), Some(0), 0, Some((Side::Left, 1)))
                .is_err()
        );
        // Releasing the right team's only player frees the side for a new name.
        t.release(Side::Right, 7);
        let c = t.register(Some("C"), Some(3), 0, None).unwrap();
        assert_eq!((c.side, c.unum), (Side::Right, 3));
    }

    #[test]
    fn eleven_and_no_more() {
        let mut t = Teams::new();
        for n in 1..=11 {
            let ty = n % 5;
            assert_eq!(t.register(Some("A"), None, ty, None).unwrap().unum, n);
        }
        assert!(matches!(
            t.register(Some("A"), None, 0, None),
            Err(InitError::TeamFull(_))
        ));
    }

    #[test]
    fn robot_type_limits() {
        let mut t = Teams::new();
        for _ in 0..7 {
            t.register(Some("A"), None, 0, None).unwrap();
        }
        assert!(matches!(
            t.register(Some("A"), None, 0, None),
            Err(InitError::RobotType(0, _))
        ));
        // 7 of type 0 + 2 of type 1 = 9; a third type 1 would make 10.
        t.register(Some("A"), None, 1, None).unwrap();
        t.register(Some("A"), None, 1, None).unwrap();
        assert!(matches!(
            t.register(Some("A"), None, 1, None),
            Err(InitError::RobotType(1, _))
        ));
        t.register(Some("A"), None, 2, None).unwrap();
        assert_eq!(t.register(Some("A"), None, 2, None).unwrap().unum, 11);
        // A refused registration reserves nothing: number 8 is still free in team B's view.
        let mut u = Teams::new();
        for _ in 0..7 {
            u.register(Some("B"), None, 3, None).unwrap();
        }
        assert!(u.register(Some("B"), Some(8), 3, None).is_err());
        assert_eq!(u.register(Some("B"), Some(8), 4, None).unwrap().unum, 8);
    }
}
