//! `spark-rsg`: evaluate RubySceneGraph files and print their physics view.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use spark_rsg::{PhysicsView, SearchPath, dump, load_scene};

#[derive(Parser)]
#[command(
    name = "spark-rsg",
    about = "Evaluate RubySceneGraph (.rsg) scene files"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the evaluated robot or scene as JSON.
    Dump {
        /// Scene name (resolved through the search path) or a file path.
        file: String,
        /// Template argument for nao_hetero.rsg (robot type).
        #[arg(long = "type")]
        robot_type: Option<u32>,
        /// Extra template arguments, in order.
        #[arg(long = "arg")]
        args: Vec<String>,
        /// Add a search folder (after the builtin files).
        #[arg(long = "path")]
        paths: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Dump {
            file,
            robot_type,
            args,
            paths,
        } => {
            let mut search = SearchPath::new();
            for p in paths {
                search.push_dir(p);
            }
            // A path given on the command line is also usable when it is not under a search folder.
            if search.resolve(&file).is_none() && std::path::Path::new(&file).is_file() {
                search.push_dir(".");
            }
            let mut all_args: Vec<String> = robot_type.map(|t| t.to_string()).into_iter().collect();
            all_args.extend(args);
            match load_scene(&search, &file, &all_args) {
                Ok(scene) => {
                    println!("{}", dump::to_json(&PhysicsView::from_scene(&scene)));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("spark-rsg: error: {e}");
                    ExitCode::from(2)
                }
            }
        }
    }
}
