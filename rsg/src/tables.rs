//! The Ruby-side tables that scene files read through `eval`.
//!
//! SimSpark evaluates these lookups with its embedded Ruby interpreter against
//! `naosoccersim.rb` and `naorobottypes.rb`; Spark-RS answers them from the
//! constants below (values from the facts sheet §4.4 and §5.1).

/// A value found in a table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TableValue {
    /// A number.
    Number(f64),
    /// A boolean (`true`/`false` in Ruby).
    Bool(bool),
}

/// `Soccer.<Var>` values (naosoccersim.rb defaults, facts §5.1).
pub const SOCCER: &[(&str, TableValue)] = {
    use TableValue::{Bool as B, Number as N};
    &[
        ("FieldLength", N(30.0)),
        ("FieldWidth", N(20.0)),
        ("FieldHeight", N(40.0)),
        ("BorderSize", N(0.0)),
        ("GoalWidth", N(2.1)),
        ("GoalDepth", N(0.6)),
        ("GoalHeight", N(0.8)),
        ("PenaltyLength", N(1.8)),
        ("PenaltyWidth", N(3.9)),
        ("FreeKickDistance", N(2.0)),
        ("FreeKickMoveDist", N(2.5)),
        ("KickRepelDist", N(0.5)),
        ("GoalKickDist", N(1.0)),
        ("AgentRadius", N(0.4)),
        ("BallRadius", N(0.042)),
        ("BallMass", N(0.026)),
        ("RuleGoalPauseTime", N(3.0)),
        ("RuleKickInPauseTime", N(1.0)),
        ("RuleHalfTime", N(300.0)),
        ("RuleDropBallTime", N(15.0)),
        ("AutomaticKickOff", B(false)),
        ("WaitBeforeKickOff", N(30.0)),
        ("CoinTossForKickOff", B(false)),
        ("SingleHalfTime", B(false)),
        ("AutomaticQuit", B(false)),
        ("ChangeSidesInSecondHalf", B(false)),
        ("PenaltyShootout", B(false)),
        ("StartAnyFieldPosition", B(false)),
        ("UseOffside", B(false)),
        ("Keepaway", B(false)),
        ("MaxTouchGroupSize", N(2.0)),
        ("TouchingFoulBeamPenalty", B(false)),
        ("UseCharging", B(true)),
        ("ChargingMinSpeed", N(0.4)),
        ("ChargingMinBallSpeedAngle", N(30.0)),
        ("ChargingMinDeltaDist", N(0.05)),
        ("ChargingMinDeltaAng", N(15.0)),
        ("ChargingImmunityTime", N(1.0)),
        ("ChargingCollisionMinTime", N(0.2)),
        ("ChargingMaxBallRulesDist", N(1.0)),
        ("ChargingMinCollBallDist", N(0.1)),
        ("ChargingMinCollisionSpeed", N(0.2)),
        ("SelfCollisionsTolerance", N(0.04)),
        ("FoulOnSelfCollisions", B(true)),
        ("SelfCollisionJointFrozenTime", N(1.0)),
        ("SelfCollisionJointThawTime", N(2.0)),
        ("SelfCollisionBeamPenalty", B(false)),
        ("SelfCollisionBeamCooldownTime", N(10.0)),
        ("PrintSelfCollisions", B(true)),
        ("WriteSelfCollisionsToFile", B(false)),
        ("NotStandingMaxTime", N(30.0)),
        ("GoalieNotStandingMaxTime", N(60.0)),
        ("GroundMaxTime", N(15.0)),
        ("GoalieGroundMaxTime", N(30.0)),
        ("MaxPlayersInsideOwnArea", N(3.0)),
        ("IllegalDefenseBeamPenalty", B(false)),
        ("MinOppDistance", N(0.0)),
        ("Min2PlDistance", N(0.0)),
        ("Min3PlDistance", N(0.0)),
        ("FoulHoldTime", N(0.5)),
        ("ReportScore", B(true)),
        ("LabelMessages", B(true)),
        ("BeamNoiseXY", N(0.05)),
        ("BeamNoiseAngle", N(10.0)),
        ("MaxNumSafeRepositionAttempts", N(100.0)),
        ("MaxRobotTypeCount", N(7.0)),
        ("MinRobotTypesCount", N(3.0)),
        ("MaxSumTwoRobotTypes", N(9.0)),
        ("PassModeMaxBallSpeed", N(0.05)),
        ("PassModeMaxBallDist", N(0.5)),
        ("PassModeMinOppBallDist", N(1.0)),
        ("PassModeDuration", N(4.0)),
        ("PassModeScoreWaitTime", N(10.0)),
        ("PassModeRetryWaitTime", N(3.0)),
    ]
};

/// `Nao.<Var>` values.
pub const NAO: &[(&str, TableValue)] = &[("UseTexture", TableValue::Bool(true))];

