//! The game parameters of SimSpark's `naosoccersim.rb` (§5.1) that the referee uses.

/// Field, timing and rule parameters. [`Default`] is SimSpark's shipped configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rules {
    /// Field length (x), m.
    pub field_length: f64,
    /// Field width (y), m.
    pub field_width: f64,
    /// Goal mouth width, m.
    pub goal_width: f64,
    /// Goal height, m.
    pub goal_height: f64,
    /// Penalty area depth from the goal line, m.
    pub penalty_length: f64,
    /// Penalty area width beyond the goal mouth, m (the area is this plus the goal width).
    pub penalty_width: f64,
    /// Distance opponents keep at set pieces; also the centre circle radius, m.
    pub free_kick_distance: f64,
    /// Distance players are moved back by, m.
    pub free_kick_move_dist: f64,
    /// Kicking-team players are pushed this far from a set-piece ball, m.
    pub kick_repel_dist: f64,
    /// Goal-kick ball distance in front of the goal line, m.
    pub goal_kick_dist: f64,
    /// Agent radius used by the referee, m.
    pub agent_radius: f64,
    /// Ball radius, m.
    pub ball_radius: f64,
    /// Pause after a goal, s.
    pub goal_pause_time: f64,
    /// Pause before a set piece's ball is placed, s.
    pub kick_in_pause_time: f64,
    /// Length of a half, s.
    pub half_time: f64,
    /// A set piece or kick-off untouched this long becomes a drop ball, s.
    pub drop_ball_time: f64,
    /// Kick-off after [`Rules::wait_before_kick_off`] without a trainer.
    pub automatic_kick_off: bool,
    /// Seconds before the automatic kick-off.
    pub wait_before_kick_off: f64,
    /// One half only.
    pub single_half_time: bool,
    /// Players in one touch group before a touching foul.
    pub max_touch_group_size: usize,
    /// Players of a team allowed in their own penalty area.
    pub max_players_inside_own_area: usize,
    /// Not standing this long is a foul (field players / goalie), s.
    pub not_standing_max_time: f64,
    /// Goalie limit for not standing, s.
    pub goalie_not_standing_max_time: f64,
    /// Lying on the ground this long is a foul, s.
    pub ground_max_time: f64,
    /// Goalie limit for lying on the ground, s.
    pub goalie_ground_max_time: f64,
    /// A fouled robot is held up this long before it is moved off the field, s.
    pub foul_hold_time: f64,
    /// Two of a robot's boxes overlapping by more than this are a self-collision, m.
    pub self_collisions_tolerance: f64,
    /// Self-collisions freeze the colliding limbs' joints (FoulOnSelfCollisions).
    pub foul_on_self_collisions: bool,
    /// A joint frozen by a self-collision stays frozen this long, s.
    pub self_collision_joint_frozen_time: f64,
    /// ... and cannot be frozen again until this long after its thaw, s.
    pub self_collision_joint_thaw_time: f64,
    /// Charging is judged at all (UseCharging).
    pub use_charging: bool,
    /// A charger moves at least this fast (3-cycle average), m/s.
    pub charging_min_speed: f64,
    /// Near the ball, moving within this angle of it is playing the ball, degrees.
    pub charging_min_ball_speed_angle: f64,
    /// Near the ball, being this much closer to it than the opponent is playing it, m.
    pub charging_min_delta_dist: f64,
    /// Near the ball, heading this much more at the ball than at the opponent is playing it,
    /// degrees.
    pub charging_min_delta_ang: f64,
    /// A recent ball touch (and being moved by the server) protects this long, s.
    pub charging_immunity_time: f64,
    /// A charging contact must last this long, s.
    pub charging_collision_min_time: f64,
    /// The ball rules apply within this distance of the ball, m.
    pub charging_max_ball_rules_dist: f64,
    /// No charging when the contact is this close to the ball, m.
    pub charging_min_coll_ball_dist: f64,
    /// The charger closes in on the opponent at least this fast, m/s.
    pub charging_min_collision_speed: f64,
    /// Robot-type limits (§5.1): at most this many of one type per team.
    pub max_robot_type_count: usize,
    /// At least this many distinct types per full team.
    pub min_robot_types_count: usize,
    /// At most this many robots of any two types together.
    pub max_sum_two_robot_types: usize,
    /// Pass mode: the ball must be this slow, m/s.
    pub pass_mode_max_ball_speed: f64,
    /// Pass mode: the requester within this distance of the ball, m.
    pub pass_mode_max_ball_dist: f64,
    /// Pass mode: no opponent this close to the ball, m.
    pub pass_mode_min_opp_ball_dist: f64,
    /// Pass mode length, s.
    pub pass_mode_duration: f64,
    /// After pass mode the team cannot score for this long, s.
    pub pass_mode_score_wait_time: f64,
    /// Pass mode cannot be requested again within this time, s.
    pub pass_mode_retry_wait_time: f64,
}

