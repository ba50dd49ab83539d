//! `graspbench tree`: fit an ID3 tree to a CSV of exemplars.

use anyhow::{bail, Context, Result};
use clap::Args;
use graspbench::learn::csv_data::{read_exemplars, CsvSpec};
use graspbench::learn::Id3Params;
use std::path::PathBuf;

/// `graspbench tree`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example, on a simulation run's own trial log:\n  graspbench tree --train results/paper/sim/trials.csv --label success \\\n    --filter learner=ie_id3 --filter role=learn --filter epoch=0 --features h_mm,w_mm,l_mm,theta_deg,phi_deg"
)]
pub struct TreeArgs {
    /// Training exemplars: a CSV with a header row, real-valued feature columns and a 0/1 label.
    #[arg(long)]
    pub train: PathBuf,
    /// The 0/1 label column.
    #[arg(long)]
    pub label: String,
    /// Test exemplars with the same columns, scored by the fitted tree.
    #[arg(long)]
    pub test: Option<PathBuf>,
    /// C4.5 pruning confidence factor.
    #[arg(long, default_value_t = 0.025, conflicts_with = "no_prune")]
    pub prune: f64,
    /// Do not prune.
    #[arg(long)]
    pub no_prune: bool,
    /// Feature columns (comma-separated); default: every column except the label.
    #[arg(long, value_delimiter = ',')]
    pub features: Option<Vec<String>>,
    /// Keep only rows where COLUMN equals VALUE (repeatable; all must hold).
    #[arg(long, value_name = "COLUMN=VALUE", value_parser = parse_filter)]
    pub filter: Vec<(String, String)>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

fn parse_filter(s: &str) -> std::result::Result<(String, String), String> {
    s.split_once('=').map(|(c, v)| (c.trim().to_string(), v.trim().to_string())).ok_or_else(|| format!("'{s}' is not COLUMN=VALUE"))
}

pub(super) fn tree(args: &TreeArgs) -> Result<()> {
    let valid_prune = args.prune > 0.0 && args.prune < 1.0;
    if !args.no_prune && !valid_prune {
        bail!("invalid --prune {}: expected a confidence factor strictly between 0 and 1", args.prune);
    }
    let spec = CsvSpec { label: args.label.clone(), features: args.features.clone(), filters: args.filter.clone() };
    let train = read_exemplars(&args.train, &spec)?;
    let params = Id3Params { prune_confidence: (!args.no_prune).then_some(args.prune), ..Id3Params::default() };
    let tree = params.fit(&train.to_dataset(&args.train)?);
    let train_accuracy = tree.accuracy(train.pairs());
    let test = match &args.test {
        Some(path) => {
            let spec = CsvSpec { features: Some(train.features.clone()), ..spec };
            let t = read_exemplars(path, &spec)?;
            Some((t.rows.len(), tree.accuracy(t.pairs())))
        }
        None => None,
    };
    if args.json {
        let value = serde_json::json!({
            "features": train.features, "label": args.label, "prune": params.prune_confidence,
            "n_train": train.rows.len(), "n_test": test.map(|t| t.0),
            "n_leaves": tree.n_leaves(), "depth": tree.depth(),
            "train_accuracy": train_accuracy, "test_accuracy": test.map(|t| t.1),
            "tree": tree.to_json(),
        });
        println!("{}", serde_json::to_string_pretty(&value).context("serialising the tree")?);
    } else {
        print!("{}", tree.render());
        println!(
            "{} leaves, depth {}, {} training rows, training accuracy {:.4}",
            tree.n_leaves(),
            tree.depth(),
            train.rows.len(),
            train_accuracy
        );
        if let Some((n, acc)) = test {
            println!("test accuracy {acc:.4} on {n} rows");
        }
    }
    Ok(())
}
