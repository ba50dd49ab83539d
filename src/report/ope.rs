//! Off-policy evaluation of a simulation run's log (`graspbench ope`): how often a target
//! policy would succeed, estimated from the trials another policy logged, without running
//! anything.
//!
//! The target is a learner's greedy policy ([`crate::learn::Learner::exploit`]) after it has
//! learned from the logger's first `train_epochs` epochs, then frozen; it is evaluated on the
//! logger's later epochs (its `learn` and `explore` attempts, each chosen by `select` with a
//! logged propensity). The doubly robust estimate's reward model (an ID3 tree with C4.5
//! pruning, the task's tree settings) is cross-fitted on the evaluated trials: those of odd
//! epochs are predicted by a tree of the even epochs' and the other way round (a tree fitted on
//! the target's own training trials would share its optimism about the leaves it picked). Actions are
//! continuous, so the importance weights are kernel-smoothed ([`crate::stats::ope`]): a
//! product Gaussian kernel renormalised to the action box, bandwidth by
//! [`kernel_bandwidth`]'s rule over the evaluated trials' actions. The target's draws come from
//! the stream (task seed, epoch, [`Purpose::OffPolicy`]).

use super::trial_log::{data, read_trial_log, LoggedTrial};
use crate::error::{Error, Result};
use crate::experiment::{Task, TaskStudy};
use crate::learn::{Action, ActionSpace, Dataset, Id3Params, LearnerContext, LearnerError, LearnerSpec, Outcome, Percept};
use crate::seed::{Purpose, SeedStream};
use crate::stats::{gaussian_kernel, kernel_bandwidth, off_policy, OffPolicyEstimate, OffPolicySample};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The bandwidth rule, as the report states it.
pub const BANDWIDTH_RULE: &str = "h_j = sd_j · n^(−1/(d+4)) per action attribute (Scott's rule), n evaluated trials, d action attributes; product Gaussian kernel renormalised to the action box";

/// What to evaluate, from which log.
#[derive(Debug, Clone)]
pub struct OpeOptions {
    /// The target: a learner whose greedy policy is evaluated.
    pub policy: LearnerSpec,
    /// The learner of the run whose trials form the log (`random` unless told).
    pub logger: String,
    /// The logger's first epochs, which the target and the reward model learn from.
    pub train_epochs: u32,
}

/// A log prepared for the estimators: the evaluated trials, the target's action on each and
/// the reward model's predictions.
#[derive(Debug, Clone)]
pub struct PreparedLog {
    /// The task the run measured.
    pub task: Task,
    /// The action space.
    pub space: ActionSpace,
    /// Trials the target and the reward model learned from.
    pub train_trials: usize,
    /// The evaluated trials, in log order.
    pub trials: Vec<LoggedTrial>,
    /// The target's action on each evaluated trial's percept.
    pub target: Vec<Vec<f64>>,
    /// The kernel's bandwidth per action attribute.
    pub bandwidth: Vec<f64>,
    /// The estimators' inputs, one per evaluated trial.
    pub samples: Vec<OffPolicySample>,
}

/// `graspbench ope`'s answer.
#[derive(Debug, Clone, Serialize)]
pub struct OpeReport {
    /// The run folder.
    pub run: PathBuf,
    /// The task's id and hash.
    pub task: String,
    /// See `task`.
    pub task_hash: String,
    /// The target's spec.
    pub policy: String,
    /// The logging learner.
    pub logger: String,
    /// Epochs the target and the reward model learned from, and their trials.
    pub train_epochs: u32,
    /// See `train_epochs`.
    pub train_trials: usize,
    /// The action attributes and their kernel bandwidths.
    pub action_names: Vec<String>,
    /// See `action_names`.
    pub bandwidth: Vec<f64>,
    /// How the bandwidth was chosen.
    pub bandwidth_rule: String,
    /// The logger's own hit rate on the evaluated trials.
    pub logged_hit_rate: f64,
    /// IPS, SNIPS and DR with intervals, and the effective sample size.
    #[serde(flatten)]
    pub estimate: OffPolicyEstimate,
}

/// Estimates the target's hit rate from the run folder `run`.
pub fn off_policy_evaluation(run: &Path, options: &OpeOptions) -> Result<OpeReport> {
    let log = prepare_log(run, options)?;
    let hits = log.trials.iter().filter(|t| t.success).count();
    Ok(OpeReport {
        run: run.to_path_buf(),
        task: log.task.id.clone(),
        task_hash: log.task.hash(),
        policy: options.policy.key().to_string(),
        logger: options.logger.clone(),
        train_epochs: options.train_epochs,
        train_trials: log.train_trials,
        action_names: log.space.names.clone(),
        bandwidth: log.bandwidth.clone(),
        bandwidth_rule: BANDWIDTH_RULE.into(),
        logged_hit_rate: hits as f64 / log.trials.len() as f64,
        estimate: off_policy(&log.samples),
    })
}

