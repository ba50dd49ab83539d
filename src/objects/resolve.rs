//! One resolver for `--object` (and the scene file's `[object] shape`): a primitive, the name of
//! an object in the objects folder, or a path to a mesh or sidecar file.

use super::read::Format;
use super::{LoadOptions, MeshObject};
use crate::error::{Error, Result};
use crate::scene::{check_name, ObjectGeometry, Primitive};
use rapier3d::prelude::{ColliderBuilder, SharedShape};
use std::path::Path;
use std::sync::Arc;

/// The primitive kinds, as `kind:sizes` spells them.
const PRIMITIVE_KINDS: [&str; 3] = ["box", "cylinder", "sphere"];
/// How many object names an error lists at most.
const LISTED_NAMES: usize = 12;

/// An object as a command names it: a primitive, or a loaded mesh object. Both are
/// [`ObjectGeometry`], so the result goes straight to [`crate::scene::Scene::build`] or
/// [`crate::trial::run_trial`] and carries its own name, mass, friction and visual shape.
#[derive(Debug, Clone)]
pub enum ResolvedObject {
    /// `box:HxWxL`, `cylinder:DxL` or `sphere:D` (mm): the scene's `[object]` mass and friction.
    Primitive(Primitive),
    /// A mesh with its sidecar (or assumed values): its own mass, friction and triangle mesh.
    Mesh(Arc<MeshObject>),
}

impl ResolvedObject {
    /// The mesh object, if it is one.
    pub fn mesh(&self) -> Option<&MeshObject> {
        match self {
            ResolvedObject::Mesh(m) => Some(m),
            ResolvedObject::Primitive(_) => None,
        }
    }

    fn geometry(&self) -> &dyn ObjectGeometry {
        match self {
            ResolvedObject::Primitive(p) => p,
            ResolvedObject::Mesh(m) => &**m,
        }
    }
}

impl ObjectGeometry for ResolvedObject {
    fn collider(&self) -> ColliderBuilder {
        self.geometry().collider()
    }
    fn extents(&self) -> [f64; 3] {
        self.geometry().extents()
    }
    fn name(&self) -> String {
        self.geometry().name()
    }
    fn mass_kg(&self) -> Option<f64> {
        self.geometry().mass_kg()
    }
    fn friction(&self) -> Option<f64> {
        self.geometry().friction()
    }
    fn visual_shape(&self) -> Option<SharedShape> {
        self.geometry().visual_shape()
    }
}

/// Resolves `arg`, in this order:
///
/// 1. a primitive `box:HxWxL`, `cylinder:DxL` or `sphere:D` (mm; anything `kind:...` that is
///    not an existing file is read as one, so `cube:40` gets the primitive's error);
/// 2. a path to a mesh file (`.obj`, `.stl`, `.ply`, with its sidecar beside it if there is
///    one) or to a sidecar (`.toml`, loading the mesh it names);
/// 3. the name of an object in `objects_dir`: its sidecar `<name>.toml` and the mesh it names,
///    or else a bare mesh `<name>.obj|stl|ply` (assumed units and density).
///
/// Meshes are loaded (and decomposed, or read from the cache) with `options`. The error names
/// what was given and what was tried; a mesh that exists but is unusable gives its own error
/// (naming the file).
pub fn resolve_object(arg: &str, objects_dir: &Path, options: &LoadOptions) -> Result<ResolvedObject> {
    let fail = |reason: String| Error::Object { given: arg.to_string(), reason };
    let trimmed = arg.trim();
    if trimmed.is_empty() {
        return Err(fail("empty: expected a primitive (box:HxWxL, cylinder:DxL or sphere:D, mm), an object name or a mesh file".into()));
    }
    let path = Path::new(trimmed);
    if let Some((kind, _)) = trimmed.split_once(':') {
        if PRIMITIVE_KINDS.contains(&kind.trim()) || !path.is_file() {
            return Primitive::parse(trimmed).map(ResolvedObject::Primitive).map_err(fail);
        }
    }
    if path.is_file() {
        return load_file(path, options);
    }
    let path_like = Format::of(path).is_some() || path.extension().is_some_and(|x| x == "toml") || path.components().count() > 1;
    if path_like {
        return Err(fail(format!("no such file ({})", path.display())));
    }
    if let Err(why) = check_name(trimmed) {
        let rule = why.split_once(": ").map_or(why.as_str(), |(_, rule)| rule);
        return Err(fail(format!(
            "not a primitive (box:HxWxL, cylinder:DxL or sphere:D, mm), not a file, and not an object name ({rule})"
        )));
    }
    let sidecar = objects_dir.join(format!("{trimmed}.toml"));
    if sidecar.is_file() {
        return MeshObject::from_sidecar(&sidecar, options).map(|m| ResolvedObject::Mesh(Arc::new(m)));
    }
    if let Some(mesh) = ["obj", "stl", "ply"].iter().map(|x| objects_dir.join(format!("{trimmed}.{x}"))).find(|p| p.is_file()) {
        return load_file(&mesh, options);
    }
    Err(fail(format!(
        "not a primitive (box:HxWxL, cylinder:DxL or sphere:D, mm), not a file, and no object of that name in {} (no {}; {})",
        objects_dir.display(),
        sidecar.display(),
        known_names(objects_dir)
    )))
}

