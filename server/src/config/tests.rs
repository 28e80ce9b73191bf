//! Tests of the settings: defaults, the file, the preset and the flags.

use std::path::{Path, PathBuf};

use clap::Parser as _;

use super::*;

fn parse(args: &[&str]) -> Config {
    let cli = Cli::try_parse_from(std::iter::once("spark-server").chain(args.iter().copied()))
        .expect("flags parse");
    cli.flags.resolve().expect("config resolves")
}

/// A config file path in a fresh scratch folder of its own (`tag` keeps tests apart); the
/// folder is removed by [`remove_scratch`].
fn scratch_file(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("spark-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join("server.toml")
}

/// Each of `values` for `--flag` parses but is refused as invalid.
fn assert_refused(flag: &str, values: &[&str]) {
    for bad in values {
        let arg = format!("--{flag}={bad}");
        let cli = Cli::try_parse_from(["spark-server", arg.as_str()]).unwrap();
        assert!(
            matches!(cli.flags.resolve(), Err(ConfigError::Invalid { .. })),
            "--{flag} {bad}"
        );
    }
}

fn remove_scratch(file: &Path) {
    if let Some(dir) = file.parent() {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn defaults_match_simspark() {
    let c = parse(&[]);
    assert_eq!(c, Config::default());
    assert_eq!((c.agent_port, c.monitor_port), (3100, 3200));
    assert!(!c.sync && c.real_time && c.timing == Timing::SimSpark);
    assert_eq!(c.sync_timeout, Duration::from_secs(10));
    assert_eq!(c.mode_description(), "no sync, real time, simspark timing");
    assert!(c.world_config().acc_lag);
}

#[test]
fn train_preset_and_explicit_flags() {
    assert!(!parse(&[]).hold_cpus_awake);
    let c = parse(&["--train"]);
    assert!(c.sync && !c.real_time && c.hold_cpus_awake);
    assert!(!parse(&["--train", "--no-hold-cpus-awake"]).hold_cpus_awake);
    assert!(parse(&["--hold-cpus-awake"]).hold_cpus_awake);
    let c = parse(&["--train", "--real-time", "--simspark-lag"]);
    assert!(c.sync && c.real_time && c.timing == Timing::SimSpark);
    assert_eq!(c.mode_description(), "sync, real time, simspark timing");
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
    let path = scratch_file("config");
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
    remove_scratch(&path);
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
    assert_refused("record-step", &["0", "-1", "0.03", "nan"]);
}

#[test]
fn rules_from_the_file_under_the_rule_flags() {
    let path = scratch_file("rules");
    let p = path.to_str().unwrap();
    std::fs::write(
        &path,
        "[rules]\nhalf-time = 60\nuse-charging = false\nmax-robot-type-count = 11\n",
    )
    .unwrap();
    let c = parse(&["--config", p]);
    assert_eq!(c.rules.half_time, 60.0);
    assert!(!c.rules.use_charging);
    assert_eq!(c.rules.max_robot_type_count, 11);
    assert_eq!(
        c.rules.goal_pause_time, 3.0,
        "unset keys keep SimSpark's value"
    );
    assert_eq!(parse(&[]).rules, crate::game::Rules::default());
    let c = parse(&[
        "--config",
        p,
        "--half-time",
        "120",
        "--single-half",
        "--automatic-kick-off",
        "--wait-before-kick-off",
        "0.5",
    ]);
    assert_eq!(c.rules.half_time, 120.0);
    assert!(c.rules.single_half_time && c.rules.automatic_kick_off);
    assert_eq!(c.rules.wait_before_kick_off, 0.5);
    assert!(!c.rules.use_charging, "the file's other keys stay");

    // Geometry is not a rule setting; nonsense values are refused by name.
    for (text, name) in [
        ("[rules]\nfield-length = 40\n", None),
        ("[rules]\nhalf-time = 0\n", Some("half-time")),
        ("[rules]\ndrop-ball-time = -1\n", Some("drop-ball-time")),
        (
            "[rules]\nmax-robot-type-count = 12\n",
            Some("robot type limits"),
        ),
    ] {
        std::fs::write(&path, text).unwrap();
        let cli = Cli::try_parse_from(["spark-server", "--config", p]).unwrap();
        match (cli.flags.resolve(), name) {
            (Err(ConfigError::Toml { .. }), None) => {}
            (Err(ConfigError::Invalid { name: got, .. }), Some(want)) => assert_eq!(got, want),
            (other, _) => panic!("{text:?}: {other:?}"),
        }
    }
    let cli = Cli::try_parse_from(["spark-server", "--half-time", "nan"]).unwrap();
    assert!(matches!(
        cli.flags.resolve(),
        Err(ConfigError::Invalid {
            name: "half-time",
            ..
        })
    ));
    remove_scratch(&path);
}

#[test]
fn spawn_and_auto_disable() {
    use crate::world::Spawn;
    let c = parse(&[]);
    assert_eq!((c.spawn, c.auto_disable), (Spawn::Standing, true));
    let c = parse(&["--spawn", "simspark", "--auto-disable", "off"]);
    assert_eq!((c.spawn, c.auto_disable), (Spawn::Simspark, false));
    let w = c.world_config();
    assert_eq!((w.spawn, w.auto_disable), (Spawn::Simspark, false));
    assert!(Cli::try_parse_from(["spark-server", "--spawn", "air"]).is_err());
    let path = scratch_file("spawn");
    let p = path.to_str().unwrap();
    std::fs::write(&path, "spawn = \"simspark\"\nauto-disable = false\n").unwrap();
    let c = parse(&["--config", p]);
    assert_eq!((c.spawn, c.auto_disable), (Spawn::Simspark, false));
    std::fs::write(&path, "spawn = \"air\"\n").unwrap();
    let cli = Cli::try_parse_from(["spark-server", "--config", p]).unwrap();
    assert!(matches!(cli.flags.resolve(), Err(ConfigError::Toml { .. })));
    remove_scratch(&path);
}

/// Every key of the file and every flag reaches its setting: each set to a value unlike the
/// default, the file's and the command line's resolve to the same configuration.
#[test]
fn every_file_key_and_flag_reaches_the_config() {
    let path = scratch_file("config-all");
    std::fs::write(
        &path,
        "bind = \"127.0.0.2\"\nagent-port = 4101\nmonitor-port = 4201\nsync = true\n\
         real-time = false\ntiming = \"exact\"\nsync-timeout = 3.5\nsend-queue = 7\n\
         max-frame-len = 9999\nground-truth = true\nnet-threads = 3\nvision-noise = false\n\
         seed = 77\nmonitor-bind = \"127.0.0.3\"\ntrainer = false\nrecord = \"g.log\"\n\
         record-step = 0.4\nsubsteps = 2\nspawn = \"simspark\"\nauto-disable = false\n\
         hold-cpus-awake = true\n",
    )
    .unwrap();
    let from_file = parse(&["--config", path.to_str().unwrap()]);
    let from_flags = parse(&[
        "--bind",
        "127.0.0.2",
        "--agent-port",
        "4101",
        "--monitor-port",
        "4201",
        "--sync",
        "--no-real-time",
        "--timing",
        "exact",
        "--sync-timeout",
        "3.5",
        "--send-queue",
        "7",
        "--max-frame-len",
        "9999",
        "--ground-truth",
        "--net-threads",
        "3",
        "--vision-noise",
        "off",
        "--seed",
        "77",
        "--monitor-bind",
        "127.0.0.3",
        "--no-trainer",
        "--record",
        "g.log",
        "--record-step",
        "0.4",
        "--substeps",
        "2",
        "--spawn",
        "simspark",
        "--auto-disable",
        "off",
        "--hold-cpus-awake",
    ]);
    assert_eq!(from_file, from_flags);
    let d = Config::default();
    let differs = [
        from_file.bind != d.bind,
        from_file.agent_port != d.agent_port,
        from_file.monitor_port != d.monitor_port,
        from_file.sync != d.sync,
        from_file.real_time != d.real_time,
        from_file.timing != d.timing,
        from_file.sync_timeout != d.sync_timeout,
        from_file.send_queue != d.send_queue,
        from_file.max_frame_len != d.max_frame_len,
        from_file.ground_truth != d.ground_truth,
        from_file.net_threads != d.net_threads,
        from_file.vision_noise != d.vision_noise,
        from_file.seed != d.seed,
        from_file.monitor_bind != d.monitor_bind,
        from_file.trainer != d.trainer,
        from_file.record != d.record,
        from_file.record_step != d.record_step,
        from_file.substeps != d.substeps,
        from_file.spawn != d.spawn,
        from_file.auto_disable != d.auto_disable,
        from_file.hold_cpus_awake != d.hold_cpus_awake,
    ];
    let unchanged: Vec<usize> = (0..differs.len()).filter(|&i| !differs[i]).collect();
    assert!(
        unchanged.is_empty(),
        "settings left at their default: {unchanged:?}"
    );
    remove_scratch(&path);
}

#[test]
fn timing_defaults_and_flags() {
    // Unchanged agents meet SimSpark's timing without sync (the competition setting); sync
    // mode and --train are exact unless asked otherwise.
    for (args, timing) in [
        (&[][..], Timing::SimSpark),
        (&["--no-real-time"][..], Timing::SimSpark),
        (&["--sync"][..], Timing::Exact),
        (&["--train"][..], Timing::Exact),
        (&["--exact"][..], Timing::Exact),
        (&["--timing", "exact"][..], Timing::Exact),
        (&["--train", "--simspark-lag"][..], Timing::SimSpark),
        (&["--sync", "--timing", "simspark"][..], Timing::SimSpark),
    ] {
        let c = parse(args);
        assert_eq!(c.timing, timing, "{args:?}");
        assert_eq!(
            c.world_config().acc_lag,
            timing == Timing::SimSpark,
            "{args:?}"
        );
        assert_eq!(
            crate::sim::SimConfig::from(&c).simspark_lag,
            timing.lags_actions()
        );
        assert!(
            c.mode_description().ends_with(timing.mode_word()),
            "{args:?}"
        );
    }
    for bad in [
        &["--exact", "--simspark-lag"][..],
        &["--exact", "--timing", "simspark"][..],
        &["--timing", "late"][..],
    ] {
        let argv = std::iter::once("spark-server").chain(bad.iter().copied());
        assert!(Cli::try_parse_from(argv).is_err(), "{bad:?}");
    }
    let path = scratch_file("timing");
    let p = path.to_str().unwrap();
    for (text, flags, timing) in [
        (
            "simspark-lag = true\nsync = true\n",
            &[][..],
            Timing::SimSpark,
        ),
        ("timing = \"exact\"\n", &[][..], Timing::Exact),
        (
            "timing = \"simspark\"\ntrain = true\n",
            &[][..],
            Timing::SimSpark,
        ),
        ("timing = \"simspark\"\n", &["--exact"][..], Timing::Exact),
        ("train = true\n", &[][..], Timing::Exact),
    ] {
        std::fs::write(&path, text).unwrap();
        let mut args = vec!["--config", p];
        args.extend_from_slice(flags);
        assert_eq!(parse(&args).timing, timing, "{text:?} {flags:?}");
    }
    std::fs::write(&path, "timing = \"exact\"\nsimspark-lag = true\n").unwrap();
    let cli = Cli::try_parse_from(["spark-server", "--config", p]).unwrap();
    assert!(matches!(
        cli.flags.resolve(),
        Err(ConfigError::Invalid { name: "timing", .. })
    ));
    remove_scratch(&path);
}

#[test]
fn joint_fmax_is_a_hidden_checked_override() {
    assert_eq!(parse(&[]).world_config().fmax_override, None);
    let c = parse(&["--joint-fmax", "5"]);
    assert_eq!(c.world_config().fmax_override, Some(5.0));
    assert!(c.mode_description().contains("joint fmax 5 N·m"));
    assert_refused("joint-fmax", &["0", "-2", "nan", "inf"]);
}
