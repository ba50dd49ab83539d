//! The check at the end of a trial: its outcome from what it measured and where the object is.

use super::outcome::Judged;
use super::phases::Run;
use super::TrialOutcome;
use crate::scene::pair_normal_impulse;

/// An object back on the pad or the table whose centre rests this much higher or lower above
/// that support than it rested above the pad when it settled lies on another face, m (a
/// cylinder that rolled keeps its height; an object that fell off the pad onto the table keeps
/// its height above the table).
const TOPPLED_M: f64 = 0.003;

impl Run<'_> {
    /// The outcome of a trial that reached its check, from what it measured and where the object
    /// is. With the scene's `physics.outcome_by_support`,
    /// a failed grasp whose fingers both touched the object is named by where the object is:
    /// on the pad or the table `Dropped` (or `Toppled`, on another face), elsewhere (still in
    /// the fingers, lifted less than asked, slipped or turned) `Slipped`.
    pub(super) fn judge(&self, j: Judged) -> TrialOutcome {
        let p = &self.spec.physics;
        let held = j.forces.iter().all(|&f| f > self.spec.guards.check_n)
            && (p.held_min_lift_fraction <= 0.0 || j.lift_m >= p.held_min_lift_fraction * self.spec.trial.lift_height_m)
            && (p.held_max_slip_m <= 0.0 || j.slips.total_m < p.held_max_slip_m)
            && (p.held_max_turn_deg <= 0.0 || j.slips.turned_deg < p.held_max_turn_deg);
        if held {
            return TrialOutcome::Success;
        }
        if p.outcome_by_support && j.touched.iter().all(|&t| t) {
            return match self.support_top_z() {
                Some(top) => {
                    let risen = self.scene.object_pose().translation.z - top - j.settled_height_m;
                    if risen.abs() > TOPPLED_M {
                        TrialOutcome::Toppled
                    } else {
                        TrialOutcome::Dropped
                    }
                }
                None => TrialOutcome::Slipped,
            };
        }
        if j.stopped {
            TrialOutcome::ApproachCollision
        } else if !j.touched.iter().any(|&x| x) {
            TrialOutcome::EmptyClose
        } else if j.lift_m < 0.01 {
            TrialOutcome::Dropped
        } else {
            TrialOutcome::Slipped
        }
    }

    /// The height of the top of the support the object presses on (a solved contact with a
    /// force), m: the pad's (where it is now), else the table's; `None` if it presses on neither.
    fn support_top_z(&self) -> Option<f64> {
        let w = &self.scene.world;
        let readout = self.gripper.readout();
        let presses = |c| w.narrow_phase.contact_pair(self.scene.object.1, c).is_some_and(|pair| pair_normal_impulse(pair, readout) > 0.0);
        if presses(self.scene.foam.1) {
            Some(self.pad_top_z())
        } else if presses(self.scene.table) {
            Some(0.0)
        } else {
            None
        }
    }

    /// The height of the pad's top face where the pad is now, m.
    pub(super) fn pad_top_z(&self) -> f64 {
        f64::from(self.scene.world.bodies[self.scene.foam.0].translation().z) + 0.5 * self.spec.foam.size_m[2]
    }
}
