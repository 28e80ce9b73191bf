//! Recording and replay through the real binary: `--record` writes SimSpark's log format at
//! its log step; `spark-server replay` serves it back byte for byte to any number of
//! monitors; seek and step land on the right line; a full disk is reported, not fatal.

mod monitor_support;

use std::time::Duration;

use monitor_support::{
    Bot, Replay, log_lines, record_game, record_game_after, state_at, temp_path, torsos,
};
use spark_e2e::{Client, Server};
use spark_protocol::monitor::log::LogWriter;
use spark_protocol::monitor::{GameStateItem, MonitorMessage, SceneState};
use spark_protocol::trainer::Team;

/// Left 1's stops during the recorded game, one every 50 cycles.
const MOVES: [(f64, f64); 6] = [
    (-6.0, 0.0),
    (-5.0, 1.0),
    (-4.0, 2.0),
    (-3.0, 3.0),
    (-2.0, 4.0),
    (-1.0, 5.0),
];

fn recorded(name: &str) -> (std::path::PathBuf, Vec<Vec<u8>>, [[f64; 3]; 2]) {
    let path = temp_path(name);
    let truth = record_game(&path, &MOVES, 400);
    let lines = log_lines(&path);
    (path, lines, truth)
}

/// Reads `n` messages.
fn read(m: &mut Client, n: usize) -> Vec<Vec<u8>> {
    (0..n)
        .map(|i| {
            m.recv_raw()
                .unwrap_or_else(|e| panic!("replayed message {i}: {e}"))
        })
        .collect()
}

#[test]
fn the_log_is_simspark_format_at_its_step_with_the_game_in_it() {
    let (_, lines, truth) = recorded("format.log");
    // 400 cycles of 0.02 s at one line per 0.2 s, from the first robot's cycle on.
    assert!(
        (38..=42).contains(&lines.len()),
        "{} lines for 400 cycles",
        lines.len()
    );
    let mut state = SceneState::new();
    let mut full = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let m = MonitorMessage::parse_bytes(line).expect("every line is a monitor message");
        // Written exactly as parsed back (SimSpark's layout).
        assert_eq!(m.to_text().as_bytes(), line.as_slice(), "line {i}");
        if m.is_full() {
            full.push(i);
        }
        state.update(m).expect("every partial fits the full state");
    }
    assert_eq!(full.first(), Some(&0), "the log opens with a full state");
    // A full state at least every 3 s (15 lines).
    for pair in full.windows(2) {
        assert!(pair[1] - pair[0] <= 15, "full states at {full:?}");
    }
    let seen = torsos(&state);
    for ((team, unum), t) in [((Team::Left, 1), truth[0]), ((Team::Right, 2), truth[1])] {
        let (_, _, p) = seen
            .iter()
            .find(|(tm, u, _)| *tm == team && *u == unum)
            .unwrap_or_else(|| panic!("{team:?} {unum} in the last line: {seen:?}"));
        // The last line is up to 10 cycles before the end; the robots stand still by then.
        assert!(
            (p[0] - t[0]).abs() < 0.05 && (p[1] - t[1]).abs() < 0.05,
            "{team:?} {unum}: log {p:?}, truth {t:?}"
        );
    }
    assert!((truth[0][0] + 1.0).abs() < 0.1 && (truth[0][1] - 5.0).abs() < 0.1);
}

#[test]
fn replay_serves_the_recording_byte_for_byte_to_every_monitor() {
    let (path, lines, _) = recorded("replay.log");
    let mut replay = Replay::start(&path, &["--speed", "200"]);
    // A monitor reading nothing holds up nobody but itself.
    let _silent = replay.monitor();
    let mut a = replay.monitor();
    let mut b = replay.monitor();
    let got_a = read(&mut a, lines.len());
    let got_b = read(&mut b, lines.len());
    assert_eq!(
        got_a, lines,
        "monitor a: the replayed stream is the recording"
    );
    assert_eq!(
        got_b, lines,
        "monitor b: the replayed stream is the recording"
    );
    // Re-recorded by a monitor the way the server writes its log: the same bytes.
    let mut again = LogWriter::new(Vec::new());
    for raw in &got_a {
        again
            .write(&MonitorMessage::parse_bytes(raw).expect("parses"))
            .expect("write");
    }
    let original = std::fs::read(&path).unwrap();
    assert!(
        again.into_inner() == original,
        "record -> replay -> re-record gives identical bytes"
    );
    a.send("(killsim)");
    assert!(
        replay.wait_exit(Duration::from_secs(10)),
        "killsim stops it"
    );
}

