//! Exact sync: a one-cycle `he1` command shows in the very next perception; with
//! SimSpark's timing (`--timing simspark`, `--simspark-lag`) in the one after, as in SimSpark's
//! recorded lag probe.

use spark_e2e::{Server, handshake, joint};

/// Runs the probe of `lag_probe.txt` and returns hj1 in P0, P1, P2, P3.
fn probe(flags: &[&str]) -> [f64; 4] {
    let server = Server::start(flags);
    let (mut a, _) = handshake(&server, "rsg/agent/nao/nao.rsg", 1, "Probe");
    let mut p = a.recv();
    for _ in 0..20 {
        a.send("(syn)");
        p = a.recv();
    }
    let p0 = joint(&p, "hj1");
    a.send("(he1 2)(syn)");
    let p1 = joint(&a.recv(), "hj1");
    a.send("(he1 0)(syn)");
    let p2 = joint(&a.recv(), "hj1");
    a.send("(syn)");
    let p3 = joint(&a.recv(), "hj1");
    [p0, p1, p2, p3]
}

#[test]
fn exact_sync_shows_an_action_in_the_next_perception() {
    let [p0, p1, p2, p3] = probe(&["--sync", "--no-real-time"]);
    // 2 rad/s for one 0.02 s cycle = 2.29°.
    assert!((p1 - p0 - 2.29).abs() < 0.15, "P1 hj1 {p1} (P0 {p0})");
    assert!((p2 - p1).abs() < 0.1, "stopped at P2: {p2}");
    assert!((p3 - p2).abs() < 0.1);
}

#[test]
fn simspark_lag_shows_it_one_perception_later() {
    let [p0, p1, p2, p3] = probe(&["--sync", "--no-real-time", "--simspark-lag"]);
    assert!(
        (p1 - p0).abs() < 0.1,
        "P1 unchanged in SimSpark timing: {p1} (P0 {p0})"
    );
    assert!((p2 - p0 - 2.29).abs() < 0.15, "P2 hj1 {p2}");
    assert!((p3 - p2).abs() < 0.1);
}

/// The startup line says which timing is in force: SimSpark's for a plain server (the
/// competition setting existing agents were tuned on), exact in sync mode and with --train.
#[test]
fn startup_line_names_the_timing() {
    use spark_protocol::startup::{StartupLine, TIMING_EXACT, TIMING_SIMSPARK};
    for (flags, timing) in [
        (&[][..], TIMING_SIMSPARK),
        (&["--no-real-time"][..], TIMING_SIMSPARK),
        (&["--exact"][..], TIMING_EXACT),
        (&["--sync"][..], TIMING_EXACT),
        (&["--train"][..], TIMING_EXACT),
        (&["--train", "--simspark-lag"][..], TIMING_SIMSPARK),
        (&["--sync", "--timing", "simspark"][..], TIMING_SIMSPARK),
    ] {
        let server = Server::start(flags);
        let line = StartupLine::parse(&server.startup_line).expect("startup line");
        assert!(line.has_mode(timing), "{flags:?}: {}", server.startup_line);
    }
}
