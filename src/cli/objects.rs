//! `graspbench objects`: list, check, add and generate object meshes.

use super::flags::LoadArgs;
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use graspbench::objects::generate::{write_paper_objects, GENERATED_SOURCE};
use graspbench::objects::{
    add_object, check_path, mesh_files, resolve_object, Added, CheckLine, LoadOptions, Mesh, NewObject, ObjectsDir, ReadLimits,
    ResolvedObject, Scale, Sidecar, Units, Verdict,
};
use graspbench::scene::SceneSpec;
use std::path::{Path, PathBuf};

/// `graspbench objects`.
#[derive(Debug, Args)]
#[command(after_help = "Layout: objects/<name>.obj (or .stl, .ply) beside objects/<name>.toml, its sidecar; \
                        decompositions are cached in objects/.cache/.\n\nAxes: z is up (the mesh rests on its lowest face as \
                        written), x and y horizontal. Sizes are printed h x w x l: h along z, w <= l the shorter and \
                        the longer horizontal extent, as the learners perceive them (at theta = 0, phi = 0 the fingers \
                        close across w).\n\nExamples:\n  graspbench objects check objects/\n  \
                        graspbench objects add scan.stl --name mug --units mm --mass 0.3\n  \
                        graspbench objects add duck.obj --name duck --units m --scale 0.05   # a unitless mesh, URDF scale 0.05")]
pub struct ObjectsArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: ObjectsCommand,
}

/// The `objects` subcommands.
#[derive(Debug, Subcommand)]
pub enum ObjectsCommand {
    /// List the objects in a folder: name, mesh, units, size, mass, friction, source, licence.
    /// Sizes are h x w x l mm as the learners perceive them: h vertical, w ≤ l the shorter and
    /// the longer horizontal extent.
    List(ListArgs),
    /// Check meshes (a file, a sidecar or a folder): one line per mesh, `ok`, `warning: ...` or
    /// `error: ...`; exits 1 if any mesh is unusable.
    Check(CheckArgs),
    /// Add a mesh as an object: validate it, copy it into the folder, record its centring
    /// offset in a new sidecar and prepare (cache) its convex decomposition.
    Add(AddArgs),
    /// Write the paper's six objects (section 3.3, figure 7) as OBJ meshes with sidecars.
    Generate(GenerateArgs),
    /// Generate an object suite of procedural shapes (superquadrics over the whole ε range,
    /// tapered and bent; L, T, U and H extrusions; turned parts), measure each one's
    /// complexity and difficulty, and split them into train, test_similar and test_novel.
    Procedural(super::suite::ProceduralArgs),
    /// List, check or create an object suite (a folder with a suite.toml).
    Suite(super::suite::SuiteArgs),
    /// Import URDF objects (one link, one mesh each) into a folder; those that cannot be
    /// imported are listed with their reasons.
    ImportUrdf(super::urdf::ImportUrdfArgs),
}

/// The object of `--object` (or the scene's default), resolved; the error names the flag or the
/// scene file.
pub(super) fn object_arg(arg: Option<&str>, spec: &SceneSpec, objects: Option<&Path>, load: &LoadArgs) -> Result<ResolvedObject> {
    let (text, from) = match arg {
        Some(a) => (a, "--object".to_string()),
        None => (spec.object.shape.as_str(), "the scene's [object] shape".to_string()),
    };
    let dir = ObjectsDir::locate(objects)?;
    let object = resolve_object(text, dir.path(), &load.options()).with_context(|| from)?;
    if let Some(mesh) = object.mesh() {
        for w in &mesh.warnings {
            eprintln!("warning: {}: {w}", mesh.path.display());
        }
    }
    Ok(object)
}

/// `graspbench objects list`.
#[derive(Debug, Args)]
pub struct ListArgs {
    /// The objects folder.
    #[arg(long, default_value = "objects")]
    pub dir: PathBuf,
    /// Refuse meshes with more triangles than this.
    #[arg(long, default_value_t = ReadLimits::default().max_triangles)]
    pub max_triangles: usize,
}

/// `graspbench objects check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// A mesh, a sidecar or a folder of meshes.
    pub path: PathBuf,
    /// Also drop each object on the foam pad and check that it comes to rest: on SCENE's pad,
    /// or without a value (`DIR --settle`) on the default scene's (scenes/lab.toml here, else
    /// the built-in one), as `trial` does.
    #[arg(long, value_name = "SCENE", num_args = 0..=1)]
    pub settle: Option<Option<PathBuf>>,
    /// Multiply the meshes' coordinates by S (or by X, Y, Z along each axis: `--scale 1,1,2`)
    /// before reading them in their units, in place of a sidecar's `scale` (the URDF `<mesh
    /// scale>` convention: a unitless 1-unit mesh meant 50 mm across needs --scale 50).
    #[arg(long, value_name = "S|X,Y,Z", value_parser = parse_scale)]
    pub scale: Option<Scale>,
    /// Loading options.
    #[command(flatten)]
    pub load: LoadArgs,
}

