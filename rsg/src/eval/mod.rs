//! Evaluation of syntax trees into a [`Scene`].
//!
//! Follows SimSpark's RubySceneImporter: each imported file gets a fresh
//! variable scope holding only its positional parameters, Transform methods
//! run at once, all other methods run when the file they are written in ends.

mod expr;

pub use expr::{ExprError, Value, evaluate, format_number};

use std::collections::HashMap;
use std::rc::Rc;

use nalgebra::{Isometry3, Matrix3, Rotation3, UnitQuaternion, Vector3};

use crate::error::{Location, RsgError};
use crate::scene::{
    MethodCall, NodeId, Scene, normalize_class, parse_f64, rotation_from_degrees, with_translation,
};
use crate::search::{SearchPath, Source};
use crate::syntax::{Item, ItemKind, SyntaxTree, parse_bytes, parse_named};

/// How errors inside imports are treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// Any error aborts the whole load and is returned (the default).
    #[default]
    Strict,
    /// Like SimSpark: an error aborts the rest of the file it occurred in; the
    /// error is recorded in [`Scene::diagnostics`] and the importing file goes on.
    Lenient,
}

/// Options of a load.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EvalOptions {
    /// Error handling.
    pub mode: Mode,
    /// Deepest allowed chain of `importScene` calls.
    pub max_import_depth: usize,
}

impl Default for EvalOptions {
    fn default() -> Self {
        Self {
            mode: Mode::Strict,
            max_import_depth: 16,
        }
    }
}

/// Methods of SimSpark's Transform class (and its bases); they run immediately.
pub fn is_immediate_method(name: &str) -> bool {
    matches!(
        name,
        "setName" | "setLocalPos" | "setLocalRotation" | "setLocalTransform" | "importScene"
    )
}

/// Loads scene `name` through `search`, binding `args` to its template.
pub fn load_scene(search: &SearchPath, name: &str, args: &[String]) -> Result<Scene, RsgError> {
    load_scene_with(search, name, args, &EvalOptions::default())
}

/// [`load_scene`] with explicit options.
pub fn load_scene_with(
    search: &SearchPath,
    name: &str,
    args: &[String],
    options: &EvalOptions,
) -> Result<Scene, RsgError> {
    let mut ev = Evaluator::new(search, options);
    let root = ev.scene.root();
    ev.import(name, args, root, None, 0)?;
    ev.finish()
}

/// Evaluates source text as if it were a file called `file_name`; its imports use `search`.
pub fn eval_source(
    search: &SearchPath,
    file_name: &str,
    src: &str,
    args: &[String],
) -> Result<Scene, RsgError> {
    let tree = Rc::new(parse_named(file_name, src)?);
    let options = EvalOptions::default();
    let mut ev = Evaluator::new(search, &options);
    let root = ev.scene.root();
    ev.run_tree(tree, args, root, 0)?;
    ev.finish()
}

/// Per-file evaluation state.
struct Frame {
    file: String,
    vars: HashMap<String, String>,
    args: Vec<String>,
    deferred: Vec<(NodeId, MethodCall)>,
    depth: usize,
}

impl Frame {
    fn loc(&self, item: &Item) -> Location {
        Location {
            file: self.file.clone(),
            line: item.span.line,
            column: item.span.column,
        }
    }
}

struct Evaluator<'a> {
    search: &'a SearchPath,
    options: &'a EvalOptions,
    scene: Scene,
    cache: HashMap<String, Rc<SyntaxTree>>,
}

impl<'a> Evaluator<'a> {
    fn new(search: &'a SearchPath, options: &'a EvalOptions) -> Self {
        Self {
            search,
            options,
            scene: Scene::new(),
            cache: HashMap::new(),
        }
    }

    fn finish(mut self) -> Result<Scene, RsgError> {
        self.scene.update_world();
        Ok(self.scene)
    }

