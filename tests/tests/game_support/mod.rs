//! Shared by the game tests: a monitor watched in a thread (scene and game state as RoboViz
//! rebuilds them), agents stepped in lockstep in sync mode, GS readers.

#![allow(dead_code)]

use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use spark_e2e::{Client, RECV_TIMEOUT, Server};
use spark_protocol::PlayMode;
use spark_protocol::agent::{GameState, Perception};
use spark_protocol::monitor::{NodeKind, SceneState};

/// What a watching monitor has seen so far.
#[derive(Default)]
pub struct Watched {
    /// Scene and game state after every message.
    pub state: SceneState,
    /// Messages that did not parse or apply.
    pub errors: Vec<String>,
}

/// A monitor connection: commands go out on `writer`, updates are read in a thread.
pub struct Monitor {
    writer: Client,
    seen: Arc<Mutex<Watched>>,
}

impl Monitor {
    /// Watches `m` in a thread.
    pub fn watch(m: Client) -> Monitor {
        let writer = Client {
            stream: m.stream.try_clone().expect("clone the monitor socket"),
        };
        let seen = Arc::new(Mutex::new(Watched::default()));
        let out = Arc::clone(&seen);
        spark_e2e::read_monitor(m, move |_, parsed| {
            let mut w = out.lock().unwrap();
            match parsed {
                Ok(msg) => {
                    if let Err(e) = w.state.update(msg) {
                        w.errors.push(e.to_string());
                    }
                }
                Err(e) => w.errors.push(format!("parse: {e}")),
            }
        });
        Monitor { writer, seen }
    }

    /// Sends trainer commands. They act at the start of the cycle after they arrive, so the
    /// caller steps the agents only after a short pause (the commands cross loopback TCP).
    pub fn command(&mut self, text: &str) {
        self.writer.send(text);
        thread::sleep(Duration::from_millis(100));
    }

    /// The monitor's view once it has caught up with game time `t` (the agents' GS time after
    /// the last cycle run; the monitor is updated every second cycle, so this is the state of
    /// the last cycle or the one before): (ball centre, play-mode code, left score, right
    /// score).
    pub fn at_time(&self, t: f64) -> (Option<[f64; 3]>, Option<i64>, Option<i64>, Option<i64>) {
        let end = Instant::now() + RECV_TIMEOUT;
        loop {
            {
                let w = self.seen.lock().unwrap();
                assert!(w.errors.is_empty(), "monitor errors: {:?}", w.errors);
                let g = &w.state.game;
                if g.time.is_some_and(|mt| mt >= t - 0.025) {
                    return (ball(&w.state), g.play_mode, g.score_left, g.score_right);
                }
            }
            assert!(Instant::now() < end, "monitor never reached game time {t}");
            thread::sleep(Duration::from_millis(5));
        }
    }
}

impl Monitor {
    /// The left team's pass-mode scoring wait in the last message, once the monitor has
    /// caught up with game time `t`.
    pub fn pass_wait_left_at(&self, t: f64) -> Option<f64> {
        self.at_time(t);
        self.seen
            .lock()
            .unwrap()
            .state
            .game
            .pass_mode_score_wait_left
    }

    /// The foul records seen so far, once the monitor has caught up with game time `t`.
    pub fn fouls_at(&self, t: f64) -> Vec<spark_protocol::monitor::Foul> {
        self.at_time(t);
        self.seen.lock().unwrap().state.game.fouls.clone()
    }
}

/// The ball centre in a monitor's scene: the top-level transform holding the soccer ball mesh.
pub fn ball(state: &SceneState) -> Option<[f64; 3]> {
    state.scene.as_deref()?.iter().find_map(|n| {
        let NodeKind::Transform(m) = &n.kind else {
            return None;
        };
        n.children
            .iter()
            .any(|c| matches!(&c.kind, NodeKind::StaticMesh(s) if s.mesh.load.name().contains("soccerball")))
            .then(|| [m.0[12], m.0[13], m.0[14]])
    })
}

/// One sync cycle for every agent: `(syn)` (after `extra[i]` if given), then each agent's
/// next perception.
pub fn step(agents: &mut [Client], extra: &[String]) -> Vec<Perception> {
    for (i, a) in agents.iter_mut().enumerate() {
        let pre = extra.get(i).map(String::as_str).unwrap_or("");
        a.send(&format!("{pre}(syn)"));
    }
    agents.iter_mut().map(|a| a.recv()).collect()
}

/// Runs `n` cycles with nothing but `(syn)`; the perceptions of the last one.
pub fn steps(agents: &mut [Client], n: usize) -> Vec<Perception> {
    let mut last = Vec::new();
    for _ in 0..n {
        last = step(agents, &[]);
    }
    last
}

/// The GS of a perception.
pub fn gs(p: &Perception) -> &GameState {
    p.game_state().expect("every perception has GS")
}

/// The play mode of a perception's GS.
pub fn mode(p: &Perception) -> PlayMode {
    gs(p).play_mode.expect("GS has pm")
}

/// Game time of a perception's GS.
pub fn game_time(p: &Perception) -> f64 {
    gs(p).time.expect("GS has t")
}

/// Connects an agent, builds its robot and inits it while the agents already in keep the
/// sync-mode cycles going (a new robot is built in the cycle their `(syn)`s complete).
/// Returns the new agent's first perception after init (its GS announces team and number).
pub fn join(
    server: &Server,
    agents: &mut Vec<Client>,
    scene: &str,
    unum: i64,
    team: &str,
) -> Perception {
    let mut c = server.agent();
    c.send(&format!("(scene {scene})"));
    c.stream
        .set_read_timeout(Some(Duration::from_millis(50)))
        .expect("read timeout");
    // A robot is built in the cycle after its scene arrives; the first agent's cycle runs on
    // its own, later ones need the agents already in to answer.
    loop {
        if !agents.is_empty() {
            steps(agents, 1);
        }
        if c.recv_raw().is_ok() {
            break;
        }
    }
    c.stream
        .set_read_timeout(Some(RECV_TIMEOUT))
        .expect("read timeout");
    agents.push(c);
    let mut extra = vec![String::new(); agents.len()];
    if let Some(last) = extra.last_mut() {
        *last = format!("(init (unum {unum})(teamname {team}))");
    }
    step(agents, &extra)
        .pop()
        .expect("the new agent's perception")
}