/// `graspbench objects add`.
#[derive(Debug, Args)]
pub struct AddArgs {
    /// The mesh file (.obj, .stl or .ply).
    pub mesh: PathBuf,
    /// The object's name: lowercase letters, digits, `_` and `-`.
    #[arg(long)]
    pub name: String,
    /// Units of the mesh's coordinates (after --scale).
    #[arg(long, value_parser = parse_units)]
    pub units: Units,
    /// Multiply the mesh's coordinates by S (or by X, Y, Z along each axis: `--scale
    /// 0.015,0.015,0.03`) before reading them in --units (the URDF `<mesh scale>` convention;
    /// recorded as `scale` in the sidecar, a number or `[x, y, z]`).
    #[arg(long, value_name = "S|X,Y,Z", default_value = "1", value_parser = parse_scale)]
    pub scale: Scale,
    /// Mass, kg.
    #[arg(long, value_name = "KG", conflicts_with = "density")]
    pub mass: Option<f64>,
    /// Density, kg/m³ (the mass is this times the mesh's volume); 1000 if neither is given.
    #[arg(long, value_name = "KG_PER_M3")]
    pub density: Option<f64>,
    /// Coulomb friction coefficient of its surface.
    #[arg(long, default_value_t = 0.5)]
    pub friction: f64,
    /// Free text for the sidecar.
    #[arg(long, default_value = "")]
    pub notes: String,
    /// Where the mesh came from (default: the path it was added from).
    #[arg(long)]
    pub source: Option<String>,
    /// The mesh's licence (an SPDX name such as CC0-1.0, CC-BY-4.0).
    #[arg(long, default_value = "unknown")]
    pub license: String,
    /// The objects folder.
    #[arg(long, default_value = "objects")]
    pub dir: PathBuf,
    /// Replace an object of the same name.
    #[arg(long)]
    pub force: bool,
    /// Loading options.
    #[command(flatten)]
    pub load: LoadArgs,
}

/// `graspbench objects generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// The folder to write into.
    #[arg(long, visible_alias = "dir", default_value = "objects")]
    pub out: PathBuf,
    /// Loading options (the six are checked and their decompositions cached after writing).
    #[command(flatten)]
    pub load: LoadArgs,
}

fn parse_units(s: &str) -> std::result::Result<Units, String> {
    s.parse()
}

fn parse_scale(s: &str) -> std::result::Result<Scale, String> {
    s.parse()
}

pub(super) fn objects(args: &ObjectsArgs) -> Result<()> {
    match &args.command {
        ObjectsCommand::List(a) => list(a),
        ObjectsCommand::Check(a) => check(a),
        ObjectsCommand::Add(a) => add(a),
        ObjectsCommand::Generate(a) => generate(a),
        ObjectsCommand::Procedural(a) => super::suite::procedural(a),
        ObjectsCommand::Suite(a) => super::suite::suite(a),
        ObjectsCommand::ImportUrdf(a) => super::urdf::import_urdf(a),
    }
}

fn list(args: &ListArgs) -> Result<()> {
    let files = mesh_files(&args.dir)?;
    if files.is_empty() {
        bail!("{}: no meshes (.obj, .stl or .ply)", args.dir.display());
    }
    let limits = ReadLimits { max_triangles: args.max_triangles, ..ReadLimits::default() };
    println!(
        "{:<16} {:<20} {:<5} {:>22} {:>8} {:>8} {:>9}  source; licence",
        "name", "mesh", "units", "h x w x l mm", "mass kg", "friction", "triangles"
    );
    for f in files {
        let file = f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let sidecar_path = Sidecar::path_for(&f);
        let sidecar = if sidecar_path.is_file() { Some(Sidecar::load(&sidecar_path)) } else { None };
        let (sidecar, note) = match sidecar {
            Some(Ok(s)) => (s, ""),
            Some(Err(e)) => {
                println!("{file}: error: {e}");
                continue;
            }
            None => (Sidecar::assumed(&f, Units::Mm), " (no sidecar)"),
        };
        match Mesh::load_scaled(&f, sidecar.units, sidecar.scale, &limits) {
            Ok(mesh) => {
                let [h, w, l] = mesh.stats.hwl_mm();
                let mass = sidecar.mass_kg.unwrap_or_else(|| sidecar.density_kg_per_m3.unwrap_or(0.0) * mesh.stats.volume_m3);
                println!(
                    "{:<16} {:<20} {:<5} {:>22} {:>8.3} {:>8} {:>9}  {}; {}{note}",
                    sidecar.name,
                    file,
                    sidecar.units.as_str(),
                    format!("{h:.1} x {w:.1} x {l:.1}"),
                    mass,
                    sidecar.friction,
                    mesh.stats.triangles,
                    sidecar.source,
                    sidecar.license
                );
            }
            Err(e) => println!("{file}: error: {e}"),
        }
    }
    Ok(())
}

