//! Where a flag may stand on the command line. The network flags of the server a subcommand
//! runs (ports, bind addresses, network limits) go before or after that subcommand, the log
//! level anywhere; a server flag with a subcommand that has no use for it is an error naming
//! the flags it does take, never silently ignored.

use std::ffi::OsString;

use clap::error::ErrorKind;
use clap::parser::ValueSource;
use clap::{ArgMatches, Args, CommandFactory, FromArgMatches};
use tracing_subscriber::EnvFilter;

use super::flags::{Cli, Flags};

/// The server flags (clap ids) each subcommand takes: those of the server it runs. A
/// subcommand not listed takes none of them, so a new one is safe until it opts in here.
const SUBCOMMAND_FLAGS: &[(&str, &[&str])] = &[
    (
        "bench",
        &[
            "bind",
            "agent_port",
            "monitor_port",
            "monitor_bind",
            "max_frame_len",
            "send_queue",
            "net_threads",
        ],
    ),
    (
        "replay",
        &[
            "config",
            "bind",
            "monitor_port",
            "monitor_bind",
            "max_frame_len",
            "net_threads",
            "no_trainer",
        ],
    ),
];

/// The log level, on every subcommand.
#[derive(Debug, Clone, Default, Args)]
pub struct LogFlags {
    /// What to log on stderr: error, warn, info, debug, trace, or a filter such as
    /// `warn,spark_server::net=debug` [default: $RUST_LOG, else info].
    #[arg(long, global = true, value_name = "FILTER")]
    pub log_level: Option<String>,
}

impl LogFlags {
    /// The filter: `--log-level`, else `RUST_LOG`, else `info`.
    pub fn filter(&self) -> Result<EnvFilter, String> {
        match &self.log_level {
            Some(level) => {
                EnvFilter::try_new(level).map_err(|e| format!("invalid --log-level {level:?}: {e}"))
            }
            None => {
                Ok(EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info")))
            }
        }
    }
}

/// The server flags `subcommand` takes.
pub fn subcommand_flags(subcommand: &str) -> &'static [&'static str] {
    SUBCOMMAND_FLAGS
        .iter()
        .find(|(name, _)| *name == subcommand)
        .map_or(&[], |(_, ids)| ids)
}

impl Cli {
    /// The command clap parses: [`Cli`] with every server flag also on each subcommand
    /// (unless it has a flag of that name itself), shown in its help only if it takes it, so
    /// a flag is accepted on either side of the subcommand name and judged by
    /// [`Cli::try_parse_args`].
    pub fn command_line() -> clap::Command {
        let flags: Vec<clap::Arg> = server_flags().get_arguments().cloned().collect();
        let mut cmd = Cli::command();
        let names: Vec<String> = cmd
            .get_subcommands()
            .map(|c| c.get_name().to_string())
            .collect();
        for name in names {
            let takes = subcommand_flags(&name);
            cmd = cmd.mut_subcommand(&name, |mut sub| {
                for flag in &flags {
                    let clash = sub.get_arguments().any(|a| {
                        a.get_id() == flag.get_id()
                            || (a.get_long().is_some() && a.get_long() == flag.get_long())
                    });
                    if !clash {
                        let shown = takes.contains(&flag.get_id().as_str());
                        sub = sub.arg(flag.clone().hide(!shown));
                    }
                }
                sub
            });
        }
        cmd
    }

    /// Parses the process's arguments, or prints clap's message and exits (status 2, 0 for
    /// `--help`).
    pub fn parse_command_line() -> Cli {
        Cli::try_parse_args(std::env::args_os()).unwrap_or_else(|e| e.exit())
    }

    /// Parses `args` (the program name first). The server flags given after a subcommand
    /// count as if given before it (later ones win); one the subcommand does not take is an
    /// error, wherever it stands.
    pub fn try_parse_args<I, T>(args: I) -> Result<Cli, clap::Error>
    where
        I: IntoIterator<Item = T>,
        T: Into<OsString> + Clone,
    {
        let mut cmd = Cli::command_line();
        let matches = cmd.try_get_matches_from_mut(args)?;
        let mut cli = Cli::from_arg_matches(&matches).map_err(|e| e.format(&mut cmd))?;
        let Some((name, sub)) = matches.subcommand() else {
            return Ok(cli);
        };
        let takes = subcommand_flags(name);
        // The subcommand's own flags that share a server flag's name are its own.
        let own: Vec<String> = Cli::command()
            .find_subcommand(name)
            .map(|c| c.get_arguments().map(|a| a.get_id().to_string()).collect())
            .unwrap_or_default();
        let after: Vec<clap::Arg> = given(sub)
            .into_iter()
            .filter(|a| !own.iter().any(|o| o == a.get_id().as_str()))
            .collect();
        let unused = given(&matches)
            .into_iter()
            .chain(after.iter().cloned())
            .find(|a| !takes.contains(&a.get_id().as_str()));
        if let Some(flag) = unused {
            let listed: Vec<String> = takes
                .iter()
                .map(|id| format!("--{}", id.replace('_', "-")))
                .collect();
            let listed = if listed.is_empty() {
                "none of the server's flags".to_string()
            } else {
                listed.join(", ")
            };
            let flag = flag.get_long().unwrap_or_default();
            return Err(cmd.error(
                ErrorKind::ArgumentConflict,
                format!("--{flag} has no effect on `spark-server {name}` (it takes {listed})"),
            ));
        }
        if !after.is_empty() {
            // The flags from both sides, written out again in order and read once more.
            let mut words: Vec<OsString> = vec!["spark-server".into()];
            words.extend(written(&matches, &given(&matches)));
            words.extend(written(sub, &after));
            let mut again = server_flags().args_override_self(true);
            let m = again.try_get_matches_from_mut(words)?;
            cli.flags = Flags::from_arg_matches(&m).map_err(|e| e.format(&mut again))?;
        }
        Ok(cli)
    }
}