impl Default for Rules {
    fn default() -> Self {
        Rules {
            field_length: 30.0,
            field_width: 20.0,
            goal_width: 2.1,
            goal_height: 0.8,
            penalty_length: 1.8,
            penalty_width: 3.9,
            free_kick_distance: 2.0,
            free_kick_move_dist: 2.5,
            kick_repel_dist: 0.5,
            goal_kick_dist: 1.0,
            agent_radius: 0.4,
            ball_radius: 0.042,
            goal_pause_time: 3.0,
            kick_in_pause_time: 1.0,
            half_time: 300.0,
            drop_ball_time: 15.0,
            automatic_kick_off: false,
            wait_before_kick_off: 30.0,
            single_half_time: false,
            max_touch_group_size: 2,
            max_players_inside_own_area: 3,
            not_standing_max_time: 30.0,
            goalie_not_standing_max_time: 60.0,
            ground_max_time: 15.0,
            goalie_ground_max_time: 30.0,
            foul_hold_time: 0.5,
            self_collisions_tolerance: 0.04,
            foul_on_self_collisions: true,
            self_collision_joint_frozen_time: 1.0,
            self_collision_joint_thaw_time: 2.0,
            use_charging: true,
            charging_min_speed: 0.4,
            charging_min_ball_speed_angle: 30.0,
            charging_min_delta_dist: 0.05,
            charging_min_delta_ang: 15.0,
            charging_immunity_time: 1.0,
            charging_collision_min_time: 0.2,
            charging_max_ball_rules_dist: 1.0,
            charging_min_coll_ball_dist: 0.1,
            charging_min_collision_speed: 0.2,
            max_robot_type_count: 7,
            min_robot_types_count: 3,
            max_sum_two_robot_types: 9,
            pass_mode_max_ball_speed: 0.05,
            pass_mode_max_ball_dist: 0.5,
            pass_mode_min_opp_ball_dist: 1.0,
            pass_mode_duration: 4.0,
            pass_mode_score_wait_time: 10.0,
            pass_mode_retry_wait_time: 3.0,
        }
    }
}

impl Rules {
    /// Half the field length (x of the goal lines), m.
    pub fn half_length(&self) -> f64 {
        self.field_length / 2.0
    }

    /// Half the field width (y of the side lines), m.
    pub fn half_width(&self) -> f64 {
        self.field_width / 2.0
    }

    /// Half the penalty area's width, m.
    pub fn penalty_half_width(&self) -> f64 {
        (self.penalty_width + self.goal_width) / 2.0
    }

    /// x of the penalty area's front edge (positive: the right team's area), m.
    pub fn penalty_front(&self) -> f64 {
        self.half_length() - self.penalty_length
    }

    /// Whether (x, y) lies in the penalty area of the goal at `sign` · x (−1 left, +1 right).
    pub fn in_penalty_area(&self, sign: f64, x: f64, y: f64) -> bool {
        let x = x * sign;
        x >= self.penalty_front() && x <= self.half_length() && y.abs() <= self.penalty_half_width()
    }
}
