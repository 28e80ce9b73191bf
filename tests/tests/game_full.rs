//! A 22-agent game through the binary in `--train` (sync) mode:
//! eleven heterogeneous Naos a side with simple joint scripts (a stepping gait turned towards
//! the ball they see, a kick when it is close), a trainer that puts the ball in front of a
//! different robot every 2 s so the robots keep touching it, and checks every cycle that every
//! agent got its perception and that all 22 GS agree.
//!
//! The full 60 simulated seconds take about a minute of CPU in a debug build (the physics of
//! 22 multibody robots is most of it), too long for every run: the default test plays 10 s,
//! `cargo test -p spark-e2e --test game_full -- --ignored` the whole minute.

mod game_support;

use game_support::{Monitor, game_time, gs, join, mode, step};
use spark_e2e::Server;
use spark_protocol::PlayMode;
use spark_protocol::agent::{Perception, Side};

/// Gain of the joint-angle servo the scripts use, 1/s.
const GAIN: f64 = 8.0;

/// One test agent's script state.
struct Bot {
    side: Side,
    unum: i64,
    phase: f64,
    /// The ball as last seen: (distance, horizontal angle in degrees).
    ball: Option<(f64, f64)>,
    /// Cycles left of a kick.
    kick: u32,
}

impl Bot {
    /// Hinge commands driving each joint towards a target angle (degrees).
    fn servo(p: &Perception, targets: &[(&str, &str, f64)]) -> String {
        let mut out = String::new();
        for (perceptor, effector, target) in targets {
            let now = p.joint_angle(perceptor).unwrap_or(0.0);
            let v = ((target - now).to_radians() * GAIN).clamp(-6.0, 6.0);
            out.push_str(&format!("({effector} {v:.3})"));
        }
        out
    }

    /// This cycle's commands.
    fn act(&mut self, p: &Perception) -> String {
        if let Some(b) = p.vision().and_then(|v| v.object("B")) {
            self.ball = Some((b.distance, b.horizontal));
        }
        self.phase += 0.02 * std::f64::consts::TAU;
        let (dist, h) = self.ball.unwrap_or((10.0, 0.0));
        if self.kick == 0 && dist < 0.6 && h.abs() < 40.0 {
            self.kick = 25;
        }
        if self.kick > 0 {
            self.kick -= 1;
            let swing = if self.kick > 12 { 30.0 } else { -50.0 };
            return Self::servo(
                p,
                &[
                    ("rlj3", "rle3", swing),
                    ("rlj4", "rle4", if self.kick > 12 { 60.0 } else { 0.0 }),
                    ("llj3", "lle3", 20.0),
                    ("llj4", "lle4", -40.0),
                    ("llj5", "lle5", 20.0),
                ],
            );
        }
        // A stepping gait, the legs yawed towards the ball.
        let s = self.phase.sin();
        let turn = (h / 3.0).clamp(-20.0, 20.0);
        Self::servo(
            p,
            &[
                ("hj1", "he1", h.clamp(-60.0, 60.0)),
                ("llj1", "lle1", -turn.abs()),
                ("rlj1", "rle1", -turn.abs()),
                ("llj2", "lle2", 5.0 * s),
                ("rlj2", "rle2", 5.0 * s),
                ("llj3", "lle3", 25.0 + 10.0 * s),
                ("rlj3", "rle3", 25.0 - 10.0 * s),
                ("llj4", "lle4", -50.0 - 15.0 * s.max(0.0)),
                ("rlj4", "rle4", -50.0 + 15.0 * s.min(0.0)),
                ("llj5", "lle5", 25.0),
                ("rlj5", "rle5", 25.0),
                ("laj1", "lae1", -90.0),
                ("raj1", "rae1", -90.0),
            ],
        )
    }
}

/// The game-state part of GS that must be the same for every agent.
fn shared(p: &Perception) -> (Option<i64>, Option<i64>, Option<f64>, Option<PlayMode>) {
    let g = gs(p);
    (g.score_left, g.score_right, g.time, g.play_mode)
}

#[test]
fn twenty_two_agents_play_ten_seconds() {
    play(10.0);
}

#[test]
#[ignore = "a minute of CPU in debug builds; run with --ignored"]
fn twenty_two_agents_play_sixty_seconds() {
    play(60.0);
}