/// One row of the heterogeneous robot type table (`NaoType[i]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NaoTypeRow {
    /// Hip1 x offset from the torso centre (mirrored per side by the files).
    pub hip1_rel_torso_x: f64,
    /// Hip1 z offset from the torso centre.
    pub hip1_rel_torso_z: f64,
    /// Thigh centre z relative to hip2.
    pub thigh_rel_hip2_z: f64,
    /// Ankle z relative to the shank centre.
    pub ankle_rel_shank_z: f64,
    /// Elbow y relative to the upper arm centre.
    pub elbow_rel_upper_arm_y: f64,
    /// Maximum speed of the ankle pitch joints (rad/s).
    pub lj5_max_abs_speed: f64,
    /// Maximum speed of the ankle roll joints (rad/s).
    pub lj6_max_abs_speed: f64,
    /// Whether the leg has a toe segment (type 4).
    pub use_toe: bool,
    /// Toe length (only present for toe types).
    pub toe_length: Option<f64>,
}

/// Standard Nao joint speed used by the type table (rad/s).
const STD_SPEED: f64 = 6.1395;

/// `NaoType[0..=4]` (naorobottypes.rb, facts §4.4).
pub const NAO_TYPES: [NaoTypeRow; 5] = [
    NaoTypeRow {
        hip1_rel_torso_x: 0.055,
        hip1_rel_torso_z: -0.115,
        thigh_rel_hip2_z: -0.04,
        ankle_rel_shank_z: -0.055,
        elbow_rel_upper_arm_y: 0.07,
        lj5_max_abs_speed: STD_SPEED,
        lj6_max_abs_speed: STD_SPEED,
        use_toe: false,
        toe_length: None,
    },
    NaoTypeRow {
        hip1_rel_torso_x: 0.055,
        hip1_rel_torso_z: -0.115,
        thigh_rel_hip2_z: -0.05832,
        ankle_rel_shank_z: -0.07332,
        elbow_rel_upper_arm_y: 0.10664,
        lj5_max_abs_speed: STD_SPEED,
        lj6_max_abs_speed: STD_SPEED,
        use_toe: false,
        toe_length: None,
    },
    NaoTypeRow {
        hip1_rel_torso_x: 0.055,
        hip1_rel_torso_z: -0.115,
        thigh_rel_hip2_z: -0.04,
        ankle_rel_shank_z: -0.055,
        elbow_rel_upper_arm_y: 0.07,
        lj5_max_abs_speed: 8.80667,
        lj6_max_abs_speed: 3.47234,
        use_toe: false,
        toe_length: None,
    },
    NaoTypeRow {
        hip1_rel_torso_x: 0.072954143,
        hip1_rel_torso_z: -0.115,
        thigh_rel_hip2_z: -0.067868424,
        ankle_rel_shank_z: -0.082868424,
        elbow_rel_upper_arm_y: 0.125736848,
        lj5_max_abs_speed: STD_SPEED,
        lj6_max_abs_speed: STD_SPEED,
        use_toe: false,
        toe_length: None,
    },
    NaoTypeRow {
        hip1_rel_torso_x: 0.055,
        hip1_rel_torso_z: -0.115,
        thigh_rel_hip2_z: -0.04,
        ankle_rel_shank_z: -0.055,
        elbow_rel_upper_arm_y: 0.07,
        lj5_max_abs_speed: STD_SPEED,
        lj6_max_abs_speed: STD_SPEED,
        use_toe: true,
        toe_length: Some(0.035517656),
    },
];

impl NaoTypeRow {
    /// Looks a key up by its Ruby name (`'Hip1RelTorso_X'` etc.).
    pub fn get(&self, key: &str) -> Option<TableValue> {
        use TableValue::{Bool, Number};
        Some(match key {
            "Hip1RelTorso_X" => Number(self.hip1_rel_torso_x),
            "Hip1RelTorso_Z" => Number(self.hip1_rel_torso_z),
            "ThighRelHip2_Z" => Number(self.thigh_rel_hip2_z),
            "AnkleRelShank_Z" => Number(self.ankle_rel_shank_z),
            "ElbowRelUpperArm_Y" => Number(self.elbow_rel_upper_arm_y),
            "lj5_max_abs_speed" => Number(self.lj5_max_abs_speed),
            "lj6_max_abs_speed" => Number(self.lj6_max_abs_speed),
            "UseToe" => Bool(self.use_toe),
            "ToeLength" => Number(self.toe_length?),
            _ => return None,
        })
    }
}

/// Looks up `Table.Var` for the `Soccer` and `Nao` namespaces.
pub fn namespace_value(namespace: &str, var: &str) -> Option<TableValue> {
    let table = match namespace {
        "Soccer" => SOCCER,
        "Nao" => NAO,
        _ => return None,
    };
    table.iter().find(|(k, _)| *k == var).map(|(_, v)| *v)
}
