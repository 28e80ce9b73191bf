//! The loop against the kinematic world, without sockets.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;
use std::sync::mpsc;
use std::time::Duration;

use bytes::Bytes;
use spark_protocol::agent::{Command, Perception};

use super::kinematic::KinematicWorld;
use super::{Sim, SimConfig};
use crate::net::{ClientKind, Event, Outbox};

fn config(simspark_lag: bool) -> SimConfig {
    SimConfig {
        sync: true,
        real_time: false,
        simspark_lag,
        sync_timeout: Duration::from_secs(10),
        ground_truth: false,
    }
}

fn commands(text: &str) -> Vec<Command> {
    Command::parse_message(text.as_bytes())
        .unwrap()
        .into_iter()
        .map(Result::unwrap)
        .collect()
}

struct Rig {
    sim: Sim<KinematicWorld>,
    events: mpsc::Sender<Event>,
    inbox: tokio::sync::mpsc::Receiver<Bytes>,
}

impl Rig {
    fn new(simspark_lag: bool) -> Rig {
        let (events, rx) = mpsc::channel();
        let mut sim = Sim::new(config(simspark_lag), KinematicWorld::new(), rx);
        sim.models.preload_naos();
        let (tx, inbox) = tokio::sync::mpsc::channel(16);
        let peer: SocketAddr = "127.0.0.1:1".parse().unwrap();
        events
            .send(Event::Connected {
                client: 1,
                kind: ClientKind::Agent,
                peer,
                outbox: Outbox::new(tx, Arc::new(AtomicUsize::new(0))),
            })
            .unwrap();
        Rig { sim, events, inbox }
    }

    fn send(&self, text: &str) {
        self.events
            .send(Event::Agent {
                client: 1,
                commands: commands(text),
            })
            .unwrap();
    }

    /// Runs cycles until a perception comes out.
    fn perception(&mut self) -> Perception {
        for _ in 0..3 {
            if let Ok(m) = self.inbox.try_recv() {
                return Perception::parse(&m).unwrap();
            }
            assert!(self.sim.cycle());
        }
        panic!("no perception")
    }

    fn hj1_after(&mut self, reply: &str) -> f64 {
        self.send(reply);
        self.perception().joint_angle("hj1").unwrap()
    }
}

#[test]
fn exact_and_lagged_timing() {
    for (lag, expect) in [(false, [2.29, 2.29, 2.29]), (true, [0.0, 2.29, 2.29])] {
        let mut r = Rig::new(lag);
        r.send("(scene rsg/agent/nao/nao.rsg)");
        r.perception();
        let got = [
            r.hj1_after("(he1 2)(syn)"),
            r.hj1_after("(he1 0)(syn)"),
            r.hj1_after("(syn)"),
        ];
        for (g, e) in got.iter().zip(expect) {
            assert!((g - e).abs() < 0.01, "lag {lag}: {got:?}");
        }
    }
}

#[test]
fn gs_announces_once_and_second_scene_is_ignored() {
    let mut r = Rig::new(false);
    r.send("(scene rsg/agent/nao/nao.rsg)(init (unum 4)(teamname T))");
    let p = r.perception();
    assert_eq!(p.game_state().unwrap().unum, Some(4));
    r.send("(scene rsg/agent/nao/nao_hetero.rsg 4)(syn)");
    let p = r.perception();
    assert_eq!(p.game_state().unwrap().unum, None);
    assert_eq!(p.hinge_joints().count(), 22);
    assert_eq!(r.sim.world().robot_count(), 1);
}
