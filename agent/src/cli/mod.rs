//! Command-line interface of `spark-agent`.

pub mod learn;
pub mod motions;

use clap::{Parser, Subcommand};

/// The Spark-RS agent.
#[derive(Debug, Parser)]
#[command(
    name = "spark-agent",
    version,
    about = "Spark-RS agent: motion clip tools, imitation learning with A3C over the wire"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Retarget a BVH motion capture file onto the Nao.
    Retarget(motions::RetargetArgs),
    /// Inspect, render, export and make clips.
    #[command(subcommand)]
    Clip(motions::ClipCommand),
    /// Train a policy to imitate a clip (A3C, one server per worker).
    Train(learn::TrainArgs),
    /// Evaluate a trained policy (and the open-loop baseline), recording every episode.
    Eval(learn::EvalArgs),
    /// Play a clip open loop with the baseline controller.
    Play(learn::PlayArgs),
    /// Send a recorded episode's messages again and compare every perception.
    Replay(learn::ReplayArgs),
    /// Environment steps per second with 1 and 2 workers, and where the time goes.
    Bench(learn::BenchArgs),
    /// The main job: train on the hand-made wave, evaluate, draw the learning curve.
    Demo(learn::DemoArgs),
    /// Draw a run's learning curve again from its progress.csv.
    Plot(learn::PlotArgs),
}

impl Cli {
    /// Runs the chosen subcommand.
    pub fn run(self) -> anyhow::Result<()> {
        match self.command {
            Command::Retarget(a) => motions::retarget(a),
            Command::Clip(c) => motions::clip(c),
            Command::Train(a) => learn::train(a),
            Command::Eval(a) => learn::eval(a),
            Command::Play(a) => learn::play(a),
            Command::Replay(a) => learn::replay(a),
            Command::Bench(a) => learn::bench(a),
            Command::Demo(a) => learn::demo(a),
            Command::Plot(a) => learn::plot(a),
        }
    }
}
