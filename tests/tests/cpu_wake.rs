//! `--train` holds the CPUs awake (Linux CPU latency QoS) where the kernel lets it, says so in
//! the startup line, and lets go when the server ends; without the preset, or with
//! `--no-hold-cpus-awake`, it makes no request.

use std::fs::OpenOptions;
use std::io::Read as _;

use spark_e2e::Server;
use spark_protocol::startup::{CPUS_HELD_AWAKE, StartupLine};

const DEVICE: &str = "/dev/cpu_dma_latency";

/// The kernel's current CPU latency bound in µs (the strictest request held), if readable.
fn latency_bound() -> Option<i32> {
    let mut bytes = [0u8; 4];
    let mut f = OpenOptions::new().read(true).open(DEVICE).ok()?;
    f.read_exact(&mut bytes).ok()?;
    Some(i32::from_ne_bytes(bytes))
}

#[test]
fn train_holds_the_cpus_awake_when_allowed_and_says_so() {
    let allowed = OpenOptions::new().write(true).open(DEVICE).is_ok();
    let held = |server: &Server| {
        StartupLine::parse(&server.startup_line)
            .expect("a startup line")
            .has_mode(CPUS_HELD_AWAKE)
    };
    let server = Server::start(&["--train"]);
    assert_eq!(
        held(&server),
        allowed,
        "startup line {:?} (device writable: {allowed})",
        server.startup_line
    );
    if allowed {
        // The request is in force while the server runs.
        assert_eq!(latency_bound(), Some(0));
    } else {
        assert!(
            server.log().contains("CPUs not held awake"),
            "the refusal is logged: {}",
            server.log()
        );
    }
    drop(server);

    for flags in [&["--train", "--no-hold-cpus-awake"][..], &["--sync"][..]] {
        let server = Server::start(flags);
        assert!(!held(&server), "{flags:?}: {:?}", server.startup_line);
        assert!(!server.log().contains("CPUs not held awake"), "{flags:?}");
    }
}
