//! The object stream of one epoch and its retirement rule, written once: an object is
//! presented until it has been tried for `max_attempts` interactions or the counted attempts
//! succeeded `successes_to_retire` times in a row; then the next one is drawn. The protocol
//! loop ([`run_epoch_with`](super::run_epoch_with)) and the one-grasp-per-episode sessions
//! ([`GraspSession`](super::GraspSession), the Python package's environment) both use it.

use crate::objects::{ObjectSource, TableObject};
use crate::seed::ExpRng;

/// When an object is replaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Retirement {
    /// An object is replaced after this many interactions...
    pub max_attempts: usize,
    /// ...or after this many consecutive successes of the counted attempts.
    pub successes_to_retire: usize,
}

/// The objects presented in one epoch, drawn from their own random stream.
pub struct ObjectStream {
    rng: ExpRng,
    rule: Retirement,
    index: u32,
    object: TableObject,
    attempts: usize,
    run: usize,
}

impl ObjectStream {
    /// The stream of `objects` drawn from `rng` (the epoch's objects stream), its first
    /// object presented.
    pub fn new(objects: &dyn ObjectSource, mut rng: ExpRng, rule: Retirement) -> Self {
        let object = objects.object_at(0, &mut rng);
        ObjectStream { rng, rule, index: 0, object, attempts: 0, run: 0 }
    }

    /// The object on the table.
    pub fn object(&self) -> &TableObject {
        &self.object
    }

    /// The index of the object on the table within the epoch's stream (0-based).
    pub fn index(&self) -> u32 {
        self.index
    }

    /// Records the outcome of an attempt that counts toward the run of successes (a learn or
    /// a test attempt; an attempt whose object was not perceived counts as a failure).
    pub fn counted(&mut self, success: bool) {
        self.run = if success { self.run + 1 } else { 0 };
    }

    /// Ends an interaction with the object on the table; retires it and draws the next one
    /// from `objects` when the rule says so. Returns whether it was retired.
    pub fn end_interaction(&mut self, objects: &dyn ObjectSource) -> bool {
        self.attempts += 1;
        let retire = self.attempts >= self.rule.max_attempts || self.run >= self.rule.successes_to_retire;
        if retire {
            self.index += 1;
            self.object = objects.object_at(self.index, &mut self.rng);
            self.attempts = 0;
            self.run = 0;
        }
        retire
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objects::RandomBoxes;
    use crate::seed::{Purpose, SeedStream};

    fn stream() -> ObjectStream {
        let rng = SeedStream::new(1).stream(0, Purpose::Objects);
        ObjectStream::new(&RandomBoxes::default(), rng, Retirement { max_attempts: 3, successes_to_retire: 2 })
    }

    #[test]
    fn an_object_retires_after_max_attempts() {
        let mut s = stream();
        let first = s.object().dims;
        s.counted(false);
        assert!(!s.end_interaction(&RandomBoxes::default()));
        s.counted(true);
        assert!(!s.end_interaction(&RandomBoxes::default()));
        assert_eq!((s.index(), s.object().dims), (0, first));
        s.counted(false);
        assert!(s.end_interaction(&RandomBoxes::default()));
        assert_eq!(s.index(), 1);
        assert_ne!(s.object().dims, first);
    }

    #[test]
    fn an_object_retires_after_k_successes_in_a_row_only() {
        let mut s = stream();
        s.counted(true);
        assert!(!s.end_interaction(&RandomBoxes::default()));
        s.counted(true);
        assert!(s.end_interaction(&RandomBoxes::default()), "two successes in a row retire it");
        // A failure between successes breaks the run.
        s.counted(true);
        s.counted(false);
        assert!(!s.end_interaction(&RandomBoxes::default()));
        assert_eq!(s.index(), 1);
    }

    #[test]
    fn the_stream_is_deterministic_in_its_rng() {
        let (mut a, mut b) = (stream(), stream());
        for _ in 0..6 {
            a.end_interaction(&RandomBoxes::default());
            b.end_interaction(&RandomBoxes::default());
            assert_eq!((a.index(), a.object().dims), (b.index(), b.object().dims));
        }
    }
}
