//! Statistics of benchmark scores and logged trials, as pure functions of arrays: the
//! aggregates of Agarwal et al. (NeurIPS 2021, the `rliable` library) with stratified
//! bootstrap intervals ([`aggregate`]), sample sizes and minimum detectable differences
//! ([`power`]), and off-policy estimators of a policy's hit rate from a log ([`ope`]).
//!
//! Every random draw comes from a generator the caller passes in, named by (seed, job,
//! purpose) ([`crate::seed::Purpose::Bootstrap`], [`stream_for`]): the same inputs give the
//! same intervals byte for byte. This layer imports only `error` and `seed`.

pub use aggregate::{
    estimate, iqm, mean, percentile, performance_profile, performance_profile_band, probability_of_improvement, stratified_bootstrap_ci,
    stratified_bootstrap_pair_ci, Estimate, BOOTSTRAP_REPS,
};
pub use compare::{learner_aggregates, LearnerAggregates};
pub use multiple::{simultaneous_from_ci95, simultaneous_interval};
pub use ope::{effective_sample_size, gaussian_kernel, kernel_bandwidth, off_policy, OffPolicyEstimate, OffPolicySample};
pub use power::{epochs_needed, minimum_detectable_difference, sample_sd};
pub use proportions::{difference95, wilson95};

pub mod aggregate;
pub mod compare;
pub mod multiple;
pub mod ope;
pub mod power;
pub mod proportions;

use crate::seed::{ExpRng, Purpose, SeedStream};

/// The bootstrap generator of master seed `seed` for the quantity named `name` (e.g.
/// `iqm:ie_id3`): its job number is a hash of the name, so a learner's interval does not
/// depend on which other learners a table holds or in what order.
pub fn stream_for(seed: u64, name: &str) -> ExpRng {
    let hash = blake3::hash(name.as_bytes());
    let mut job = [0u8; 8];
    job.copy_from_slice(&hash.as_bytes()[..8]);
    SeedStream::new(seed).stream(u64::from_le_bytes(job), Purpose::Bootstrap)
}
