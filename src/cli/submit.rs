//! `graspbench submit` and `graspbench verify`: a run packed into one file, and a packed run
//! accepted only if a sample of its epochs re-runs here byte for byte.

use anyhow::{bail, Result};
use clap::Args;
use graspbench::run::{pack, unpack, verify, write_bundle, BinaryId, Bundle, VerifyOptions};
use std::path::PathBuf;

/// `graspbench submit`.
#[derive(Debug, Args)]
#[command(after_help = "Example:\n  graspbench submit results/bench/sim-kinematic-v1 --out sim-kinematic-v1.submission.json")]
pub struct SubmitArgs {
    /// The benchmark run folder.
    pub run: PathBuf,
    /// The bundle to write.
    #[arg(long)]
    pub out: PathBuf,
}

/// `graspbench verify`.
#[derive(Debug, Args)]
#[command(
    after_help = "Exits 0 when the bundle is accepted, 1 with the reason (the part that failed) when it is refused.\nExample:\n  graspbench verify sim-kinematic-v1.submission.json --out results/submitted/sim-kinematic-v1"
)]
pub struct VerifyArgs {
    /// The bundle `graspbench submit` wrote.
    pub bundle: PathBuf,
    /// Epochs re-run per learner, chosen by the bundle's hash.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..))]
    pub epochs_per_learner: u64,
    /// On acceptance, write the run folder here with its `verified.json` mark (the leaderboard
    /// then marks its rows verified).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub(super) fn submit(args: &SubmitArgs) -> Result<()> {
    let bundle = pack(&args.run)?;
    let path = write_bundle(&bundle, &args.out)?;
    println!("wrote {} (blake3 {}; {} learners)", path.display(), bundle.hash(), bundle.learners.len());
    Ok(())
}

pub(super) fn verify_cmd(args: &VerifyArgs) -> Result<()> {
    let bundle = Bundle::read(&args.bundle)?;
    let verifier = BinaryId::current();
    let options = VerifyOptions { epochs_per_learner: args.epochs_per_learner as usize, verifier: verifier.clone() };
    match verify(&bundle, &options)? {
        Ok(accepted) => {
            println!(
                "accepted {} (blake3 {}): {} epochs re-ran byte for byte: {}",
                args.bundle.display(),
                accepted.bundle_hash,
                accepted.rerun.len(),
                accepted.rerun.iter().map(|(k, e)| format!("{k}#{e}")).collect::<Vec<_>>().join(", ")
            );
            if let Some(out) = &args.out {
                unpack(&bundle, &accepted, out, &verifier)?;
                println!("wrote {} with verified.json", out.display());
            }
            Ok(())
        }
        Err(refusal) => bail!("refused {}: {refusal}", args.bundle.display()),
    }
}
