//! Seeded random streams: every draw in graspbench comes from a stream named by
//! (master seed, epoch, purpose), so adding a draw for one purpose never shifts another
//! and results do not depend on how epochs are spread over threads.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The portable generator used everywhere (ChaCha8: fast, and its output is fixed by
/// the rand_chacha crate across platforms and releases, unlike `StdRng` or `SmallRng`).
pub type ExpRng = ChaCha8Rng;

/// What a random stream is used for. Each purpose has its own stream per epoch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Purpose {
    /// The sequence of objects presented to the learner.
    Objects,
    /// The learner's own choices (tie breaks, draws inside a leaf, random actions).
    Learner,
    /// Draws for the greedy classification probe, kept apart so probing never shifts learning.
    Probe,
    /// The independent uniform test stream of (object, action) cases.
    IndependentTest,
    /// Noise inside an oracle (none for the kinematic oracle; the physics oracle's
    /// re-placements and scans).
    Oracle,
    /// Actions drawn by a study rather than a learner (the cross-check's random approaches).
    Actions,
    /// Resampling for bootstrap intervals of statistics (the job is the statistic's name,
    /// hashed: `stats::stream_for`).
    Bootstrap,
    /// A target policy's draws when it is evaluated off-policy on a log (`graspbench ope`).
    OffPolicy,
    /// The shape parameters of generated objects (`objects procedural`: one stream per object).
    Shapes,
    /// The assignment of an object suite's objects to splits.
    Splits,
}

impl Purpose {
    /// A fixed code per purpose; never renumber, or old seeds give new results.
    fn code(self) -> u64 {
        match self {
            Purpose::Objects => 1,
            Purpose::Learner => 2,
            Purpose::Probe => 3,
            Purpose::IndependentTest => 4,
            Purpose::Oracle => 5,
            Purpose::Actions => 6,
            Purpose::Bootstrap => 7,
            Purpose::OffPolicy => 8,
            Purpose::Shapes => 9,
            Purpose::Splits => 10,
        }
    }
}

/// Derives independent, reproducible generators from one master seed.
///
/// ```
/// use graspbench::seed::{Purpose, SeedStream};
/// use rand::Rng;
/// let seeds = SeedStream::new(7);
/// let a: u64 = seeds.stream(3, Purpose::Learner).random();
/// let b: u64 = seeds.stream(3, Purpose::Learner).random();
/// let c: u64 = seeds.stream(3, Purpose::Objects).random();
/// assert_eq!(a, b);
/// assert_ne!(a, c);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeedStream {
    master: u64,
}

impl SeedStream {
    /// A stream family for one run.
    pub fn new(master: u64) -> Self {
        SeedStream { master }
    }

    /// The master seed this family was built from.
    pub fn master(&self) -> u64 {
        self.master
    }

    /// The generator for `purpose` in epoch `epoch` (a trial index for single trials).
    pub fn stream(&self, epoch: u64, purpose: Purpose) -> ExpRng {
        // 32 seed bytes from four SplitMix64 outputs over (master, epoch, purpose): distinct
        // triples give unrelated ChaCha keys.
        let mut state = self.master ^ epoch.wrapping_mul(0xA076_1D64_78BD_642F) ^ purpose.code().wrapping_mul(0xE703_7ED1_A0B4_28DB);
        let mut seed = [0u8; 32];
        for chunk in seed.chunks_exact_mut(8) {
            chunk.copy_from_slice(&splitmix64(&mut state).to_le_bytes());
        }
        ExpRng::from_seed(seed)
    }
}

/// One step of SplitMix64 (Steele, Lea and Flood 2014), a well-mixed 64-bit hash chain.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_by_epoch_purpose_and_seed() {
        let s = SeedStream::new(1);
        let draw = |s: &SeedStream, e, p| -> u64 { s.stream(e, p).random() };
        let base = draw(&s, 0, Purpose::Objects);
        assert_ne!(base, draw(&s, 1, Purpose::Objects));
        assert_ne!(base, draw(&s, 0, Purpose::Learner));
        assert_ne!(base, draw(&SeedStream::new(2), 0, Purpose::Objects));
        assert_eq!(base, draw(&s, 0, Purpose::Objects));
    }
}