fn check(args: &CheckArgs) -> Result<()> {
    let scene = match &args.settle {
        Some(path) => Some(SceneSpec::locate(path.as_deref())?.0),
        None => None,
    };
    // A panic inside a dependency is reported on the mesh's line; keep its message off stderr.
    std::panic::set_hook(Box::new(|_| {}));
    let options = LoadOptions { scale: args.scale, ..args.load.options() };
    let lines = check_path(&args.path, &options, scene.as_ref())?;
    let _ = std::panic::take_hook();
    report(&lines)
}

/// Prints the lines; an error if any mesh is unusable.
fn report(lines: &[CheckLine]) -> Result<()> {
    for l in lines {
        println!("{l}");
    }
    let bad = lines.iter().filter(|l| l.verdict == Verdict::Error).count();
    if bad > 0 {
        bail!("{bad} of {} meshes are unusable", lines.len());
    }
    Ok(())
}

fn add(args: &AddArgs) -> Result<()> {
    graspbench::objects::check_name(&args.name).map_err(anyhow::Error::msg)?;
    let ext = args.mesh.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let sidecar_path = Sidecar::path_for(&args.dir.join(format!("{}.{ext}", args.name)));
    if sidecar_path.exists() && !args.force {
        bail!("{} exists: choose another --name, or --force to replace it", sidecar_path.display());
    }
    let new = NewObject {
        name: args.name.clone(),
        mesh: args.mesh.clone(),
        units: args.units,
        scale: args.scale,
        mass_kg: args.mass,
        density_kg_per_m3: args.density,
        friction: args.friction,
        notes: args.notes.clone(),
        source: args.source.clone().unwrap_or_else(|| format!("added from {}", args.mesh.display())),
        license: args.license.clone(),
    };
    let options = args.load.options();
    let added = add_object(&args.dir, &new, true, &options)?;
    println!("added {} as {} with {}", args.mesh.display(), added.mesh.display(), added.sidecar.display());
    print_added(&added, args.scale, args.units, &options);
    Ok(())
}

/// The size, mass, centring and decomposition of an object just added.
fn print_added(added: &Added, scale: Scale, units: Units, options: &LoadOptions) {
    let object = &added.object;
    let c = object.mesh.centroid_offset;
    let [h, w, l] = object.mesh.stats.hwl_mm();
    let r = &object.decomposition.report;
    println!("  size {h:.1} x {w:.1} x {l:.1} mm (h x w x l), mass {:.3} kg, {} triangles", object.mass_kg, object.mesh.stats.triangles);
    println!(
        "  centroid at ({:.4}, {:.4}, {:.4}) {} in the file's coordinates: recorded as centroid_offset",
        c[0],
        c[1],
        c[2],
        if scale.is_one() { units.as_str() } else { "units" }
    );
    println!(
        "  decomposition: {} hull{}, hull/mesh volume {:.2} (convex hull {:.2}), {:.2} s{}",
        r.hulls,
        if r.hulls == 1 { "" } else { "s" },
        r.volume_ratio,
        r.convex_hull_ratio,
        r.seconds,
        options.cache_for(&added.mesh).map(|d| format!(", cached in {}", d.display())).unwrap_or_default()
    );
    for w in &object.warnings {
        println!("  warning: {w}");
    }
}

fn generate(args: &GenerateArgs) -> Result<()> {
    let written = write_paper_objects(&args.out)?;
    println!("wrote {} objects to {} ({GENERATED_SOURCE}, CC0-1.0):", written.len(), args.out.display());
    let options = args.load.options();
    let lines: Vec<CheckLine> = written.iter().map(|p| graspbench::objects::check_file(p, &options, None)).collect();
    report(&lines)
}
