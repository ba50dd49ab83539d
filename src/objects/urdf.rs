//! Reading an object from a URDF file (`graspbench objects import-urdf`): most public object
//! sets (PyBullet's random objects, YCB and EGAD conversions) ship one URDF per object, a
//! single link whose collision geometry is a mesh with a per-axis `<mesh scale>`, its mass in
//! `<inertial><mass>` and, as a simulator extension, `<contact><lateral_friction>`.
//!
//! urdf-rs reads the robot description; quick-xml reads the `<contact>` block that urdf-rs
//! skips. What an object needs and a URDF does not say (units: URDF is in metres; friction
//! and mass when absent) is left to the caller's defaults. Everything this importer cannot
//! represent is refused with a reason, never guessed: several links or collision elements,
//! primitive geometry, a turned `<origin>`, a mesh it cannot find.

use super::scale::Scale;
use quick_xml::events::Event;
use std::path::{Path, PathBuf};

/// The part of a URDF file an object is made of.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfObject {
    /// The robot's name (`<robot name>`), as written.
    pub robot: String,
    /// The collision mesh, resolved against the URDF's folder.
    pub mesh: PathBuf,
    /// `<mesh scale>`: the factor of each axis, metres per mesh unit.
    pub scale: Scale,
    /// `<inertial><mass value>`, kg, when given and positive.
    pub mass_kg: Option<f64>,
    /// `<contact><lateral_friction value>`, when given.
    pub friction: Option<f64>,
}

/// Reads the object described by the URDF file at `path`. The error is one sentence saying
/// what in the file cannot be imported (the caller names the file).
pub fn read_urdf(path: &Path) -> Result<UrdfObject, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read it: {e}"))?;
    let robot = urdf_rs::read_from_string(&text).map_err(|e| format!("not a URDF robot description: {e}"))?;
    let with_geometry: Vec<&urdf_rs::Link> = robot.links.iter().filter(|l| !l.collision.is_empty() || !l.visual.is_empty()).collect();
    let link = match with_geometry.as_slice() {
        [link] => *link,
        [] => return Err("no link has collision or visual geometry".into()),
        more => return Err(format!("{} links have geometry: only single-link objects are imported", more.len())),
    };
    // The collision geometry is what the physics uses; a link with only a visual mesh gets that.
    let (geometry, origin, element) = match (link.collision.as_slice(), link.visual.as_slice()) {
        ([c], _) => (&c.geometry, &c.origin, "collision"),
        ([], [v]) => (&v.geometry, &v.origin, "visual"),
        ([], more) => return Err(format!("link '{}' has {} visual elements and no collision: one mesh is needed", link.name, more.len())),
        (more, _) => {
            return Err(format!("link '{}' has {} collision elements: only one mesh per object is imported", link.name, more.len()))
        }
    };
    if origin.rpy.iter().any(|a| a.abs() > 1e-9) {
        return Err(format!("the {element} <origin rpy> turns the mesh ({:?}): only unturned meshes are imported", *origin.rpy));
    }
    let (filename, scale) = match geometry {
        urdf_rs::Geometry::Mesh { filename, scale } => (filename, scale.map_or(Scale::ONE, |s| Scale(*s))),
        other => return Err(format!("the {element} geometry is a primitive ({}), not a mesh", primitive_name(other))),
    };
    scale.check().map_err(|e| format!("<mesh scale>: {e}"))?;
    let mesh = resolve_mesh(path, filename)?;
    let mass_kg = Some(link.inertial.mass.value).filter(|m| m.is_finite() && *m > 0.0);
    Ok(UrdfObject { robot: robot.name.clone(), mesh, scale, mass_kg, friction: lateral_friction(&text)? })
}

fn primitive_name(g: &urdf_rs::Geometry) -> &'static str {
    match g {
        urdf_rs::Geometry::Box { .. } => "box",
        urdf_rs::Geometry::Cylinder { .. } => "cylinder",
        urdf_rs::Geometry::Capsule { .. } => "capsule",
        urdf_rs::Geometry::Sphere { .. } => "sphere",
        urdf_rs::Geometry::Mesh { .. } => "mesh",
    }
}

/// The mesh file a `<mesh filename>` names, relative to the URDF's folder (`file://` allowed;
/// a ROS `package://` path only when the file lies at that path below the URDF's folder).
fn resolve_mesh(urdf: &Path, filename: &str) -> Result<PathBuf, String> {
    let base = urdf.parent().unwrap_or(Path::new("."));
    let candidate = if let Some(rest) = filename.strip_prefix("package://") {
        // package://<package>/<path>: try <path> beside the URDF.
        base.join(rest.split_once('/').map_or(rest, |(_, path)| path))
    } else {
        let plain = filename.strip_prefix("file://").unwrap_or(filename);
        base.join(plain)
    };
    if candidate.is_file() {
        Ok(candidate)
    } else {
        Err(format!("its mesh '{filename}' is not at {}", candidate.display()))
    }
}