    fn load_tree(
        &mut self,
        name: &str,
        imported_at: &Option<Location>,
    ) -> Result<Rc<SyntaxTree>, RsgError> {
        let source = self
            .search
            .resolve(name)
            .ok_or_else(|| RsgError::FileNotFound {
                name: name.to_string(),
                imported_at: imported_at.clone(),
            })?;
        let key = source.display_name();
        if let Some(t) = self.cache.get(&key) {
            return Ok(Rc::clone(t));
        }
        let tree = match &source {
            Source::Builtin { text, .. } => parse_named(&key, text)?,
            Source::File(path) => {
                let bytes = std::fs::read(path).map_err(|e| RsgError::Io {
                    path: key.clone(),
                    message: e.to_string(),
                    imported_at: imported_at.clone(),
                })?;
                parse_bytes(&key, &bytes)?
            }
        };
        let tree = Rc::new(tree);
        self.cache.insert(key, Rc::clone(&tree));
        Ok(tree)
    }

    fn import(
        &mut self,
        name: &str,
        args: &[String],
        root: NodeId,
        imported_at: Option<Location>,
        depth: usize,
    ) -> Result<(), RsgError> {
        if depth > self.options.max_import_depth {
            return Err(RsgError::ImportTooDeep {
                name: name.to_string(),
                max: self.options.max_import_depth,
                at: imported_at.unwrap_or(Location {
                    file: name.to_string(),
                    line: 0,
                    column: 0,
                }),
            });
        }
        let tree = match self.load_tree(name, &imported_at) {
            Ok(t) => t,
            Err(e) => return self.handle(e),
        };
        self.run_tree(tree, args, root, depth)
    }

    /// In lenient mode an error ends only the current file.
    fn handle(&mut self, e: RsgError) -> Result<(), RsgError> {
        match self.options.mode {
            Mode::Strict => Err(e),
            Mode::Lenient => {
                self.scene.diagnostics.push(e);
                Ok(())
            }
        }
    }

    fn run_tree(
        &mut self,
        tree: Rc<SyntaxTree>,
        args: &[String],
        root: NodeId,
        depth: usize,
    ) -> Result<(), RsgError> {
        let mut frame = Frame {
            file: tree.file.clone(),
            vars: HashMap::new(),
            args: args.to_vec(),
            deferred: Vec::new(),
            depth,
        };
        let result = tree
            .body
            .iter()
            .try_for_each(|stmt| self.statement(stmt, &mut frame, root));
        match result {
            Ok(()) => {
                for (node, mut call) in std::mem::take(&mut frame.deferred) {
                    call.frame = self.scene.compute_world(node);
                    if let Some(n) = self.scene.node_mut(node) {
                        n.calls.push(call);
                    }
                }
                Ok(())
            }
            Err(e) => self.handle(e),
        }
    }

    fn statement(
        &mut self,
        item: &Item,
        frame: &mut Frame,
        current: NodeId,
    ) -> Result<(), RsgError> {
        let Some(list) = item.list() else {
            return Err(RsgError::BadStatement {
                message: format!(
                    "expected a statement list, found '{}'",
                    item.text().unwrap_or_default()
                ),
                at: frame.loc(item),
            });
        };
        let Some((head, rest)) = list.split_first() else {
            return Ok(());
        };
        let Some(keyword) = head.atom() else {
            if head.list().is_some() {
                // A plain nested list only groups statements.
                return list
                    .iter()
                    .try_for_each(|s| self.statement(s, frame, current));
            }
            return Err(RsgError::BadStatement {
                message: "a statement must start with a keyword or method name".to_string(),
                at: frame.loc(head),
            });
        };
        match keyword {
            "nd" | "node" => self.node_stmt(item, rest, frame, current),
            "templ" | "template" => self.templ(item, rest, frame),
            "def" | "define" => self.def(item, rest, frame),
            "switch" => self.switch(item, rest, frame, current),
            "sel" | "select" => {
                let name_item = rest
                    .first()
                    .ok_or_else(|| bad(frame, item, "sel needs a name"))?;
                let name = self.arg(name_item, frame)?;
                let target = self
                    .scene
                    .children(current)
                    .find(|c| c.name.as_deref() == Some(name.as_str()))
                    .map(|c| c.id)
                    .ok_or_else(|| RsgError::NoSuchChild {
                        name,
                        at: frame.loc(item),
                    })?;
                rest.iter()
                    .skip(1)
                    .try_for_each(|s| self.statement(s, frame, target))
            }
            // SimSpark prints the current path; a library has nowhere to print.
            "pwd" => Ok(()),
            "eval" | "join" => Err(bad(
                frame,
                item,
                &format!("'{keyword}' is only valid as a parameter"),
            )),
            "importScene" => self.import_stmt(item, rest, frame, current),
            method => self.method(item, method, rest, frame, current),
        }
    }

