//! The scenes the shipped tasks embed: the v1 scene as the v1 tasks were defined, the
//! truth-perception scenes of v1 and v2 (their scanner frozen, since they never scan), and
//! `scenes/lab-v2.toml`, the validated physics of the v2 family.

use crate::scene::spec::ScannerSpec;
use crate::scene::SceneSpec;

/// The scene of a truth-perception task: the embedded scene with the scanner the v1 tasks
/// were defined with. Such a task never scans, so a change of the default scanner (a wider
/// window, new percept attributes) changes nothing it measures and must not make it a new
/// version: its `[scanner]` table stays what it was.
pub(super) fn truth_scene() -> SceneSpec {
    SceneSpec { scanner: ScannerSpec::v1(), ..v1_scene() }
}

/// The embedded scene as the v1 tasks were defined: the lift a velocity step (no
/// `trial.lift_accel_m_s2`), a physics step every tick (no glide through free space,
/// `integration.glide_clearance_m` = 0) and one time step throughout (no
/// `integration.held_dt_s`). The trapezoidal lift, the glide and the held phases' longer step
/// change what a physics trial measures, so they need new task versions; the v1 tasks keep
/// measuring (and hashing) what they did.
pub(super) fn v1_scene() -> SceneSpec {
    let mut scene = SceneSpec::embedded();
    scene.trial.lift_accel_m_s2 = None;
    scene.integration.glide_clearance_m = 0.0;
    scene.integration.held_dt_s = None;
    scene
}

/// `scenes/lab-v2.toml`, the validated physics of issue 31 (the profiled lift, the held step,
/// per-pair friction, the static-friction grip anchor, rolling resistance), embedded so that a
/// v2 task is defined wherever the binary runs. Editing that file changes the v2 tasks' hashes:
/// a new physics is a new task version.
const LAB_V2_SCENE: &str = include_str!("../../scenes/lab-v2.toml");

/// The scene of a truth-perception v2 physics task: lab-v2 with the v1 scanner (never used:
/// such a task does not scan), as [`truth_scene`] is for v1.
pub(super) fn truth_scene_v2() -> SceneSpec {
    SceneSpec { scanner: ScannerSpec::v1(), ..lab_v2_scene() }
}

/// `scenes/lab-v2.toml` as it is, its own scanner included: the scene of a v2 task that scans.
pub(super) fn lab_v2_scene() -> SceneSpec {
    SceneSpec::parse(LAB_V2_SCENE, std::path::Path::new("scenes/lab-v2.toml"))
        .expect("invariant: the embedded scenes/lab-v2.toml parses (the task tests load it)")
}
