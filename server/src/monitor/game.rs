//! The custom game-state predicates that open every monitor message (§6.1): field
//! parameters, play modes, time, team names, half, scores, play mode, the pass-mode scoring
//! waits and foul records.

use spark_protocol::PlayMode;
use spark_protocol::monitor::{FieldParam, Foul, GameStateItem};

/// The soccer parameters of a full state (§5.1), in [`FieldParam::ALL`] order.
const FIELD_PARAMS: [(FieldParam, f64); 17] = [
    (FieldParam::FieldLength, 30.0),
    (FieldParam::FieldWidth, 20.0),
    (FieldParam::FieldHeight, 40.0),
    (FieldParam::GoalWidth, 2.1),
    (FieldParam::GoalDepth, 0.6),
    (FieldParam::GoalHeight, 0.8),
    (FieldParam::BorderSize, 0.0),
    (FieldParam::FreeKickDistance, 2.0),
    (FieldParam::WaitBeforeKickOff, 30.0),
    (FieldParam::AgentRadius, 0.4),
    (FieldParam::BallRadius, 0.042),
    (FieldParam::BallMass, 0.026),
    (FieldParam::RuleGoalPauseTime, 3.0),
    (FieldParam::RuleKickInPauseTime, 1.0),
    (FieldParam::RuleHalfTime, 300.0),
    (FieldParam::PassModeMinOppBallDist, 1.0),
    (FieldParam::PassModeDuration, 4.0),
];

/// What the game looks like at one update.
#[derive(Debug, Clone, PartialEq)]
pub struct GameView {
    /// Game time, s.
    pub time: f64,
    /// Left team's name, once a robot of it registered.
    pub team_left: Option<String>,
    /// Right team's name.
    pub team_right: Option<String>,
    /// 1 or 2.
    pub half: i64,
    /// Left score.
    pub score_left: i64,
    /// Right score.
    pub score_right: i64,
    /// Current play mode.
    pub play_mode: PlayMode,
    /// Seconds left of the left and right team's pass-mode scoring wait, while active.
    pub pass_wait: [Option<f64>; 2],
    /// Foul records of the last second, oldest first (indices increase).
    pub fouls: Vec<Foul>,
}

impl Default for GameView {
    fn default() -> Self {
        GameView {
            time: 0.0,
            team_left: None,
            team_right: None,
            half: 1,
            score_left: 0,
            score_right: 0,
            play_mode: PlayMode::BeforeKickOff,
            pass_wait: [None, None],
            fouls: Vec::new(),
        }
    }
}

impl GameView {
    /// Every predicate of a full state, in SimSpark's order.
    pub fn full_items(&self) -> Vec<GameStateItem> {
        let mut items: Vec<GameStateItem> = FIELD_PARAMS
            .iter()
            .map(|(p, v)| GameStateItem::Param(*p, *v))
            .collect();
        items.push(GameStateItem::standard_play_modes());
        items.push(GameStateItem::Time(self.time));
        if let Some(n) = &self.team_left {
            items.push(GameStateItem::TeamLeft(n.clone()));
        }
        if let Some(n) = &self.team_right {
            items.push(GameStateItem::TeamRight(n.clone()));
        }
        items.push(GameStateItem::Half(self.half));
        items.push(GameStateItem::ScoreLeft(self.score_left));
        items.push(GameStateItem::ScoreRight(self.score_right));
        items.push(GameStateItem::PlayMode(i64::from(self.play_mode.code())));
        self.push_waits(&mut items);
        items.extend(self.fouls.iter().map(|f| GameStateItem::Foul(*f)));
        items
    }

    fn push_waits(&self, items: &mut Vec<GameStateItem>) {
        if let Some(w) = self.pass_wait[0] {
            items.push(GameStateItem::PassModeScoreWaitLeft(w));
        }
        if let Some(w) = self.pass_wait[1] {
            items.push(GameStateItem::PassModeScoreWaitRight(w));
        }
    }

    /// The predicates of a partial update for a monitor that was last sent `last`: the time,
    /// and whatever changed since (kept per monitor, unlike SimSpark's shared flags, §10
    /// item 26).
    pub fn partial_items(&self, last: &GameView) -> Vec<GameStateItem> {
        let mut items = vec![GameStateItem::Time(self.time)];
        if self.team_left != last.team_left
            && let Some(n) = &self.team_left
        {
            items.push(GameStateItem::TeamLeft(n.clone()));
        }
        if self.team_right != last.team_right
            && let Some(n) = &self.team_right
        {
            items.push(GameStateItem::TeamRight(n.clone()));
        }
        if self.half != last.half {
            items.push(GameStateItem::Half(self.half));
        }
        if self.score_left != last.score_left {
            items.push(GameStateItem::ScoreLeft(self.score_left));
        }
        if self.score_right != last.score_right {
            items.push(GameStateItem::ScoreRight(self.score_right));
        }
        if self.play_mode != last.play_mode {
            items.push(GameStateItem::PlayMode(i64::from(self.play_mode.code())));
        }
        self.push_waits(&mut items);
        let sent = last.fouls.last().map_or(0, |f| f.index);
        items.extend(
            self.fouls
                .iter()
                .filter(|f| f.index > sent)
                .map(|f| GameStateItem::Foul(*f)),
        );
        items
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use spark_protocol::monitor::FoulType;
    use spark_protocol::trainer::Team;

    fn foul(index: i64) -> Foul {
        Foul {
            index,
            kind: FoulType::Incapable,
            team: Team::Left,
            unum: 3,
        }
    }

    #[test]
    fn fouls_and_pass_waits_are_sent_once_and_while_active() {
        let a = GameView {
            fouls: vec![foul(1)],
            ..GameView::default()
        };
        let b = GameView {
            fouls: vec![foul(1), foul(2)],
            pass_wait: [None, Some(7.5)],
            play_mode: PlayMode::PlayOn,
            ..GameView::default()
        };
        let items = b.partial_items(&a);
        assert!(items.contains(&GameStateItem::Foul(foul(2))));
        assert!(
            !items.contains(&GameStateItem::Foul(foul(1))),
            "sent already"
        );
        assert!(items.contains(&GameStateItem::PassModeScoreWaitRight(7.5)));
        assert!(b.full_items().contains(&GameStateItem::Foul(foul(1))));
        assert!(
            !b.partial_items(&b)
                .iter()
                .any(|i| matches!(i, GameStateItem::Foul(_)))
        );
    }
}
