//! Tests of the settings: defaults, the file, the preset and the flags.

use super::*;

fn parse(args: &[&str]) -> Config {
    let cli = Cli::try_parse_from(std::iter::once("spark-server").chain(args.iter().copied()))
        .expect("flags parse");
    cli.flags.resolve().expect("config resolves")
}

#[test]
fn defaults_match_simspark() {
    let c = parse(&[]);
    assert_eq!(c, Config::default());
    assert_eq!((c.agent_port, c.monitor_port), (3100, 3200));
    assert!(!c.sync && c.real_time && !c.simspark_lag);
    assert_eq!(c.sync_timeout, Duration::from_secs(10));
    assert_eq!(c.mode_description(), "no sync, real time");
}

#[test]
fn train_preset_and_explicit_flags() {
    let c = parse(&["--train"]);
    assert!(c.sync && !c.real_time);
    let c = parse(&["--train", "--real-time", "--simspark-lag"]);
    assert!(c.sync && c.real_time && c.simspark_lag);
    assert_eq!(c.mode_description(), "sync, real time, simspark lag");
    let c = parse(&[
        "--sync",
        "--no-real-time",
        "--agent-port",
        "0",
        "--sync-timeout",
        "0.5",
    ]);
    assert_eq!(c.agent_port, 0);
    assert_eq!(c.sync_timeout, Duration::from_millis(500));
}

#[test]
fn vision_noise_and_seed() {
    let c = parse(&[]);
    assert!(c.vision_noise && c.seed == 0);
    let c = parse(&["--vision-noise", "off", "--seed", "42"]);
    assert!(!c.vision_noise && c.seed == 42);
    assert!(parse(&["--vision-noise", "on"]).vision_noise);
    let bad = Cli::try_parse_from(["spark-server", "--vision-noise", "maybe"]);
    assert!(bad.is_err());
}

#[test]
fn config_file_under_flags() {
    let dir = std::env::temp_dir().join(format!("spark-config-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("server.toml");
    std::fs::write(
        &path,
        "train = true\nagent-port = 4100\nsync-timeout = 2.5\n",
    )
    .unwrap();
    let p = path.to_str().unwrap();
    let c = parse(&["--config", p]);
    assert!(c.sync && !c.real_time);
    assert_eq!(c.agent_port, 4100);
    assert_eq!(c.sync_timeout, Duration::from_millis(2500));
    let c = parse(&["--config", p, "--agent-port", "5100", "--no-sync"]);
    assert_eq!(c.agent_port, 5100);
    assert!(!c.sync);

    std::fs::write(&path, "agent_prot = 1\n").unwrap();
    let cli = Cli::try_parse_from(["spark-server", "--config", p]).unwrap();
    assert!(matches!(cli.flags.resolve(), Err(ConfigError::Toml { .. })));
    std::fs::write(&path, "sync-timeout = -1\n").unwrap();
    let cli = Cli::try_parse_from(["spark-server", "--config", p]).unwrap();
    assert!(matches!(
        cli.flags.resolve(),
        Err(ConfigError::Invalid { .. })
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn monitor_bind_trainer_and_record() {
    let c = parse(&[]);
    assert!(c.trainer && c.record.is_none() && c.monitor_bind.is_none());
    assert_eq!(c.record_interval(), 10);
    let c = parse(&[
        "--bind",
        "0.0.0.0",
        "--monitor-bind",
        "127.0.0.1",
        "--no-trainer",
        "--record",
        "game.log",
        "--record-step",
        "0.04",
    ]);
    assert_eq!(c.monitor_addr().ip(), IpAddr::V4(Ipv4Addr::LOCALHOST));
    assert_eq!(c.agent_addr().ip(), IpAddr::V4(Ipv4Addr::UNSPECIFIED));
    assert!(!c.trainer);
    assert_eq!(c.record.as_deref(), Some(Path::new("game.log")));
    assert_eq!(c.record_interval(), 2);
    assert!(
        c.mode_description()
            .ends_with("no trainer, recording to game.log")
    );
    for bad in ["0", "-1", "0.03", "nan"] {
        let arg = format!("--record-step={bad}");
        let cli = Cli::try_parse_from(["spark-server", arg.as_str()]).unwrap();
        assert!(
            matches!(cli.flags.resolve(), Err(ConfigError::Invalid { .. })),
            "{bad}"
        );
    }
}