/// Plays `seconds` of game time with 22 agents and checks the game stayed consistent.
fn play(seconds: f64) {
    let mut server = Server::start(&["--train", "--ground-truth"]);
    let mut monitor = Monitor::watch(server.monitor());
    let mut agents = Vec::new();
    let mut bots = Vec::new();
    for i in 0..22i64 {
        let (side, team) = if i % 2 == 0 {
            (Side::Left, "Reds")
        } else {
            (Side::Right, "Blues")
        };
        let unum = i / 2 + 1;
        let scene = format!("rsg/agent/nao/nao_hetero.rsg {}", (unum - 1) % 5);
        let first = join(&server, &mut agents, &scene, unum, team);
        assert_eq!(gs(&first).team.zip(gs(&first).unum), Some((side, unum)));
        bots.push(Bot {
            side,
            unum,
            phase: 0.0,
            ball: None,
            kick: 0,
        });
    }
    // A formation in each own half.
    let beams: Vec<String> = bots
        .iter()
        .map(|b| {
            let k = (b.unum - 1) as f64;
            format!(
                "(beam {} {} 0)",
                -1.5 - 2.0 * (k / 3.0).floor(),
                -4.0 + 4.0 * (k % 3.0)
            )
        })
        .collect();
    let mut last = step(&mut agents, &beams);
    let mut previous = last.clone();
    monitor.command("(kickOff Left)");

    let mut cycles = 0u64;
    let mut modes = std::collections::BTreeSet::new();
    let mut next_feed = 0.5;
    let mut fed = 0usize;
    while game_time(&last[0]) < seconds {
        // Every 2 s the trainer puts the ball 0.2 m in front of the next robot (ground truth).
        let t = game_time(&last[0]);
        let live = matches!(
            mode(&last[0]),
            PlayMode::PlayOn | PlayMode::KickOffLeft | PlayMode::KickOffRight
        );
        if t >= next_feed && live {
            let p = &last[fed % last.len()];
            if let Some(pos) = spark_e2e::mypos(p) {
                let dir = if bots[fed % bots.len()].side == Side::Left {
                    1.0
                } else {
                    -1.0
                };
                monitor.command(&format!(
                    "(ball (pos {:.3} {:.3} 0.042) (vel 0 0 0))",
                    pos[0] + 0.2 * dir,
                    pos[1]
                ));
            }
            fed += 1;
            next_feed = t + 2.0;
        }
        let actions: Vec<String> = bots.iter_mut().zip(&last).map(|(b, p)| b.act(p)).collect();
        let now = step(&mut agents, &actions);
        cycles += 1;
        let reference = shared(&now[0]);
        for (i, p) in now.iter().enumerate() {
            assert_eq!(
                shared(p),
                reference,
                "agent {i} disagrees on GS in cycle {cycles}"
            );
            assert!(gs(p).team.is_none(), "team announced only once");
        }
        let (before, after) = (game_time(&last[0]), game_time(&now[0]));
        assert!(after >= before, "game time went back: {before} -> {after}");
        modes.insert(mode(&now[0]));
        previous = std::mem::replace(&mut last, now);
    }
    assert!(server.is_running(), "the server is still up");
    let log = server.log();
    assert!(!log.contains("panicked"), "no panic");
    assert!(!log.contains("disconnecting"), "no agent lost");
    assert!(
        modes.contains(&PlayMode::PlayOn),
        "the game was played: {modes:?}"
    );
    let (_, pm, sl, sr) = monitor.at_time(game_time(&last[0]));
    // The monitor was last updated after the last cycle or the one before.
    let g = gs(&last[0]);
    let shown = |p: &Perception| {
        let g = gs(p);
        (
            g.play_mode.map(|m| i64::from(m.code())),
            g.score_left,
            g.score_right,
        )
    };
    assert!(
        [shown(&last[0]), shown(&previous[0])].contains(&(pm, sl, sr)),
        "the monitor shows the agents' game: {:?}",
        (pm, sl, sr)
    );
    eprintln!(
        "22 agents, {cycles} cycles, modes seen {:?}, score {:?}:{:?}",
        modes, g.score_left, g.score_right
    );
}
