//! The monitor port's scene stream through the real binary: a monitor rebuilds the scene by
//! position as RoboViz does and finds every robot, with its team, number and torso where the
//! server's ground truth says, while agents connect, init, move and leave.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::Duration;

use spark_e2e::{Client, Server, handshake, mypos};
use spark_protocol::monitor::SceneState;
use spark_protocol::trainer::Team;

const FLAGS: &[&str] = &["--sync", "--no-real-time", "--ground-truth"];

/// What a watching monitor has seen.
#[derive(Default)]
struct Watched {
    /// The monitor's socket, for sending it `(reqfullstate)`.
    writer: Option<Client>,
    state: SceneState,
    full: usize,
    partial: usize,
    errors: Vec<String>,
    bytes_full: usize,
    bytes_partial: usize,
}

/// A monitor reading every message in a thread, applying each to its scene.
fn watch(m: Client) -> Arc<Mutex<Watched>> {
    let writer = m.stream.try_clone().ok().map(|stream| Client { stream });
    let seen = Arc::new(Mutex::new(Watched {
        writer,
        ..Watched::default()
    }));
    let out = Arc::clone(&seen);
    spark_e2e::read_monitor(m, move |raw, parsed| {
        let mut w = out.lock().unwrap();
        match parsed {
            Ok(msg) => {
                if msg.is_full() {
                    w.full += 1;
                    w.bytes_full = raw.len();
                } else {
                    w.partial += 1;
                    w.bytes_partial = raw.len();
                }
                if let Err(e) = w.state.update(msg) {
                    w.errors.push(e.to_string());
                }
            }
            Err(e) => w.errors.push(format!("parse: {e}")),
        }
    });
    seen
}

/// Robots the RoboViz way, with the world position of each one's torso (the first transform
/// under its top-level node).
fn torsos(state: &SceneState) -> Vec<(Team, i64, [f64; 3])> {
    let scene = state.scene.as_deref().unwrap_or(&[]);
    state
        .robots()
        .iter()
        .filter_map(|r| {
            let top = scene.get(r.index)?;
            let torso = top.children.first()?;
            let world = *top.transform()? * *torso.transform()?;
            Some((r.team, r.unum, world.position()))
        })
        .collect()
}

/// An agent answering every perception with `(syn)` unless paused; keeps the last ground
/// truth.
struct Bot {
    team: Team,
    unum: i64,
    last: Arc<Mutex<Option<[f64; 3]>>>,
    stop: Arc<AtomicBool>,
    handle: Option<thread::JoinHandle<()>>,
}

fn bot(server: &Server, kind: u32, unum: i64, team: &str, paused: Arc<AtomicBool>) -> Bot {
    let scene = format!("rsg/agent/nao/nao_hetero.rsg {kind}");
    let (mut a, _) = handshake(server, &scene, unum as u32, team);
    let last = Arc::new(Mutex::new(None));
    let stop = Arc::new(AtomicBool::new(false));
    let (l, s) = (Arc::clone(&last), Arc::clone(&stop));
    let handle = thread::spawn(move || {
        while !s.load(Ordering::Relaxed) {
            let Ok(raw) = a.recv_raw() else { return };
            if let Ok(p) = spark_protocol::agent::Perception::parse(&raw) {
                *l.lock().unwrap() = mypos(&p);
            }
            while paused.load(Ordering::Relaxed) && !s.load(Ordering::Relaxed) {
                thread::sleep(Duration::from_millis(2));
            }
            if a.try_send(b"(syn)").is_err() {
                return;
            }
        }
    });
    Bot {
        team: if team == "Left" || unum > 0 && team.ends_with('A') {
            Team::Left
        } else {
            Team::Right
        },
        unum,
        last,
        stop,
        handle: Some(handle),
    }
}

