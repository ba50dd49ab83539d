//! Objects on the table: what the scene needs of one ([`ObjectGeometry`]), and the primitives
//! `box:HxWxL`, `cylinder:DxL` or `sphere:D` (millimetres; h is vertical; at θ = 0, φ = 0 the
//! gripper comes from above and its fingers close across w). Mesh objects
//! ([`crate::objects::MeshObject`]) implement the trait in their module, and
//! [`crate::objects::resolve_object`] turns a command-line `--object` into either.

use rapier3d::prelude::*;
use std::path::Path;

/// What the scene needs of an object: its collision shape, its size, and what it knows of its
/// own material and surface. Primitives implement it here; mesh objects (convex
/// decompositions) implement it in their module.
///
/// The provided methods answer `None` ("the scene decides"), so an object that only knows its
/// shape (a primitive) gets the scene file's `[object]` mass and friction and is scanned as it
/// collides; [`crate::scene::Scene::build`] applies whatever an object does know, so no caller
/// has to copy it into the scene spec.
pub trait ObjectGeometry: Send + Sync {
    /// A collider centred on the object frame (x = w, y = l, z = h; the origin at the visual
    /// centroid, the object resting on its lowest face at z = −h/2). Mass and friction are set
    /// by the scene (from [`ObjectGeometry::mass_kg`] and [`ObjectGeometry::friction`], or the
    /// scene's `[object]` values).
    fn collider(&self) -> ColliderBuilder;
    /// Full extents (h, w, l), m.
    fn extents(&self) -> [f64; 3];
    /// A name for reports (`box:40x60x100`, `stapler`).
    fn name(&self) -> String;
    /// The object's own mass, kg (a mesh's sidecar); `None`: the scene's `[object] mass_kg`.
    fn mass_kg(&self) -> Option<f64> {
        None
    }
    /// The object's own friction coefficient (a mesh's sidecar); `None`: the scene's
    /// `[object] friction`.
    fn friction(&self) -> Option<f64> {
        None
    }
    /// The true surface in the object frame, when the collider only approximates it (a mesh's
    /// triangle mesh, whose convex decomposition fills concavities): the scanner sees this
    /// shape instead of the collider. `None`: the collider is the surface.
    fn visual_shape(&self) -> Option<SharedShape> {
        None
    }
}

impl ObjectGeometry for Primitive {
    fn collider(&self) -> ColliderBuilder {
        Primitive::collider(self)
    }
    fn extents(&self) -> [f64; 3] {
        Primitive::extents(self)
    }
    fn name(&self) -> String {
        Primitive::name(self)
    }
    /// A cylinder's surface as a fine triangle mesh (256 sides: within 0.01 mm of the circle
    /// for the objects a gripper takes). parry casts rays on a cylinder by GJK on its support
    /// map, which reports hits a few millimetres past the rim of its flat ends for rays
    /// that graze them, as a scanner's do; a triangle mesh's ray casts are exact.
    fn visual_shape(&self) -> Option<SharedShape> {
        match *self {
            Primitive::Cylinder { d, l } => {
                let (vertices, indices) = Cylinder::new((l / 2.0) as f32, (d / 2.0) as f32).to_trimesh(CYLINDER_SIDES);
                SharedShape::trimesh(vertices, indices).ok()
            }
            Primitive::Box { .. } | Primitive::Sphere { .. } => None,
        }
    }
}

/// Sides of the triangle mesh a primitive cylinder shows the scanner.
const CYLINDER_SIDES: u32 = 256;

/// A primitive object, sizes in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive {
    /// A box of height h (z), width w (x) and length l (y).
    Box {
        /// Height, m.
        h: f64,
        /// Width, m.
        w: f64,
        /// Length, m.
        l: f64,
    },
    /// A cylinder lying on its side, its axis along l (y): diameter d = h = w.
    Cylinder {
        /// Diameter, m.
        d: f64,
        /// Length, m.
        l: f64,
    },
    /// A sphere of diameter d.
    Sphere {
        /// Diameter, m.
        d: f64,
    },
}