/// A mesh or sidecar file.
fn load_file(path: &Path, options: &LoadOptions) -> Result<ResolvedObject> {
    let object = if path.extension().is_some_and(|x| x == "toml") {
        MeshObject::from_sidecar(path, options)?
    } else if Format::of(path).is_some() {
        MeshObject::load(path, options)?
    } else {
        return Err(Error::Mesh {
            path: path.to_path_buf(),
            reason: "not a mesh (.obj, .stl or .ply) or a sidecar (.toml): cannot be an object".into(),
        });
    };
    Ok(ResolvedObject::Mesh(Arc::new(object)))
}

/// `the objects there: a, b, c` (or why there are none), for errors.
fn known_names(dir: &Path) -> String {
    let Ok(entries) = std::fs::read_dir(dir) else { return format!("{} cannot be read", dir.display()) };
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    names.sort();
    match names.len() {
        0 => "it holds no objects".into(),
        n if n > LISTED_NAMES => format!("the objects there: {}, and {} more", names[..LISTED_NAMES].join(", "), n - LISTED_NAMES),
        _ => format!("the objects there: {}", names.join(", ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::check_object_arg;
    use std::path::PathBuf;

    fn objects() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("objects")
    }

    #[test]
    fn primitives_resolve_without_a_folder() {
        let o = resolve_object("box:40x60x100", Path::new("/nonexistent"), &LoadOptions::default()).unwrap();
        assert_eq!(o.name(), "box:40x60x100");
        assert!(o.mesh().is_none() && o.mass_kg().is_none() && o.visual_shape().is_none());
        let e = resolve_object("cube:40", &objects(), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("object 'cube:40'") && e.contains("unknown primitive 'cube'"), "{e}");
        let e = resolve_object("box:40x60", &objects(), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("has 2 sizes"), "{e}");
    }

    #[test]
    fn unknown_names_and_files_say_what_was_tried() {
        let e = resolve_object("stapler2", &objects(), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.starts_with("object 'stapler2': not a primitive"), "{e}");
        assert!(e.contains("stapler2.toml") && e.contains("the objects there: balsa_block, eraser"), "{e}");
        let e = resolve_object("no/such/mesh.obj", &objects(), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("no such file (no/such/mesh.obj)"), "{e}");
        let e = resolve_object("Bad Name", &objects(), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("not a file, and not an object name (use 1 to 40 lowercase letters"), "{e}");
        assert!(resolve_object("", &objects(), &LoadOptions::default()).is_err());
    }

    #[test]
    fn scene_shapes_are_checked_by_form() {
        for ok in ["box:40x60x100", "stapler", "meshes/mug.stl", "mug.toml"] {
            assert!(check_object_arg(ok).is_ok(), "{ok}");
        }
        for bad in ["cube:40", "Stapler Big", "box:1x2"] {
            assert!(check_object_arg(bad).is_err(), "{bad}");
        }
    }
}
