//! RubySceneGraph (`.rsg`) support for Spark-RS.
//!
//! * [`syntax`]: parse `.rsg` text into a positioned syntax tree ([`parse`], [`parse_bytes`]).
//! * [`eval`]: evaluate files through a [`SearchPath`] into a [`Scene`] ([`load_scene`]).
//! * [`scene`]: the ordered node tree with method calls, plus monitor visuals.
//! * [`robot`]: the typed physics view ([`PhysicsView`]) that the server builds on.
//! * [`models`]: the project's own Nao and soccer field files, embedded.
//!
//! ```
//! use spark_rsg::{SearchPath, load_robot};
//! let nao = load_robot(&SearchPath::new(), "rsg/agent/nao/nao_hetero.rsg", &["4".into()]).unwrap();
//! assert_eq!(nao.joints.len(), 24);
//! ```

pub mod dump;
pub mod error;
pub mod eval;
pub mod models;
pub mod robot;
pub mod scene;
pub mod search;
pub mod syntax;
pub mod tables;

pub use error::{Location, RsgError};
pub use eval::{EvalOptions, Mode, eval_source, load_scene, load_scene_with};
pub use robot::PhysicsView;
pub use scene::{NodeId, Scene, SceneNode};
pub use search::{SearchPath, Source};
pub use syntax::{ParseError, SyntaxTree, parse, parse_bytes};

/// Scene name of the standard Nao (type 0).
pub const NAO: &str = "rsg/agent/nao/nao.rsg";
/// Scene name of the heterogeneous Nao (one template argument: the type 0-4).
pub const NAO_HETERO: &str = "rsg/agent/nao/nao_hetero.rsg";
/// Scene name of the soccer field.
pub const SOCCER_FIELD: &str = "rsg/agent/nao/soccer.rsg";

/// Loads a scene and extracts its physics view in one step.
pub fn load_robot(
    search: &SearchPath,
    name: &str,
    args: &[String],
) -> Result<PhysicsView, RsgError> {
    load_scene(search, name, args).map(|s| PhysicsView::from_scene(&s))
}
