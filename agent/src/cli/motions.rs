//! The motion subcommands: `retarget` and `clip info|render|export-bvh|make` (`clip check`, which
//! needs a server, is in `check`).

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, Subcommand};
use spark_motions::clip::Clip;
use spark_motions::handmade::{Handmade, make};
use spark_motions::nao::{NaoModel, to_bvh};
use spark_motions::quality::QualityReport;
use spark_motions::render::{SourceView, contact_sheet, joint_curves};
use spark_motions::retarget::{
    JointMap, RetargetOptions, SourceTrack, retarget as run_retarget, source_track,
};
use spark_motions::skeleton::Skeleton;

/// `retarget IN.bvh --out clip.json [--type N] [--map map.toml] [--write-map map.toml]`.
#[derive(Debug, Args)]
pub struct RetargetArgs {
    /// Source BVH file.
    pub(crate) input: PathBuf,
    /// Clip to write.
    #[arg(long, required_unless_present = "write_map")]
    pub(crate) out: Option<PathBuf>,
    /// Robot type 0-4.
    #[arg(long = "type", default_value_t = 0)]
    pub(crate) robot_type: u8,
    /// Joint map TOML (default: found from the skeleton's structure).
    #[arg(long)]
    pub(crate) map: Option<PathBuf>,
    /// Write the joint map found from the skeleton's structure as a TOML template (roles not found
    /// left empty, the chains found as comments), to edit and pass with --map; with --out, the
    /// clip is retargeted too.
    #[arg(long)]
    pub(crate) write_map: Option<PathBuf>,
    /// Also write a contact sheet PNG (source and Nao).
    #[arg(long)]
    pub(crate) sheet: Option<PathBuf>,
    /// Source frame rate, overriding the file's `Frame Time` (CMU subjects 141 and 143 look right
    /// at 60 fps although their headers say 120; see the shared clips' SOURCES.md).
    #[arg(long)]
    pub(crate) fps: Option<f64>,
    /// Play the clip this many times faster than the source (a walk at the Nao's size: its
    /// stride is a quarter of a person's, so at the person's cadence it covers a quarter of the
    /// ground).
    #[arg(long, default_value_t = 1.0)]
    pub(crate) speed: f64,
    /// Repeat the source's middle gait cycle (left touchdown to left touchdown) for this many
    /// seconds of clip, the body carried forward by the cycle's advance each time: a walk longer
    /// than its capture.
    #[arg(long, value_name = "SECONDS")]
    pub(crate) loop_gait: Option<f64>,
    /// Hold the first pose this many seconds before the motion starts (a robot is put at the
    /// first pose at rest; a walk starting mid-stride throws it over).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0)]
    pub(crate) lead_in: f64,
}

/// Applies a `--fps` override; a rate that is not a positive finite number is an error.
fn apply_fps(bvh: &mut spark_motions::bvh::Bvh, fps: Option<f64>) -> anyhow::Result<()> {
    if let Some(f) = fps {
        anyhow::ensure!(
            f.is_finite() && f > 0.0,
            "--fps {f}: expected a positive frame rate"
        );
        bvh.frame_time = 1.0 / f;
    }
    Ok(())
}

