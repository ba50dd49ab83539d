//! The finger pads' contact modification hook: the uniformly pressed patch's torsion
//! ([`PatchTwist`]) and, while a static-friction anchor holds the object in the grasp, no
//! friction at the pads (the anchor's joint carries what static friction carries:
//! `trial/anchor.rs`).

use super::patch_twist::PatchTwist;
use rapier3d::prelude::*;

/// The pads' hook for one step.
#[derive(Debug, Clone, Copy, Default)]
pub struct PadHooks {
    /// Pull the pads' solver contacts to the uniformly pressed patch (the scene's
    /// `physics.pad_twist_patch`).
    pub twist_patch: bool,
    /// The collider whose contacts with the pads have no friction in this step (the object,
    /// while the anchor holds it).
    pub frictionless_with: Option<ColliderHandle>,
}

impl PhysicsHooks for PadHooks {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        if self.twist_patch {
            PatchTwist.modify_solver_contacts(context);
        }
        let Some(object) = self.frictionless_with else { return };
        if context.collider1 != object && context.collider2 != object {
            return;
        }
        if let Some(m) = context.rigid_mut() {
            *m.friction = 0.0;
        }
    }
}
