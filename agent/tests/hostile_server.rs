//! The client against a server that misbehaves (a real socket served by the test): garbage,
//! incomplete perceptions, silence and a closed connection each give the matching error,
//! never a panic, so a worker can heal.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::time::Duration;

use spark_agent::client::ClientError;
use spark_agent::env::{Env, EnvError};
use spark_agent::train::settings::ClipSource;
use spark_agent::train::{RunSettings, ServerAddress};

/// What the fake server answers to the agent's first message.
#[derive(Clone, Copy)]
enum Answer {
    Garbage,
    NoJoints,
    Silence,
    Close,
}

fn read_frame(s: &mut TcpStream) -> Option<Vec<u8>> {
    let mut len = [0u8; 4];
    s.read_exact(&mut len).ok()?;
    let mut buf = vec![0u8; u32::from_be_bytes(len) as usize];
    s.read_exact(&mut buf).ok()?;
    Some(buf)
}

fn write_frame(s: &mut TcpStream, payload: &[u8]) {
    let _ = s.write_all(&(payload.len() as u32).to_be_bytes());
    let _ = s.write_all(payload);
}

/// Serves one agent and one trainer connection; returns the addresses.
fn serve(answer: Answer) -> ServerAddress {
    let agent = TcpListener::bind("127.0.0.1:0").unwrap();
    let monitor = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = ServerAddress {
        agent: agent.local_addr().unwrap(),
        monitor: monitor.local_addr().unwrap(),
    };
    std::thread::spawn(move || {
        let _trainer = std::thread::spawn(move || {
            let (mut t, _) = monitor.accept().unwrap();
            while read_frame(&mut t).is_some() {}
        });
        let (mut s, _) = agent.accept().unwrap();
        let _scene = read_frame(&mut s);
        match answer {
            Answer::Garbage => write_frame(&mut s, b"(time (now 0.02)(((( \xff"),
            Answer::NoJoints => {
                write_frame(&mut s, b"(time (now 0.02))(GS (t 0.00) (pm BeforeKickOff))")
            }
            Answer::Silence => {
                std::thread::sleep(Duration::from_secs(3));
                return;
            }
            Answer::Close => return,
        }
        // The init message, then the same answer for every later cycle.
        while read_frame(&mut s).is_some() {
            match answer {
                Answer::Garbage => write_frame(&mut s, b")))"),
                _ => write_frame(
                    &mut s,
                    b"(time (now 0.04))(GS (t 0.00) (pm BeforeKickOff))(GYR (n torso) (rt 0 0 0))",
                ),
            }
        }
    });
    addr
}

fn env_for(addr: ServerAddress) -> Env {
    let s = RunSettings::new(ClipSource::Handmade("wave".into()));
    let mut config = s.env_config(Some(addr));
    config.timeout = Duration::from_millis(500);
    Env::new(config, Arc::new(s.reference().unwrap()), 0)
}

#[test]
fn garbage_is_a_malformed_perception() {
    let mut env = env_for(serve(Answer::Garbage));
    let e = env.reset().unwrap_err();
    assert!(
        matches!(e, EnvError::Client(ClientError::Malformed(_))),
        "{e}"
    );
}

#[test]
fn a_perception_without_joints_is_incomplete() {
    let mut env = env_for(serve(Answer::NoJoints));
    let e = env.reset().unwrap_err();
    assert!(
        matches!(e, EnvError::Client(ClientError::Incomplete(_))),
        "{e}"
    );
}

#[test]
fn silence_is_a_timeout_and_a_close_is_closed() {
    let mut env = env_for(serve(Answer::Silence));
    let e = env.reset().unwrap_err();
    assert!(matches!(e, EnvError::Client(ClientError::Timeout)), "{e}");
    let mut env = env_for(serve(Answer::Close));
    let e = env.reset().unwrap_err();
    assert!(matches!(e, EnvError::Client(ClientError::Closed)), "{e}");
}

#[test]
fn nobody_listening_is_an_io_error() {
    let free = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = free.local_addr().unwrap().port();
    drop(free);
    let addr = SocketAddr::from(([127, 0, 0, 1], port));
    let mut env = env_for(ServerAddress {
        agent: addr,
        monitor: addr,
    });
    assert!(matches!(
        env.reset().unwrap_err(),
        EnvError::Client(ClientError::Io(_))
    ));
}
