//! Robot models for `scene`, loaded from spark-rsg's built-in files only (an agent cannot make
//! the server read files from disk) and cached, since every agent of a type shares one model.

use std::collections::BTreeMap;
use std::sync::Arc;

use smol_str::SmolStr;
use spark_rsg::{PhysicsView, SearchPath};

use crate::monitor::scene::RobotTemplate;
use tracing::warn;

/// Distinct (file, parameters) pairs kept; more are loaded but not cached, so a client
/// trying many parameter lists cannot grow the cache.
const CACHE_LIMIT: usize = 32;

/// The model cache.
#[derive(Debug, Default)]
pub struct Models {
    cache: BTreeMap<(SmolStr, Vec<SmolStr>), Arc<PhysicsView>>,
    /// What monitors show of each cached model, by the model's address.
    visuals: Vec<(Arc<PhysicsView>, Arc<RobotTemplate>)>,
}

impl Models {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Loads the five Nao types and the plain Nao, so the first agents do not wait for a parse.
    pub fn preload_naos(&mut self) {
        if let Err(e) = self.load(spark_rsg::NAO, &[]) {
            warn!("cannot load the built-in Nao: {e}");
        }
        for t in 0..5 {
            let _ = self.load(spark_rsg::NAO_HETERO, &[SmolStr::new(t.to_string())]);
        }
    }

    /// The model a `scene` command names.
    pub fn load(&mut self, path: &str, params: &[SmolStr]) -> Result<Arc<PhysicsView>, String> {
        let key = (SmolStr::new(path), params.to_vec());
        if let Some(m) = self.cache.get(&key) {
            return Ok(Arc::clone(m));
        }
        let args: Vec<String> = params.iter().map(|p| p.to_string()).collect();
        let scene =
            spark_rsg::load_scene(&SearchPath::new(), path, &args).map_err(|e| e.to_string())?;
        let view = PhysicsView::from_scene(&scene);
        if view.joints.is_empty() {
            return Err("the scene has no joints (not a robot)".into());
        }
        let model = Arc::new(view);
        if self.cache.len() < CACHE_LIMIT {
            self.cache.insert(key, Arc::clone(&model));
            let visual = Arc::new(RobotTemplate::new(&scene, &model));
            self.visuals.push((Arc::clone(&model), visual));
        }
        Ok(model)
    }

    /// The monitor view of a model [`Models::load`] returned (`None` for a model loaded past
    /// the cache limit: such a robot is simulated but not shown).
    pub fn visual(&self, model: &Arc<PhysicsView>) -> Option<Arc<RobotTemplate>> {
        self.visuals
            .iter()
            .find(|(m, _)| Arc::ptr_eq(m, model))
            .map(|(_, v)| Arc::clone(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn naos_load_and_bad_scenes_are_refused() {
        let mut m = Models::new();
        let t4 = m.load(spark_rsg::NAO_HETERO, &["4".into()]).unwrap();
        let hinges = t4.joints.iter().filter(|j| j.perceptor.is_some()).count();
        assert_eq!(hinges, 24);
        assert!(m.load(spark_rsg::NAO_HETERO, &["9".into()]).is_err());
        assert!(m.load("/etc/passwd", &[]).is_err());
        assert!(m.load("rsg/agent/nao/nothere.rsg", &[]).is_err());
    }
}