    fn node_stmt(
        &mut self,
        item: &Item,
        rest: &[Item],
        frame: &mut Frame,
        current: NodeId,
    ) -> Result<(), RsgError> {
        let (class_item, body) = rest
            .split_first()
            .ok_or_else(|| bad(frame, item, "nd needs a class name"))?;
        let class = self.arg(class_item, frame)?;
        let node = self
            .scene
            .add_node(current, normalize_class(&class), frame.loc(item));
        body.iter().try_for_each(|s| self.statement(s, frame, node))
    }

    fn templ(&mut self, item: &Item, rest: &[Item], frame: &mut Frame) -> Result<(), RsgError> {
        let mut params = Vec::with_capacity(rest.len());
        for p in rest {
            match var_name(p) {
                Some(name) => params.push(name.to_string()),
                None => return Err(bad(frame, p, "template parameters must be $names")),
            }
        }
        if params.len() != frame.args.len() {
            return Err(RsgError::TemplateArity {
                params,
                given: frame.args.len(),
                at: frame.loc(item),
            });
        }
        for (p, a) in params.into_iter().zip(frame.args.iter()) {
            frame.vars.insert(p, a.clone());
        }
        Ok(())
    }

    fn def(&mut self, item: &Item, rest: &[Item], frame: &mut Frame) -> Result<(), RsgError> {
        // SimSpark uses the first value; soccerbot056.rsg writes `(def $y $x + 0.05)`
        // and relies on the extra atoms being ignored.
        let [name_item, value_item, ..] = rest else {
            return Err(bad(frame, item, "def takes a $name and a value"));
        };
        let Some(name) = var_name(name_item).map(str::to_string) else {
            return Err(bad(frame, name_item, "def needs a $name"));
        };
        let value = self.arg(value_item, frame)?;
        frame.vars.insert(name, value);
        Ok(())
    }

    fn switch(
        &mut self,
        item: &Item,
        rest: &[Item],
        frame: &mut Frame,
        current: NodeId,
    ) -> Result<(), RsgError> {
        let (value_item, cases) = rest
            .split_first()
            .ok_or_else(|| bad(frame, item, "switch needs a value"))?;
        let value = self.arg(value_item, frame)?;
        for case in cases {
            let Some(parts) = case.list() else {
                return Err(bad(frame, case, "switch cases must be lists (LABEL stmt)"));
            };
            let Some((label, stmts)) = parts.split_first() else {
                return Err(bad(frame, case, "empty switch case"));
            };
            if self.arg(label, frame)? == value {
                // SimSpark runs only the first statement after the label.
                return match stmts.first() {
                    Some(s) => self.statement(s, frame, current),
                    None => Ok(()),
                };
            }
        }
        Err(RsgError::NoMatchingCase {
            value,
            at: frame.loc(item),
        })
    }

    fn import_stmt(
        &mut self,
        item: &Item,
        rest: &[Item],
        frame: &mut Frame,
        current: NodeId,
    ) -> Result<(), RsgError> {
        let args = rest
            .iter()
            .map(|a| self.arg(a, frame))
            .collect::<Result<Vec<_>, _>>()?;
        let Some((name, params)) = args.split_first() else {
            return Err(bad(frame, item, "importScene needs a file name"));
        };
        let at = frame.loc(item);
        self.record(current, "importScene", args.clone(), at.clone(), false);
        self.import(name, params, current, Some(at), frame.depth + 1)
    }

    fn record(
        &mut self,
        node: NodeId,
        name: &str,
        args: Vec<String>,
        location: Location,
        deferred: bool,
    ) {
        let frame = self.scene.compute_world(node);
        if let Some(n) = self.scene.node_mut(node) {
            n.calls.push(MethodCall {
                name: name.to_string(),
                args,
                location,
                deferred,
                frame,
            });
        }
    }