/// `clip ...`.
#[derive(Debug, Subcommand)]
pub enum ClipCommand {
    /// Print a clip's metadata and quality report.
    Info {
        /// Clip file.
        clip: PathBuf,
    },
    /// Draw a contact sheet (and optionally joint curves) PNG.
    Render {
        /// Clip file.
        clip: PathBuf,
        /// Contact sheet PNG.
        #[arg(long)]
        out: PathBuf,
        /// Joint angle curves PNG.
        #[arg(long)]
        curves: Option<PathBuf>,
        /// Source BVH to draw beside the Nao.
        #[arg(long)]
        bvh: Option<PathBuf>,
        /// Frames on the sheet.
        #[arg(long, default_value_t = 8)]
        columns: usize,
        /// Source frame rate override for `--bvh` (as for `retarget`).
        #[arg(long)]
        fps: Option<f64>,
    },
    /// Write the clip as a BVH of the Nao (one channel per hinge).
    ExportBvh {
        /// Clip file.
        clip: PathBuf,
        /// BVH file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Play a clip open loop on a real server: falls, foot slip and CoM share of the robot.
    Check(super::check::CheckArgs),
    /// Make a hand-made clip: wave, squat, hands-opposite, walk-in-place.
    Make {
        /// Clip kind.
        kind: String,
        /// Clip file.
        #[arg(long)]
        out: PathBuf,
        /// Robot type 0-4.
        #[arg(long = "type", default_value_t = 0)]
        robot_type: u8,
    },
}

fn read_bvh(p: &PathBuf) -> anyhow::Result<spark_motions::bvh::Bvh> {
    let s = std::fs::read_to_string(p).with_context(|| p.display().to_string())?;
    spark_motions::bvh::parse(&s).with_context(|| p.display().to_string())
}

fn source_for(
    bvh: &spark_motions::bvh::Bvh,
    map: Option<JointMap>,
    opts: &RetargetOptions,
) -> anyhow::Result<(SourceTrack, Skeleton, JointMap)> {
    let skel = Skeleton::from_bvh(bvh);
    let map = match map {
        Some(m) => m,
        None => JointMap::detect(&skel)?,
    };
    Ok((source_track(bvh, &map, opts)?, skel, map))
}

/// Runs `retarget`.
pub fn retarget(a: RetargetArgs) -> anyhow::Result<()> {
    let mut bvh = read_bvh(&a.input)?;
    apply_fps(&mut bvh, a.fps)?;
    if let Some(path) = &a.write_map {
        let skel = Skeleton::from_bvh(&bvh);
        let draft = spark_motions::retarget::analyse(&skel);
        std::fs::write(path, draft.template(&skel)).with_context(|| path.display().to_string())?;
        match &draft.problem {
            None => println!("joint map written to {} (complete)", path.display()),
            Some(p) => println!(
                "joint map template written to {}: fill in what is empty ({p})",
                path.display()
            ),
        }
    }
    let Some(out) = &a.out else {
        return Ok(());
    };
    let map = match &a.map {
        Some(p) => Some(JointMap::from_toml(
            &std::fs::read_to_string(p).with_context(|| p.display().to_string())?,
        )?),
        None => None,
    };
    let model = NaoModel::load(a.robot_type)?;
    let name = a
        .input
        .file_stem()
        .map_or("clip".into(), |s| s.to_string_lossy().into_owned());
    let mut opts = RetargetOptions {
        name,
        source: a
            .input
            .file_name()
            .map(|s| s.to_string_lossy().into_owned()),
        speed: a.speed,
        loop_seconds: a.loop_gait,
        lead_in: a.lead_in,
        ..RetargetOptions::default()
    };
    let (track, skel, map) = source_for(&bvh, map, &opts)?;
    opts.map = Some(map.clone());
    let clip = run_retarget(&track, &model, &opts)?;
    clip.save(out)?;
    println!(
        "{} -> {} ({} convention, {} frames, type {})",
        a.input.display(),
        out.display(),
        map.convention,
        clip.frames.len(),
        a.robot_type
    );
    println!("{}", QualityReport::of(&clip, &model));
    if let Some(sheet) = &a.sheet {
        let view = SourceView {
            track: &track,
            names: &skel.names,
            parents: &skel.parents,
        };
        contact_sheet(sheet, &clip, &model, Some(&view), 8)?;
    }
    Ok(())
}

/// Runs a `clip` subcommand.
pub fn clip(c: ClipCommand) -> anyhow::Result<()> {
    match c {
        ClipCommand::Info { clip } => {
            let c = Clip::load(&clip)?;
            let model = NaoModel::load(c.robot_type)?;
            println!(
                "{}: {} frames, {:.2} s, dt {}, type {}, looping {}, source {}",
                c.name,
                c.frames.len(),
                c.duration(),
                c.dt,
                c.robot_type,
                c.looping,
                c.source.as_deref().unwrap_or("-")
            );
            println!("joints: {}", c.joints.join(" "));
            println!("{}", QualityReport::of(&c, &model));
        }
        ClipCommand::Render {
            clip,
            out,
            curves,
            bvh,
            columns,
            fps,
        } => {
            let c = Clip::load(&clip)?;
            let model = NaoModel::load(c.robot_type)?;
            match bvh {
                Some(p) => {
                    let mut b = read_bvh(&p)?;
                    apply_fps(&mut b, fps)?;
                    let (track, skel, _) = source_for(&b, None, &RetargetOptions::default())?;
                    let view = SourceView {
                        track: &track,
                        names: &skel.names,
                        parents: &skel.parents,
                    };
                    contact_sheet(&out, &c, &model, Some(&view), columns)?;
                }
                None => contact_sheet(&out, &c, &model, None, columns)?,
            }
            if let Some(p) = curves {
                joint_curves(&p, &c, &model)?;
            }
        }
        ClipCommand::ExportBvh { clip, out } => {
            let c = Clip::load(&clip)?;
            let model = NaoModel::load(c.robot_type)?;
            let torso: Vec<_> = c.frames.iter().map(|f| f.torso_iso(&model)).collect();
            let b = to_bvh(&model, &torso, &c.model_angles(&model), c.dt);
            std::fs::write(&out, spark_motions::bvh::write(&b))
                .with_context(|| out.display().to_string())?;
        }
        // Needs the server flags: `cli::Cli::run` dispatches it.
        ClipCommand::Check(_) => anyhow::bail!("clip check is run with the server flags"),
        ClipCommand::Make {
            kind,
            out,
            robot_type,
        } => {
            let model = NaoModel::load(robot_type)?;
            let c = make(Handmade::from_name(&kind)?, &model);
            c.save(&out)?;
            println!("{} -> {} ({} frames)", kind, out.display(), c.frames.len());
            println!("{}", QualityReport::of(&c, &model));
        }
    }
    Ok(())
}
