//! The physics check's criteria (issue 18's must-show) on the study's reduced size: the drop
//! threshold within 10% of Coulomb's limit with the lift's acceleration, the slip at half
//! the limit at most about 1.2 mm (MuJoCo's at the same fraction), the incline's sliding angle
//! within 2° of atan μ for μ in {0.3, 0.6, 0.9}, the force readouts, the torsional limit.

use graspbench::experiment::physics_check::{incline_creep, LiftProfile, HALF_LIMIT_SLIP_MM};
use graspbench::experiment::{PhysicsCheck, PhysicsCheckConfig};
use graspbench::scene::SceneSpec;

fn lab() -> SceneSpec {
    SceneSpec::embedded()
}

#[test]
fn the_reduced_physics_check_meets_every_criterion() {
    let check = PhysicsCheck::run(&lab(), &PhysicsCheckConfig::reduced());
    let criteria = check.check();
    let failed: Vec<_> = criteria.iter().filter(|c| !c.pass).collect();
    assert!(failed.is_empty(), "{failed:#?}");
    // The criteria the issue names are among them, with their numbers.
    let l = &check.load;
    // 2 × 0.9 × 10 N over g + a, a the lift profile's peak acceleration.
    let a = LiftProfile::of(&lab().trial).expect("the lab scene's lift profile").peak_accel_m_s2();
    assert_eq!(Some(a), lab().trial.lift_accel_m_s2);
    assert!((l.coulomb_kg - 18.0 / (9.81 + a)).abs() < 1e-9, "{l:?}");
    assert!((l.threshold_kg / l.coulomb_kg - 1.0).abs() <= 0.10, "{l:?}");
    let half = l.slips.iter().find(|s| s.fraction == 0.5).expect("the slip at half the limit");
    assert!(half.total_slip_mm <= HALF_LIMIT_SLIP_MM, "{half:?}");
    // The creep's source: the same box lifted with a velocity step slips millimetres.
    let step = l.step_slips.iter().find(|s| s.fraction == 0.5).expect("the velocity step's slip");
    assert!(step.lift_slip_mm > 1.0 && step.lift_slip_mm > 10.0 * half.lift_slip_mm, "{step:?} against {half:?}");
    assert_eq!(check.incline.iter().map(|r| r.mu).collect::<Vec<_>>(), vec![0.3, 0.6, 0.9]);
    for r in &check.incline {
        assert!((r.slide_deg - r.mu.atan().to_degrees()).abs() <= 2.0, "{r:?}");
    }
}

#[test]
fn a_box_well_below_the_incline_limit_does_not_creep_and_one_above_slides() {
    let spec = lab();
    assert!(incline_creep(&spec, 0.6, 20.0) < 1e-4, "creep below the limit");
    assert!(incline_creep(&spec, 0.6, 36.0) > 0.01, "slides above it");
}