/// Reads the run's task and log, trains the target and the reward model on the training
/// epochs and computes the estimators' inputs on the others. A log that cannot support the
/// estimate (no such logger, nothing to evaluate, a missing or non-positive propensity where
/// the target is evaluated) is an error naming the file, line and column.
pub fn prepare_log(run: &Path, options: &OpeOptions) -> Result<PreparedLog> {
    let task = read_task(run)?;
    let TaskStudy::Sim { oracle, .. } = &task.study else {
        return Err(Error::Results {
            path: run.join("task.json"),
            reason: format!("task {} is not a simulation task: off-policy evaluation reads a simulation run's trials.csv", task.id),
        });
    };
    let study = task.sim_study().ok_or_else(|| Error::Results { path: run.join("task.json"), reason: "not a runnable study".into() })?;
    let grader = oracle.build();
    let (space, percept_names) = (grader.action_space(), grader.percept_names());
    let path = run.join("trials.csv");
    let all = read_trial_log(&path, &percept_names, &space.names)?;
    let logged: Vec<LoggedTrial> =
        all.into_iter().filter(|t| t.learner == options.logger && (t.role == "learn" || t.role == "explore")).collect();
    let (train, trials): (Vec<LoggedTrial>, Vec<LoggedTrial>) = logged.into_iter().partition(|t| t.epoch < options.train_epochs);
    if trials.is_empty() {
        return Err(data(
            &path,
            None,
            Some("learner"),
            format!("no attempts of learner '{}' after epoch {} to evaluate on", options.logger, options.train_epochs),
        ));
    }
    let propensities = trials.iter().map(|t| checked_propensity(&path, t)).collect::<Result<Vec<f64>>>()?;
    let fields = grader.percept_fields();
    let ctx = LearnerContext {
        task: Some(&task.id),
        success_rule: grader.success_rule(),
        ..LearnerContext::of_epoch(&percept_names, &fields, &space, &study.learner_params, task.seed(), 0)
    };
    let target = target_actions(&options.policy, &ctx, &train, &trials)?;
    // Cross-fitted: the trials of odd epochs are predicted by a model of the even ones and
    // the other way round, so no trial is predicted by a model fitted on it or on the trials
    // the target learned from.
    let fold = |parity: u32| trials.iter().filter(|t| t.epoch % 2 == parity).cloned().collect::<Vec<_>>();
    let models = [fold(1), fold(0)].map(|other| reward_model(&other, &percept_names, &space, study.learner_params.tree));
    let bandwidth = kernel_bandwidth(&trials.iter().map(|t| t.action.clone()).collect::<Vec<_>>());
    let samples = trials
        .iter()
        .zip(&target)
        .zip(&propensities)
        .map(|((t, a), &p)| {
            let model = &models[(t.epoch % 2) as usize];
            OffPolicySample {
                reward: f64::from(u8::from(t.success)),
                weight: gaussian_kernel(a, &t.action, &bandwidth, &space.low, &space.high) / p,
                model_logged: model(&t.percept, &t.action),
                model_target: model(&t.percept, a),
            }
        })
        .collect();
    Ok(PreparedLog { task, space, train_trials: train.len(), trials, target, bandwidth, samples })
}

fn read_task(run: &Path) -> Result<Task> {
    let path = run.join("task.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::Results { path, reason: format!("not a task definition: {e}") })
}

/// A logged trial's propensity, refused where it is missing or not positive.
fn checked_propensity(path: &Path, t: &LoggedTrial) -> Result<f64> {
    match t.propensity {
        Some(p) if p > 0.0 => Ok(p),
        other => Err(data(
            path,
            Some(t.line),
            Some("propensity"),
            format!(
                "{} where the target policy is evaluated (learner {}, epoch {}): importance weights need the logging policy's density of every evaluated action; log with a learner that reports its propensity (random, ie_id3)",
                other.map_or("missing".to_string(), |p| format!("{p} (not positive)")),
                t.learner,
                t.epoch
            ),
        )),
    }
}

/// Trains `spec` on `train` (in log order, each trial with its logged quality), then draws its greedy action on each of `trials`.
fn target_actions(spec: &LearnerSpec, ctx: &LearnerContext, train: &[LoggedTrial], trials: &[LoggedTrial]) -> Result<Vec<Vec<f64>>> {
    let fail = |cause: LearnerError| Error::Learner { learner: spec.key().to_string(), epoch: 0, cause: Box::new(cause) };
    let mut learner = spec.build(ctx).map_err(fail)?;
    for t in train {
        let (percept, action) = (Percept(t.percept.clone()), Action(t.action.clone()));
        learner.observe_graded(&percept, &action, Outcome::from_success(t.success), t.quality).map_err(fail)?;
    }
    let seeds = SeedStream::new(ctx.seed);
    let mut actions = Vec::with_capacity(trials.len());
    let mut epoch = None;
    let mut rng = seeds.stream(0, Purpose::OffPolicy);
    for t in trials {
        if epoch != Some(t.epoch) {
            (epoch, rng) = (Some(t.epoch), seeds.stream(u64::from(t.epoch), Purpose::OffPolicy));
        }
        actions.push(learner.exploit(&Percept(t.percept.clone()), ctx.space, &mut rng).map_err(fail)?.0);
    }
    learner.end().map_err(fail)?;
    Ok(actions)
}

/// A reward model: P(success | percept, action) from an ID3 tree on `train` (one half where
/// there are no trials).
fn reward_model(train: &[LoggedTrial], percepts: &[String], space: &ActionSpace, params: Id3Params) -> impl Fn(&[f64], &[f64]) -> f64 {
    let names: Vec<String> = percepts.iter().chain(&space.names).cloned().collect();
    let mut data = Dataset::new(names);
    for t in train {
        let row: Vec<f64> = t.percept.iter().chain(&t.action).copied().collect();
        // Rows were checked finite when read: a push cannot fail.
        let _ = data.push(&row, t.success);
    }
    let tree = (!data.is_empty()).then(|| params.fit(&data));
    move |percept: &[f64], action: &[f64]| {
        let row: Vec<f64> = percept.iter().chain(action).copied().collect();
        tree.as_ref().map_or(0.5, |t| t.predict(&row))
    }
}