#[test]
fn seek_and_step_land_on_the_right_line() {
    let (path, lines, _) = recorded("seek.log");
    let replay = Replay::start(&path, &["--paused"]);
    assert!(replay.startup_line.contains("paused"));
    let mut m = replay.monitor();
    assert_eq!(m.recv_raw().unwrap(), lines[0], "paused on the first line");

    let shown = |raw: &[u8]| {
        let mut s = SceneState::new();
        let msg = MonitorMessage::parse_bytes(raw).expect("parses");
        assert!(msg.is_full(), "a seek sends one full state");
        s.update(msg).unwrap();
        s
    };
    // Log time 3.3 s is line 16 (a line per 0.2 s).
    m.send("(seek 3.3)");
    let at = shown(&m.recv_raw().unwrap());
    let want = state_at(&lines, 16);
    assert_eq!(at.scene, want.scene, "the scene of line 16");
    assert_eq!(at.game.time, want.game.time);
    assert_ne!(
        torsos(&at),
        torsos(&state_at(&lines, 11)),
        "line 16 is not line 11"
    );
    // Forward steps send the recorded lines; back steps the moment as a full state.
    m.send("(step)");
    assert_eq!(m.recv_raw().unwrap(), lines[17]);
    m.send("(step 2)");
    assert_eq!(m.recv_raw().unwrap(), lines[18]);
    assert_eq!(m.recv_raw().unwrap(), lines[19]);
    m.send("(step -7)");
    assert_eq!(
        shown(&m.recv_raw().unwrap()).scene,
        state_at(&lines, 12).scene
    );
    m.send("(reqfullstate)");
    assert_eq!(
        shown(&m.recv_raw().unwrap()).scene,
        state_at(&lines, 12).scene
    );
    // Past the end: the last line.
    m.send("(seek 1000)");
    let last = lines.len() - 1;
    assert_eq!(
        shown(&m.recv_raw().unwrap()).scene,
        state_at(&lines, last).scene
    );
    // Bad commands are ignored, the session goes on; playing resumes from where it is.
    m.send("(seek -1)(speed 0)(step x)(kickOff Left)(((");
    m.send("(seek 0.4)(speed 500)(play)");
    let seek = m.recv_raw().unwrap();
    assert_eq!(shown(&seek).scene, state_at(&lines, 2).scene);
    let rest = read(&mut m, lines.len() - 3);
    assert_eq!(rest.as_slice(), &lines[3..], "playing on from line 3");
}

#[test]
fn seek_by_game_time_lands_on_the_first_line_at_that_time() {
    let path = temp_path("game_time.log");
    record_game_after(&path, "(playMode PlayOn)", &MOVES[..3], 300);
    let lines = log_lines(&path);
    let times: Vec<f64> = lines
        .iter()
        .map(|l| {
            let m = MonitorMessage::parse_bytes(l).unwrap();
            m.game_state
                .iter()
                .find_map(|i| match i {
                    GameStateItem::Time(t) => Some(*t),
                    _ => None,
                })
                .expect("every line has the game time")
        })
        .collect();
    let last = *times.last().unwrap();
    assert!(last > 4.0, "game time runs in PlayOn: {times:?}");
    let replay = Replay::start(&path, &["--paused"]);
    let mut m = replay.monitor();
    m.recv_raw().unwrap();
    for target in [last / 3.0, last / 2.0, last] {
        let k = times.iter().position(|&t| t >= target - 1e-9).unwrap();
        m.send(&format!("(seekTime {target})"));
        let msg = MonitorMessage::parse_bytes(&m.recv_raw().unwrap()).unwrap();
        let mut s = SceneState::new();
        s.update(msg).unwrap();
        assert_eq!(s.game.time, Some(times[k]), "seekTime {target}: line {k}");
        assert_eq!(s.scene, state_at(&lines, k).scene, "seekTime {target}");
        assert!(
            k == 0 || times[k - 1] < target,
            "the first line at that time"
        );
    }
}

#[test]
fn a_full_disk_is_reported_and_the_game_goes_on() {
    let server = Server::start(&["--sync", "--no-real-time", "--record", "/dev/full"]);
    let bot = Bot::start(&server, 0, 1, "Disk");
    bot.wait_for(100);
    let log_has_error = || server.log().contains("write failed");
    // The writer fails on its first flush, after the first line (10 cycles).
    let mut target = 200;
    while !log_has_error() {
        bot.wait_for(target);
        target += 100;
        assert!(target < 100_000, "no write error logged: {}", server.log());
    }
    let after = bot.count();
    bot.wait_for(after + 200);
    let log = server.log();
    assert!(log.contains("recording stopped, the game goes on"), "{log}");
    assert_eq!(log.matches("write failed").count(), 1, "reported once");
}