impl Bot {
    fn leave(mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// Checks the scene positions first as partial updates left them, then after a requested
/// full state.
fn check(
    paused: &AtomicBool,
    trainer: &mut Client,
    bots: &[&Bot],
    monitors: &[&Arc<Mutex<Watched>>],
) {
    // SimSpark's rule resends a transform only once an element moved by more than 0.005, so
    // a robot creeping after a move can be up to 5 mm behind in the partial updates.
    compare(paused, bots, monitors, 0.0051);
    let _ = trainer;
    for m in monitors {
        if let Some(w) = m.lock().unwrap().writer.as_mut() {
            w.send("(reqfullstate)");
        }
    }
    run(paused, 60);
    compare(paused, bots, monitors, 1e-3);
}

/// Pauses the agents (the sync server stops), lets the monitors catch up, and checks that
/// each monitor sees exactly `bots`, each torso within `tolerance` of the ground truth.
fn compare(paused: &AtomicBool, bots: &[&Bot], monitors: &[&Arc<Mutex<Watched>>], tolerance: f64) {
    paused.store(true, Ordering::Relaxed);
    thread::sleep(Duration::from_millis(400));
    for m in monitors {
        let w = m.lock().unwrap();
        assert!(w.errors.is_empty(), "monitor errors: {:?}", w.errors);
        let seen = torsos(&w.state);
        assert_eq!(seen.len(), bots.len(), "robots seen: {seen:?}");
        for b in bots {
            let truth = b.last.lock().unwrap().expect("ground truth");
            let (_, _, p) = seen
                .iter()
                .find(|(t, u, _)| *t == b.team && *u == b.unum)
                .unwrap_or_else(|| panic!("robot {:?} {} not found in {seen:?}", b.team, b.unum));
            let d = (0..3).map(|i| (p[i] - truth[i]).abs()).fold(0.0, f64::max);
            assert!(
                d < tolerance,
                "{:?} {}: monitor {p:?}, truth {truth:?}",
                b.team,
                b.unum
            );
        }
    }
    paused.store(false, Ordering::Relaxed);
}

fn run(paused: &AtomicBool, ms: u64) {
    paused.store(false, Ordering::Relaxed);
    thread::sleep(Duration::from_millis(ms));
}

#[test]
fn monitors_rebuild_the_scene_and_find_every_robot() {
    let server = Server::start(FLAGS);
    let early = watch(server.monitor());
    // A monitor sending garbage and one reading nothing must not stop anyone.
    let mut garbage = server.monitor();
    let _silent = server.monitor();
    let paused = Arc::new(AtomicBool::new(false));
    let mut trainer = server.monitor();

    let a = bot(&server, 0, 1, "TeamA", Arc::clone(&paused));
    let b = bot(&server, 4, 7, "TeamB", Arc::clone(&paused));
    run(&paused, 300);
    let _ = garbage.send_raw(b"\x00\x00\x00\x05(((((");
    let _ = garbage.try_send(b"(nonsense 1 2)(agent (team Left)");
    let c = bot(&server, 2, 3, "TeamA", Arc::clone(&paused));
    run(&paused, 500);
    check(&paused, &mut trainer, &[&a, &b, &c], &[&early]);

    trainer.send("(agent (team Right) (unum 7) (move 4 2 0.4 30))");
    trainer.send("(agent (team Left) (unum 3) (move -3 -4 0.4 -90))");
    run(&paused, 800);
    check(&paused, &mut trainer, &[&a, &b, &c], &[&early]);

    let late = watch(server.monitor());
    run(&paused, 300);
    check(&paused, &mut trainer, &[&a, &b, &c], &[&early, &late]);

    c.leave();
    run(&paused, 500);
    check(&paused, &mut trainer, &[&a, &b], &[&early, &late]);

    let w = early.lock().unwrap();
    assert!(w.full >= 5, "full states: {}", w.full);
    assert!(w.partial > 20, "partial updates: {}", w.partial);
    eprintln!(
        "early monitor: {} full states ({} B last), {} partial updates ({} B last)",
        w.full, w.bytes_full, w.partial, w.bytes_partial
    );
    drop(w);
    a.leave();
    b.leave();
}
