//! `graspbench objects import-urdf`: URDF objects (PyBullet's random objects, YCB and EGAD
//! conversions) into an objects folder, with every one left out listed with its reason.

use super::flags::LoadArgs;
use anyhow::{bail, Result};
use clap::Args;
use graspbench::objects::DEFAULT_DENSITY_KG_PER_M3;
use graspbench::run::{find_urdfs, import_urdfs, UrdfImportOptions, IMPORT_RECORD};
use std::path::PathBuf;

/// `graspbench objects import-urdf`.
#[derive(Debug, Args)]
#[command(after_help = "Each URDF must describe one link whose collision (else visual) geometry is one mesh \
                        (OBJ, STL or PLY; <mesh scale> per axis, in metres, as URDF is). Its <inertial><mass> \
                        and PyBullet's <contact><lateral_friction> are used where given. A URDF that cannot be \
                        imported is listed with its reason, here and in DIR/import.json.\n\nExamples:\n  \
                        graspbench objects import-urdf random_urdfs/ --dir suites/pybullet --license Zlib\n  \
                        graspbench objects suite create suites/pybullet --trials 16   # then split it")]
pub struct ImportUrdfArgs {
    /// URDF files, or folders searched recursively for *.urdf.
    #[arg(required = true)]
    pub urdf: Vec<PathBuf>,
    /// The objects folder to add them to (created if missing).
    #[arg(long)]
    pub dir: PathBuf,
    /// Licence of the meshes (an SPDX name such as Zlib, CC-BY-4.0), recorded per object.
    #[arg(long, default_value = "unknown")]
    pub license: String,
    /// Where they come from (a package, a URL, a paper), recorded per object beside its URDF.
    #[arg(long)]
    pub source: Option<String>,
    /// Friction of an object whose URDF gives none.
    #[arg(long, default_value_t = graspbench::objects::DEFAULT_FRICTION)]
    pub friction: f64,
    /// Density, kg/m³, of an object whose URDF gives no positive mass.
    #[arg(long, default_value_t = DEFAULT_DENSITY_KG_PER_M3)]
    pub density: f64,
    /// Replace objects of the same name already in the folder.
    #[arg(long)]
    pub force: bool,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Loading options.
    #[command(flatten)]
    pub load: LoadArgs,
}

pub(super) fn import_urdf(args: &ImportUrdfArgs) -> Result<()> {
    let urdfs = find_urdfs(&args.urdf)?;
    let bar = super::output::progress_bar(urdfs.len() as u64, "URDFs", "read");
    let options = UrdfImportOptions {
        sources: urdfs,
        dir: args.dir.clone(),
        license: args.license.clone(),
        source: args.source.clone(),
        friction: args.friction,
        density_kg_per_m3: args.density,
        replace: args.force,
        threads: args.threads,
        load: args.load.options(),
    };
    let import = import_urdfs(&options, &|| bar.inc(1))?;
    bar.finish_and_clear();
    for r in &import.rejected {
        eprintln!("left out {}: {}", r.urdf.display(), r.reason);
    }
    let total = import.imported.len() + import.rejected.len();
    println!(
        "imported {} of {total} URDFs into {} ({} left out, listed in {})",
        import.imported.len(),
        args.dir.display(),
        import.rejected.len(),
        args.dir.join(IMPORT_RECORD).display()
    );
    if import.imported.is_empty() {
        bail!("no URDF could be imported");
    }
    Ok(())
}