/// `<contact><lateral_friction value="…"/></contact>` (PyBullet's extension), if present.
fn lateral_friction(text: &str) -> Result<Option<f64>, String> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut in_contact = false;
    loop {
        match reader.read_event().map_err(|e| format!("not well-formed XML: {e}"))? {
            Event::Start(e) if e.local_name().as_ref() == b"contact" => in_contact = true,
            Event::End(e) if e.local_name().as_ref() == b"contact" => in_contact = false,
            Event::Start(e) | Event::Empty(e) if in_contact && e.local_name().as_ref() == b"lateral_friction" => {
                let attribute = e.try_get_attribute("value").map_err(|e| format!("<lateral_friction>: {e}"))?;
                let value = attribute.ok_or("<lateral_friction> has no value")?;
                let text = value.unescape_value().map_err(|e| format!("<lateral_friction value>: {e}"))?;
                let mu: f64 = text.trim().parse().map_err(|_| format!("<lateral_friction value=\"{text}\"> is not a number"))?;
                return Ok(Some(mu));
            }
            Event::Eof => return Ok(None),
            _ => {}
        }
    }
}

/// A sidecar name made from a robot's name: lowercase, every character outside letters,
/// digits, `_` and `-` turned into `_` (`"Blob 000"` → `blob_000`); `fallback` (the URDF's
/// file stem) when the robot has no usable name.
pub fn object_name(robot: &str, fallback: &str) -> String {
    let clean = |s: &str| -> String {
        s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c.to_ascii_lowercase() } else { '_' }).collect()
    };
    let name = clean(robot.trim());
    if name.chars().any(|c| c.is_ascii_alphanumeric()) {
        name
    } else {
        clean(fallback)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A URDF in PyBullet's random-object form, written beside an empty mesh file.
    fn write(dir: &Path, body: &str) -> PathBuf {
        std::fs::write(dir.join("part.obj"), "v 0 0 0\n").unwrap();
        let path = dir.join("part.urdf");
        std::fs::write(&path, format!("<robot name=\"Blob 007\">{body}</robot>")).unwrap();
        path
    }

    const LINK: &str = r#"<link name="obj">
        <contact><lateral_friction value="0.8"/><rolling_friction value="0.0"/></contact>
        <inertial><origin rpy="0 0 0" xyz="0 0 0"/><mass value="0.1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="0"/></inertial>
        <visual><geometry><mesh filename="part.obj" scale="0.015 0.015 0.03"/></geometry></visual>
        <collision><origin rpy="0 0 0" xyz="0 0 0.01"/><geometry><mesh filename="part.obj" scale="0.015 0.015 0.03"/></geometry></collision>
    </link>"#;

    #[test]
    fn a_pybullet_style_urdf_gives_its_mesh_scale_mass_and_friction() {
        let dir = tempfile::tempdir().unwrap();
        let o = read_urdf(&write(dir.path(), LINK)).unwrap();
        assert_eq!(o.robot, "Blob 007");
        assert_eq!(o.mesh, dir.path().join("part.obj"));
        assert_eq!(o.scale, Scale([0.015, 0.015, 0.03]));
        assert_eq!((o.mass_kg, o.friction), (Some(0.1), Some(0.8)));
        assert_eq!(object_name(&o.robot, "part"), "blob_007");
        assert_eq!(object_name(" ", "Part-1"), "part-1");
    }

    #[test]
    fn what_cannot_be_imported_is_refused_with_its_reason() {
        let dir = tempfile::tempdir().unwrap();
        let cases = [
            (LINK.replace("rpy=\"0 0 0\" xyz=\"0 0 0.01\"", "rpy=\"0 1.57 0\" xyz=\"0 0 0\""), "turns the mesh"),
            (
                LINK.replace(
                    "<mesh filename=\"part.obj\" scale=\"0.015 0.015 0.03\"/></geometry></collision>",
                    "<box size=\"1 1 1\"/></geometry></collision>",
                ),
                "primitive (box)",
            ),
            (
                LINK.replace(
                    "filename=\"part.obj\" scale=\"0.015 0.015 0.03\"/></geometry></collision>",
                    "filename=\"gone.obj\"/></geometry></collision>",
                ),
                "'gone.obj' is not at",
            ),
            (format!("{LINK}{}", LINK.replace("name=\"obj\"", "name=\"lid\"")), "2 links have geometry"),
            ("<link name=\"empty\"/>".to_string(), "no link has collision or visual geometry"),
            (LINK.replace("value=\"0.8\"", "value=\"slippery\""), "is not a number"),
        ];
        for (body, expected) in cases {
            let err = read_urdf(&write(dir.path(), &body)).unwrap_err();
            assert!(err.contains(expected), "{err:?} should say {expected:?}");
        }
        std::fs::write(dir.path().join("bad.urdf"), "<robot><link").unwrap();
        assert!(read_urdf(&dir.path().join("bad.urdf")).unwrap_err().contains("not a URDF robot description"));
    }

    #[test]
    fn absent_mass_and_friction_are_left_to_the_caller() {
        let dir = tempfile::tempdir().unwrap();
        let body = LINK.replace("<mass value=\"0.1\"/>", "<mass value=\"0\"/>").replace("<lateral_friction value=\"0.8\"/>", "");
        let o = read_urdf(&write(dir.path(), &body)).unwrap();
        assert_eq!((o.mass_kg, o.friction), (None, None));
        let package = LINK.replace("filename=\"part.obj\"", "filename=\"package://objects/part.obj\"");
        assert_eq!(read_urdf(&write(dir.path(), &package)).unwrap().mesh, dir.path().join("part.obj"));
    }
}