    fn method(
        &mut self,
        item: &Item,
        method: &str,
        rest: &[Item],
        frame: &mut Frame,
        current: NodeId,
    ) -> Result<(), RsgError> {
        let args = rest
            .iter()
            .map(|a| self.arg(a, frame))
            .collect::<Result<Vec<_>, _>>()?;
        let at = frame.loc(item);
        if !is_immediate_method(method) {
            let call = MethodCall {
                name: method.to_string(),
                args,
                location: at,
                deferred: true,
                frame: Isometry3::identity(),
            };
            frame.deferred.push((current, call));
            return Ok(());
        }
        self.apply_transform_method(method, &args, &at, current)?;
        self.record(current, method, args, at, false);
        Ok(())
    }

    fn apply_transform_method(
        &mut self,
        method: &str,
        args: &[String],
        at: &Location,
        node: NodeId,
    ) -> Result<(), RsgError> {
        let nums = || -> Result<Vec<f64>, RsgError> {
            args.iter()
                .map(|a| {
                    parse_f64(a).ok_or_else(|| RsgError::BadArgument {
                        method: method.to_string(),
                        message: format!("'{a}' is not a number"),
                        at: at.clone(),
                    })
                })
                .collect()
        };
        let arity = |n: usize| -> Result<(), RsgError> {
            if args.len() == n {
                Ok(())
            } else {
                Err(RsgError::BadArgument {
                    method: method.to_string(),
                    message: format!("expected {n} arguments, got {}", args.len()),
                    at: at.clone(),
                })
            }
        };
        let Some(n) = self.scene.node_mut(node) else {
            return Ok(());
        };
        match method {
            "setName" => {
                arity(1)?;
                n.name = args.first().cloned();
            }
            "setLocalPos" => {
                arity(3)?;
                let v = nums()?;
                if let [x, y, z] = v[..] {
                    n.local = with_translation(&n.local, Vector3::new(x, y, z));
                }
            }
            "setLocalRotation" => {
                arity(3)?;
                let v = nums()?;
                if let [x, y, z] = v[..] {
                    n.local.rotation = rotation_from_degrees(x, y, z);
                }
            }
            "setLocalTransform" => {
                arity(16)?;
                let m = nums()?;
                // Column-major 4x4 as in the monitor's SLT.
                let get = |i: usize| m.get(i).copied().unwrap_or(0.0);
                let rot = Matrix3::new(
                    get(0),
                    get(4),
                    get(8),
                    get(1),
                    get(5),
                    get(9),
                    get(2),
                    get(6),
                    get(10),
                );
                let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&rot));
                n.local = Isometry3::from_parts(Vector3::new(get(12), get(13), get(14)).into(), q);
            }
            _ => {}
        }
        Ok(())
    }

    /// Evaluates one parameter: `$var` substitution, `eval`, `join`, quote stripping.
    fn arg(&mut self, item: &Item, frame: &Frame) -> Result<String, RsgError> {
        match &item.kind {
            ItemKind::Atom(a) if a.starts_with('$') => {
                frame
                    .vars
                    .get(a)
                    .cloned()
                    .ok_or_else(|| RsgError::UnknownVariable {
                        name: a.clone(),
                        at: frame.loc(item),
                    })
            }
            ItemKind::Atom(s) | ItemKind::Quoted(s) | ItemKind::Str(s) => Ok(s.clone()),
            ItemKind::List(parts) => {
                let Some((head, rest)) = parts.split_first() else {
                    return Err(bad(frame, item, "empty list used as a parameter"));
                };
                let parts = rest
                    .iter()
                    .map(|p| self.arg(p, frame))
                    .collect::<Result<Vec<_>, _>>()?;
                match head.atom() {
                    Some("join") => Ok(parts.concat()),
                    Some("eval") => {
                        let expr = parts.join(" ");
                        evaluate(&expr).map(|v| v.to_param()).map_err(|source| {
                            RsgError::Expression {
                                expr,
                                source,
                                at: frame.loc(item),
                            }
                        })
                    }
                    _ => Err(bad(
                        frame,
                        item,
                        "a list parameter must be (eval ...) or (join ...)",
                    )),
                }
            }
        }
    }
}

fn bad(frame: &Frame, item: &Item, message: &str) -> RsgError {
    RsgError::BadStatement {
        message: message.to_string(),
        at: frame.loc(item),
    }
}

/// A `$name` atom (a variable, as `templ` and `def` declare them).
fn var_name(item: &Item) -> Option<&str> {
    item.atom().filter(|n| n.starts_with('$') && n.len() > 1)
}