impl Primitive {
    /// Parses `box:40x60x100`, `cylinder:30x120`, `sphere:50` (mm).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (kind, sizes) = text
            .split_once(':')
            .ok_or_else(|| format!("'{text}' is not a primitive: expected box:HxWxL, cylinder:DxL or sphere:D (mm)"))?;
        let values: Vec<f64> = sizes
            .split(['x', 'X'])
            .map(|v| v.trim().parse::<f64>().map_err(|_| format!("'{v}' in '{text}' is not a number")))
            .collect::<Result<_, _>>()?;
        if let Some(bad) = values.iter().find(|v| !(v.is_finite() && **v > 0.0 && **v <= 1000.0)) {
            return Err(format!("size {bad} mm in '{text}' must be positive and at most 1000 mm"));
        }
        let mm = |i: usize| values[i] / 1000.0;
        match (kind.trim(), values.len()) {
            ("box", 3) => Ok(Primitive::Box { h: mm(0), w: mm(1), l: mm(2) }),
            ("cylinder", 2) => Ok(Primitive::Cylinder { d: mm(0), l: mm(1) }),
            ("sphere", 1) => Ok(Primitive::Sphere { d: mm(0) }),
            ("box" | "cylinder" | "sphere", n) => Err(format!("'{text}' has {n} sizes: expected box:HxWxL, cylinder:DxL or sphere:D")),
            (other, _) => Err(format!("unknown primitive '{other}': expected box, cylinder or sphere")),
        }
    }

    /// The extents (h, w, l), m.
    pub fn extents(&self) -> [f64; 3] {
        match *self {
            Primitive::Box { h, w, l } => [h, w, l],
            Primitive::Cylinder { d, l } => [d, d, l],
            Primitive::Sphere { d } => [d, d, d],
        }
    }

    /// A collider centred on the object frame (x = w, y = l, z = h).
    pub fn collider(&self) -> ColliderBuilder {
        match *self {
            Primitive::Box { h, w, l } => ColliderBuilder::cuboid((w / 2.0) as f32, (l / 2.0) as f32, (h / 2.0) as f32),
            // rapier's cylinder axis is y: exactly our l axis.
            Primitive::Cylinder { d, l } => ColliderBuilder::cylinder((l / 2.0) as f32, (d / 2.0) as f32),
            Primitive::Sphere { d } => ColliderBuilder::ball((d / 2.0) as f32),
        }
    }

    /// The `box:HxWxL`-style name.
    pub fn name(&self) -> String {
        let mm = |v: f64| (v * 1000.0 * 1000.0).round() / 1000.0;
        match *self {
            Primitive::Box { h, w, l } => format!("box:{}x{}x{}", mm(h), mm(w), mm(l)),
            Primitive::Cylinder { d, l } => format!("cylinder:{}x{}", mm(d), mm(l)),
            Primitive::Sphere { d } => format!("sphere:{}", mm(d)),
        }
    }
}

/// Object names: 1 to 40 of lowercase ASCII letters, digits, `_` and `-`, starting with a letter or digit.
pub fn check_name(name: &str) -> std::result::Result<(), String> {
    let ok = !name.is_empty()
        && name.len() <= 40
        && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-')
        && name.chars().next().is_some_and(|c| c.is_ascii_alphanumeric());
    if ok {
        Ok(())
    } else {
        Err(format!("'{name}' is not an object name: use 1 to 40 lowercase letters, digits, '_' or '-'"))
    }
}

/// Whether `text` can name an object for `objects::resolve_object` (what a scene file's `[object]
/// shape` is checked with when it is loaded, before any objects folder is known): a valid
/// primitive, an object name, or a file name with a mesh or sidecar extension.
pub fn check_object_arg(text: &str) -> std::result::Result<(), String> {
    let t = text.trim();
    let path = Path::new(t);
    if t.contains(':') && !path.is_file() {
        return Primitive::parse(t).map(|_| ());
    }
    if check_name(t).is_ok() || is_object_file(path) {
        return Ok(());
    }
    Err(format!(
        "'{t}' is not an object: expected a primitive (box:HxWxL, cylinder:DxL or sphere:D, mm), an object name (lowercase letters, digits, '_' or '-') or a mesh file"
    ))
}

/// Whether `path` names a file an object can be loaded from: a mesh (OBJ, STL, PLY, any case)
/// or a sidecar (TOML).
fn is_object_file(path: &Path) -> bool {
    let ext = path.extension().and_then(|x| x.to_str()).map(str::to_ascii_lowercase);
    matches!(ext.as_deref(), Some("obj" | "stl" | "ply" | "toml"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_three_primitives() {
        assert_eq!(Primitive::parse("box:40x60x100").unwrap().extents(), [0.04, 0.06, 0.1]);
        assert_eq!(Primitive::parse("cylinder:30x120").unwrap().extents(), [0.03, 0.03, 0.12]);
        assert_eq!(Primitive::parse("sphere:50").unwrap().extents(), [0.05; 3]);
        assert_eq!(Primitive::parse("box:40x60x100").unwrap().name(), "box:40x60x100");
    }

    #[test]
    fn refuses_bad_primitives() {
        for bad in ["box:40x60", "cube:40", "box:40xax100", "sphere:-5", "sphere:NaN", "box40x60x100", "sphere:0"] {
            assert!(Primitive::parse(bad).is_err(), "{bad}");
        }
    }
}
