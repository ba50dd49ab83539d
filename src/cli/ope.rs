//! `graspbench ope`: a policy's hit rate estimated from a run's logged trials.

use anyhow::Result;
use clap::Args;
use graspbench::learn::LearnerSpec;
use graspbench::report::ope::{off_policy_evaluation, OpeOptions};
use std::path::PathBuf;

/// `graspbench ope`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  graspbench bench --task sim-kinematic-v1 --learner random --epochs 40 --out runs/random\n  graspbench ope runs/random --policy ie_id3\n  graspbench ope runs/random --policy kernel_beta --train-epochs 5 --json\n\nThe target is the policy's greedy action (exploit) after learning from the logger's first\n--train-epochs epochs; it is evaluated on the logger's later attempts. Estimators: IPS,\nself-normalised IPS and doubly robust (an ID3 reward model cross-fitted on the evaluated epochs),\nkernel-smoothed for the continuous actions (Kallus and Zhou 2018), 95% normal intervals."
)]
pub struct OpeArgs {
    /// A simulation benchmark run folder (with trials.csv and task.json).
    pub run: PathBuf,
    /// The target: a learner spec whose greedy policy is evaluated.
    #[arg(long, value_parser = LearnerSpec::parse)]
    pub policy: LearnerSpec,
    /// The run's learner whose trials form the log.
    #[arg(long, default_value = "random")]
    pub logger: String,
    /// The logger's first epochs, learned from by the target and the reward model.
    #[arg(long, default_value_t = 1)]
    pub train_epochs: u32,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub(super) fn ope(args: &OpeArgs) -> Result<()> {
    let options = OpeOptions { policy: args.policy.clone(), logger: args.logger.clone(), train_epochs: args.train_epochs };
    let r = off_policy_evaluation(&args.run, &options)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    let e = &r.estimate;
    println!(
        "task {}: policy {} learned from {} trials of {} (epochs < {}), evaluated on {} logged trials (logged hit rate {:.3})",
        r.task, r.policy, r.train_trials, r.logger, r.train_epochs, e.n, r.logged_hit_rate
    );
    let bandwidth: Vec<String> = r.action_names.iter().zip(&r.bandwidth).map(|(n, h)| format!("{n} {h:.3}")).collect();
    println!("kernel bandwidth: {} ({})", bandwidth.join(", "), r.bandwidth_rule);
    for (name, x) in [("IPS", e.ips), ("self-normalised IPS", e.snips), ("doubly robust", e.doubly_robust)] {
        println!("{name:<20} {:.4} [{:.4}, {:.4}]", x.value, x.ci95[0], x.ci95[1]);
    }
    println!("effective sample size {:.1} of {}", e.effective_sample_size, e.n);
    Ok(())
}
