//! The loop on the real rapier world, fed through the event channel instead of sockets.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;
use std::sync::mpsc;
use std::time::Duration;

use bytes::Bytes;
use spark_protocol::agent::{Command, Perception};

use super::{Sim, SimConfig};
use crate::net::{ClientKind, Event, Outbox};
use crate::world::{World, WorldConfig};

fn config(simspark_lag: bool) -> SimConfig {
    SimConfig {
        sync: true,
        real_time: false,
        simspark_lag,
        sync_timeout: Duration::from_secs(10),
        ground_truth: false,
        vision: Default::default(),
        rules: Default::default(),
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
    sim: Sim,
    events: mpsc::Sender<Event>,
    inbox: tokio::sync::mpsc::Receiver<Bytes>,
}

impl Rig {
    fn new(simspark_lag: bool) -> Rig {
        let (events, rx) = mpsc::channel();
        let mut sim = Sim::new(config(simspark_lag), World::new(WorldConfig::default()), rx);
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
        Perception::parse(&self.raw()).unwrap()
    }

    /// Runs cycles until a perception comes out; its bytes.
    fn raw(&mut self) -> Bytes {
        for _ in 0..3 {
            if let Ok(m) = self.inbox.try_recv() {
                return m;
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

/// 2 rad/s for one 0.02 s cycle is 2.29°; the servo reaches the commanded speed within the
/// cycle and stops within the next, so the real joint lands within a tenth of a degree or so.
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
            assert!((g - e).abs() < 0.15, "lag {lag}: {got:?}");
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
    assert_eq!(r.sim.world().robots().count(), 1);
}

#[test]
fn perception_of_a_standing_robot() {
    let mut r = Rig::new(false);
    r.send("(scene rsg/agent/nao/nao.rsg)");
    r.perception();
    // The real robot rocks by up to 1 m/s² of ACC for its first half second on the ground.
    for _ in 0..50 {
        r.send("(syn)");
        r.perception();
    }
    r.send("(syn)");
    let p = r.perception();
    assert_eq!(p.hinge_joints().count(), 22);
    let acc = p.accelerometer().expect("ACC").value;
    assert!(
        (acc[2] - 9.81).abs() < 0.1 && acc[0].abs() < 0.1 && acc[1].abs() < 0.1,
        "{acc:?}"
    );
    // Both feet carry the robot's weight (about 4.6 kg x 9.81 between them).
    let feet: Vec<f64> = p.force_resistances().map(|f| f.force[2]).collect();
    assert_eq!(feet.len(), 2, "FRP of both feet");
    assert!((feet.iter().sum::<f64>() - 45.2).abs() < 2.0, "{feet:?}");
}

/// The same command stream gives the same bytes, cycle by cycle, on the real physics.
#[test]
fn same_stream_same_bytes() {
    let run = || {
        let mut r = Rig::new(true);
        r.send("(scene rsg/agent/nao/nao.rsg)");
        let mut out = vec![r.raw()];
        r.send("(init (unum 2)(teamname T))(beam -3 1 30)(syn)");
        for i in 0..60 {
            out.push(r.raw());
            let v = 3.0 * (0.2 * f64::from(i)).sin();
            r.send(&format!("(he1 {v})(rle3 {v})(lle4 {})(rae1 {v})(syn)", -v));
        }
        out
    };
    assert_eq!(run(), run());
}

/// Perceptions sent to the rig's agent, and whether it holds up the cycle.
fn agent_state(r: &Rig) -> (u64, bool) {
    let a = r.sim.agents.values().next().expect("the agent");
    (a.perceptions, a.blocks())
}

/// An agent counts as synced without `(syn)` while fewer than five perceptions were sent to
/// it (facts §1.6): the login `(init ...)` without `(syn)` is answered, a cycle waits for an
/// answer of any kind to each of those perceptions and, without one, goes on after
/// `SYNC_FREE_WAIT` without disconnecting; from the fifth perception on only `(syn)` counts.
#[test]
fn first_perceptions_need_an_answer_but_no_syn() {
    let mut r = Rig::new(true);
    r.send("(scene rsg/agent/nao/nao.rsg)");
    r.perception();
    r.send("(init (unum 1)(teamname T))");
    for sent in 2..super::SYNC_FREE_PERCEPTIONS {
        r.perception();
        assert_eq!(
            agent_state(&r),
            (sent, true),
            "perception {sent} unanswered"
        );
        if sent == 3 {
            // Unanswered, it is waited for, then let go, not disconnected.
            let later = std::time::Instant::now() + super::SYNC_FREE_WAIT * 2;
            r.sim.expire_silent(later);
            assert_eq!(agent_state(&r), (sent, false));
            assert!(r.sim.agents.values().all(|a| !a.closed));
            continue;
        }
        r.send("(he1 0)");
        r.sim.drain();
        assert_eq!(agent_state(&r), (sent, false), "any answer releases {sent}");
    }
    r.perception();
    r.send("(he1 0)");
    r.sim.drain();
    assert_eq!(
        agent_state(&r),
        (super::SYNC_FREE_PERCEPTIONS, true),
        "it needs (syn)"
    );
    r.send("(syn)");
    r.sim.drain();
    assert_eq!(agent_state(&r), (super::SYNC_FREE_PERCEPTIONS, false));
    assert!(r.sim.stats().sync_timeouts == 0);
}
