//! Contact forces read from rapier's solved contacts. rapier writes a step's impulses only to
//! the manifold points it solved (each solver contact names its point); a point it did not
//! solve keeps the impulse of the last step it was solved in, so a sum over every point
//! (`ContactPair::total_impulse_magnitude`) can count a force that no longer acts.

use super::spec::ForceReadout;
use rapier3d::geometry::{ContactData, ContactManifold, ContactPair, TrackedContact};

/// The points of `manifold` the solver solved in the last step (one per solver contact).
pub fn solved_points(manifold: &ContactManifold) -> impl Iterator<Item = &TrackedContact<ContactData>> {
    manifold.data.solver_contacts.iter().filter_map(|c| manifold.points.get(c.contact_indices()[0] as usize))
}

/// The sum of the normal impulses `pair`'s contacts applied over the last step, N·s, the
/// points chosen by `readout`.
pub fn pair_normal_impulse(pair: &ContactPair, readout: ForceReadout) -> f64 {
    match readout {
        ForceReadout::AllPoints => f64::from(pair.total_impulse_magnitude()),
        ForceReadout::SolvedContacts => pair.solver_manifolds().iter().flat_map(solved_points).map(|p| f64::from(p.data.impulse)).sum(),
    }
}