/// The server's flags alone.
fn server_flags() -> clap::Command {
    Flags::augment_args(clap::Command::new("spark-server"))
}

/// The server flags given on the command line at the level of `m`.
fn given(m: &ArgMatches) -> Vec<clap::Arg> {
    server_flags()
        .get_arguments()
        .filter(|a| {
            m.try_contains_id(a.get_id().as_str()).unwrap_or(false)
                && m.value_source(a.get_id().as_str()) == Some(ValueSource::CommandLine)
        })
        .cloned()
        .collect()
}

/// The flags `args` given at the level of `m`, as command-line words (`--bind=ADDR`,
/// `--sync`).
fn written(m: &ArgMatches, args: &[clap::Arg]) -> Vec<OsString> {
    let mut words = Vec::new();
    for a in args {
        let long = format!("--{}", a.get_long().unwrap_or_default());
        let id = a.get_id().as_str();
        match a.get_action() {
            clap::ArgAction::SetTrue | clap::ArgAction::SetFalse => words.push(long.into()),
            _ => {
                for raw in m.get_raw(id).into_iter().flatten() {
                    let mut w = OsString::from(format!("{long}="));
                    w.push(raw);
                    words.push(w);
                }
            }
        }
    }
    words
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::CliCommand;

    fn parse(args: &str) -> Result<Cli, clap::Error> {
        Cli::try_parse_args(std::iter::once("spark-server").chain(args.split_whitespace()))
    }

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command_line().debug_assert();
        let flags: Vec<String> = Flags::augment_args(clap::Command::new("f"))
            .get_arguments()
            .map(|a| a.get_id().to_string())
            .collect();
        for (name, ids) in SUBCOMMAND_FLAGS {
            assert!(Cli::command().find_subcommand(name).is_some(), "{name}");
            for id in *ids {
                assert!(flags.iter().any(|f| f == id), "{name}: no server flag {id}");
            }
        }
    }

    #[test]
    fn network_flags_go_before_or_after_a_serving_subcommand() {
        for args in [
            "replay game.log --monitor-port 3300 --bind 127.0.0.1",
            "--monitor-port 3300 replay game.log --bind 127.0.0.1",
            "--bind 127.0.0.1 --monitor-port 3300 replay game.log",
        ] {
            let cli = parse(args).unwrap_or_else(|e| panic!("{args}: {e}"));
            assert_eq!(cli.flags.monitor_port, Some(3300), "{args}");
            assert!(cli.flags.bind.is_some(), "{args}");
            assert!(matches!(cli.command, Some(CliCommand::Replay(_))), "{args}");
        }
        // Both sides at once; after the subcommand wins.
        let cli = parse("--no-trainer --monitor-port 1 replay g.log --monitor-port 2").unwrap();
        assert_eq!(cli.flags.monitor_port, Some(2));
        assert!(cli.flags.no_trainer);
        let cli = parse("--bind ::1 replay g.log --no-trainer").unwrap();
        assert!(cli.flags.no_trainer && cli.flags.bind.is_some_and(|b| b.is_ipv6()));
        let cli = parse("bench --agents 1 --agent-port 3301 --net-threads 1").unwrap();
        assert_eq!(cli.flags.agent_port, Some(3301));
        assert_eq!(cli.flags.net_threads, Some(1));
        // bench's own --real-time is the bench's, not the server's.
        let cli = parse("bench --real-time").unwrap();
        assert!(matches!(cli.command, Some(CliCommand::Bench(b)) if b.real_time));
        assert!(!cli.flags.real_time);
    }

    #[test]
    fn the_log_level_goes_anywhere() {
        for args in [
            "--log-level warn snapshot g.log --out f.png",
            "snapshot g.log --log-level warn --out f.png",
            "--log-level warn",
            "replay g.log --log-level warn",
        ] {
            let cli = parse(args).unwrap_or_else(|e| panic!("{args}: {e}"));
            assert_eq!(cli.log.log_level.as_deref(), Some("warn"), "{args}");
            assert!(cli.log.filter().is_ok());
        }
        let bad = parse("--log-level spark_server=loud").unwrap();
        assert!(bad.log.filter().is_err());
    }

    #[test]
    fn a_server_flag_a_subcommand_does_not_use_is_an_error_wherever_it_stands() {
        for (args, flag) in [
            ("--sync replay game.log", "--sync"),
            ("--agent-port 3100 replay game.log", "--agent-port"),
            ("replay game.log --agent-port 3100", "--agent-port"),
            (
                "snapshot g.log --out f.png --monitor-port 3200",
                "--monitor-port",
            ),
            ("--real-time bench", "--real-time"),
            ("--record x.log replay game.log", "--record"),
        ] {
            let e = parse(args).err().unwrap_or_else(|| panic!("{args} parses"));
            let text = e.to_string();
            assert!(text.contains(flag), "{args}: {text}");
            if text.contains("has no effect") {
                assert!(text.contains("it takes"), "{args}: {text}");
            }
        }
        // Not a network flag: only where the server itself runs.
        let e = parse("replay game.log --sync").expect_err("refused");
        assert!(e.to_string().contains("--sync has no effect"), "{e}");
        assert!(parse("--sync --agent-port 3100").is_ok());
    }
}
