//! Worked examples and seeded round trips for the PUMA 560 kinematics.

use super::*;
use crate::seed::{Purpose, SeedStream};
use nalgebra::{Point3, Vector3};
use rand::Rng;
use std::f64::consts::FRAC_PI_4;

/// `a − b` wrapped into (−π, π].
fn angle_diff(a: f64, b: f64) -> f64 {
    PI - (PI - (a - b)).rem_euclid(TAU)
}

fn same_angles(a: &[f64; 6], b: &[f64; 6], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| angle_diff(*x, *y).abs() < tol)
}

fn assert_pose_eq(got: &Isometry3<f64>, want: &Isometry3<f64>, tol: f64, what: &str) {
    let dp = (got.translation.vector - want.translation.vector).norm();
    let dr = got.rotation.angle_to(&want.rotation);
    assert!(dp < tol && dr < tol, "{what}: position off by {dp} m, rotation by {dr} rad");
}

/// Joint vectors drawn uniformly within Corke's limits from a seeded stream.
fn random_configurations(n: usize, seed: u64) -> Vec<[f64; 6]> {
    let arm = Puma560::new();
    let mut rng = SeedStream::new(seed).stream(0, Purpose::IndependentTest);
    (0..n).map(|_| std::array::from_fn(|i| rng.random_range(arm.joint_limits[i].min..arm.joint_limits[i].max))).collect()
}

#[test]
fn dh_table_and_limits_are_corkes_mdl_puma560() {
    let a: Vec<f64> = PUMA560_DH.iter().map(|r| r.a).collect();
    let d: Vec<f64> = PUMA560_DH.iter().map(|r| r.d).collect();
    let alpha: Vec<f64> = PUMA560_DH.iter().map(|r| r.alpha).collect();
    assert_eq!(a, [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0]);
    assert_eq!(d, [0.0, 0.0, 0.15005, 0.4318, 0.0, 0.0]);
    assert_eq!(alpha, [FRAC_PI_2, 0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, 0.0]);
    let arm = Puma560::new();
    assert_eq!(arm.dof(), 6);
    assert!((arm.joint_limits[1].max - 225f64.to_radians()).abs() < 1e-15);
    assert!((arm.joint_limits[5].min + 266f64.to_radians()).abs() < 1e-15);
    // The closed form needs a spherical wrist: a4 = a5 = a6 = 0 and d5 = d6 = 0.
    assert!(PUMA560_DH[3..].iter().all(|r| r.a == 0.0) && PUMA560_DH[4..].iter().all(|r| r.d == 0.0));
}

#[test]
fn forward_at_qz_and_qr_matches_corke() {
    let arm = Puma560::new();
    // qz = 0: A1 = Rx(π/2) turns y1 up and z1 to −y0; A2 moves a2 = 0.4318 along x; A3 moves
    // d3 = 0.15005 along z2 = −y0 and a3 = 0.0203 along x, and its Rx(−π/2) undoes A1's twist;
    // A4 moves d4 = 0.4318 up. Position (0.4318 + 0.0203, −0.15005, 0.4318), rotation identity
    // (Corke: fkine(qz) = [1 0 0 0.4521; 0 1 0 −0.1500; 0 0 1 0.4318]).
    let qz = arm.forward(&[0.0; 6]);
    let want = Isometry3::from_parts(Translation3::new(0.4521, -0.15005, 0.4318), UnitQuaternion::identity());
    assert_pose_eq(&qz, &want, 1e-12, "qz");
    // qr = [0, π/2, −π/2, 0, 0, 0], the arm straight up: the upper arm lifts a2 to z, a3 stays
    // along x, d4 stacks on top: (0.0203, −0.15005, 0.4318 + 0.4318) (Corke: 0.0203 −0.1500 0.8636).
    let qr = arm.forward(&[0.0, FRAC_PI_2, -FRAC_PI_2, 0.0, 0.0, 0.0]);
    assert!((qr.translation.vector - Vector3::new(0.0203, -0.15005, 0.8636)).norm() < 1e-12, "{qr}");
}

#[test]
fn link_frames_and_world_pose_apply_base_and_tool() {
    let base = Isometry3::from_parts(Translation3::new(0.3, -0.2, 0.67), UnitQuaternion::from_euler_angles(0.0, 0.0, 0.4));
    let tool = Isometry3::translation(0.0, 0.0, 0.12);
    let arm = Puma560::new().base(base).tool(tool);
    let q = [0.3, 0.4, -2.0, 0.5, 0.6, 0.7];
    let frames = arm.link_frames(&q);
    assert_eq!(frames[0], base);
    assert_pose_eq(&frames[6], &(base * arm.flange_pose(&q)), 1e-14, "frame 6 is the flange");
    assert_pose_eq(&(frames[6] * tool), &arm.world_pose(&q), 1e-14, "tool");
    assert_pose_eq(&arm.world_pose(&q), &(base * arm.forward(&q)), 1e-14, "world = base · forward");
    // Frame 2's origin is the elbow: a2 from the shoulder, frame 0's origin.
    assert!(((frames[2].translation.vector - frames[0].translation.vector).norm() - 0.4318).abs() < 1e-12);
    // With a tool, inverse works on tool poses and recovers q.
    let target = arm.to_base(&arm.world_pose(&q));
    assert!(arm.inverse(&target).unwrap().iter().any(|b| same_angles(&b.joint_positions, &q, 1e-9)));
}

#[test]
fn every_branch_round_trips_on_random_reachable_poses() {
    let arm = Puma560::new();
    for (k, q) in random_configurations(2000, 11).iter().enumerate() {
        let target = arm.forward(q);
        let branches = arm.inverse(&target).unwrap();
        assert_eq!(branches.len(), 8, "pose {k}");
        for (b, config) in branches.iter().zip(ArmConfig::ALL) {
            assert_eq!(b.config, config);
            assert!(b.joint_positions.iter().all(|v| v.is_finite()));
            assert_pose_eq(&arm.forward(&b.joint_positions), &target, 1e-9, &format!("pose {k}, {}", b.name()));
            assert_eq!(b.within_limits, arm.within_limits(&b.joint_positions));
        }
        assert!(branches.iter().any(|b| same_angles(&b.joint_positions, q, 1e-7) && b.within_limits), "pose {k}: q = {q:?} not recovered");
        let near = arm.nearest_solution(&target, q).unwrap();
        assert!(same_angles(&near, q, 1e-7), "pose {k}");
    }
}

#[test]
fn branch_names_describe_the_geometry() {
    let arm = Puma560::new();
    for q in random_configurations(300, 12) {
        for b in arm.inverse(&arm.forward(&q)).unwrap() {
            let f = arm.link_frames(&b.joint_positions);
            let shoulder = Point3::from(f[1].translation.vector);
            let (elbow, wrist) = (Point3::from(f[2].translation.vector) - shoulder, Point3::from(f[6].translation.vector) - shoulder);
            // In the arm's vertical plane, h is the horizontal axis pointing at the wrist centre.
            let x1 = f[1].rotation * Vector3::x();
            let u = x1.dot(&wrist);
            assert_eq!(u > 0.0, b.config.shoulder == Shoulder::Left, "{}: reach along x1 {u}", b.name());
            let h = x1 * u.signum();
            let (w, e) = ((h.dot(&wrist), wrist.z), (h.dot(&elbow), elbow.z));
            let above = w.0 * e.1 - w.1 * e.0;
            assert_eq!(above > 0.0, b.config.elbow == Elbow::Up, "{}: elbow side {above}", b.name());
            assert_eq!(b.joint_positions[4] >= 0.0, b.config.wrist == Wrist::NoFlip, "{}", b.name());
        }
    }
}

#[test]
fn the_eight_branches_of_a_generic_pose_are_distinct_and_normalised() {
    let arm = Puma560::new();
    // Corke's nominal pose qn = [0, π/4, π, 0, π/4, 0], with joint 1 and 4 moved off zero.
    let q = [0.3, FRAC_PI_4, PI, 0.4, FRAC_PI_4, 0.2];
    let branches = arm.inverse(&arm.forward(&q)).unwrap();
    let names: Vec<String> = branches.iter().map(IkBranch::name).collect();
    assert_eq!(names[0], "left-up-noflip");
    assert_eq!(names[7], "right-down-flip");
    for (i, a) in branches.iter().enumerate() {
        for b in &branches[i + 1..] {
            assert!(!same_angles(&a.joint_positions, &b.joint_positions, 1e-3), "{} and {} coincide", a.name(), b.name());
        }
        for (j, v) in a.joint_positions.iter().enumerate() {
            // Normalised: in (−π, π], or shifted by 2π into the limits.
            assert!((-PI..=PI).contains(v) || arm.joint_limits[j].contains(*v), "{} joint {j} = {v}", a.name());
        }
    }
    // q3 = π is outside [−225°, 45°]; its normalised form −π is inside.
    let mine = branches.iter().find(|b| same_angles(&b.joint_positions, &q, 1e-9)).unwrap();
    assert_eq!(mine.name(), "left-up-noflip");
    assert!(mine.within_limits && (mine.joint_positions[2] + PI).abs() < 1e-9);
}

#[test]
fn joint_limits_are_respected() {
    let arm = Puma560::new();
    let mut some_outside = 0;
    for q in random_configurations(300, 13) {
        let target = arm.forward(&q);
        let branches = arm.inverse(&target).unwrap();
        for b in &branches {
            let inside = b.joint_positions.iter().zip(&arm.joint_limits).all(|(v, r)| *v >= r.min - 1e-9 && *v <= r.max + 1e-9);
            assert_eq!(b.within_limits, inside);
            some_outside += usize::from(!inside);
        }
        // The nearest solution from a far-off configuration is still within the limits.
        let near = arm.nearest_solution(&target, &[2.5, -0.7, 0.7, -1.8, 1.7, 4.6]).unwrap();
        assert!(arm.within_limits(&near));
        assert_pose_eq(&arm.forward(&near), &target, 1e-9, "nearest");
    }
    assert!(some_outside > 0, "the limits cut some branches");
    // A ±2π shift towards the current configuration is used where joint 6's range allows it.
    let q = [0.0, 0.5, -2.6, 0.3, 0.6, 4.0];
    let near = arm.nearest_solution(&arm.forward(&q), &q).unwrap();
    assert!((near[5] - 4.0).abs() < 1e-9, "{near:?}");
}

#[test]
fn wrist_singularity_keeps_the_current_theta4() {
    let arm = Puma560::new();
    // At qz θ5 = 0: only θ4 + θ6 matters. From θ4 = 0.7 the nearest solution keeps 0.7 and
    // sets θ6 = −0.7, the same rotation.
    let near = arm.nearest_solution(&arm.forward(&[0.0; 6]), &[0.0, 0.0, 0.0, 0.7, 0.0, 0.0]).unwrap();
    assert!(same_angles(&near, &[0.0, 0.0, 0.0, 0.7, 0.0, -0.7], 1e-9), "{near:?}");
    let branches = arm.inverse(&arm.forward(&[0.0; 6])).unwrap();
    assert!(branches.iter().any(|b| b.name() == "left-down-noflip" && same_angles(&b.joint_positions, &[0.0; 6], 1e-9)));
}

#[test]
fn unreachable_targets_give_no_branch() {
    let arm = Puma560::new();
    // The stretched arm reaches at most √(d3² + (a2 + √(a3² + d4²))²) ≈ 0.88 m from the shoulder.
    let cases = [
        Translation3::new(5.0, 0.0, 0.0),
        Translation3::new(0.0, 0.9, 0.0),
        Translation3::new(0.0, 0.0, 0.5), // on the joint-1 axis: nearer than d3
        // 0.2 mm from the shoulder in the arm plane: inside the elbow's dead zone of radius
        // √(a3² + d4²) − a2 = 0.432277 − 0.4318 = 0.48 mm.
        Translation3::new((0.15005f64.powi(2) + 0.0002f64.powi(2)).sqrt(), 0.0, 0.0),
    ];
    for t in cases {
        let target = Isometry3::from_parts(t, UnitQuaternion::identity());
        assert!(arm.inverse(&target).unwrap().is_empty(), "{t}");
        assert_eq!(arm.nearest_solution(&target, &[0.0; 6]), None);
    }
}

#[test]
fn non_finite_input_is_an_error_not_a_panic() {
    let arm = Puma560::new();
    for bad in [Translation3::new(f64::NAN, 0.1, 0.2), Translation3::new(0.3, f64::INFINITY, 0.0)] {
        let e = arm.inverse(&Isometry3::from_parts(bad, UnitQuaternion::identity())).unwrap_err().to_string();
        assert!(e.contains("IK target pose") && e.contains("finite"), "{e}");
    }
    let pose = arm.forward(&[0.1; 6]);
    assert_eq!(arm.nearest_solution(&pose, &[f64::NAN; 6]), None);
}

/// The search [`Puma560::nearest_solution`] stands for: every branch of
/// [`Puma560::inverse_with_hint`] within the limits, each joint moved to its equivalent
/// nearest `current`, the smallest distance winning (the first on a tie).
fn nearest_of_all_branches(arm: &Puma560, target: &Isometry3<f64>, current: &[f64; 6]) -> Option<[f64; 6]> {
    let distance = |q: &[f64; 6]| q.iter().zip(current).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
    arm.inverse_with_hint(target, current[3])
        .ok()?
        .iter()
        .filter(|b| b.within_limits)
        .map(|b| std::array::from_fn(|i| arm.nearest_equivalent(i, b.joint_positions[i], current[i])))
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
}

mod pruned_search {
    use super::*;
    use proptest::prelude::*;

    /// A joint vector anywhere within Corke's limits (and a little past them, where branches
    /// drop out).
    fn joints() -> impl Strategy<Value = [f64; 6]> {
        let arm = Puma560::new();
        let ranges: Vec<_> = arm.joint_limits.iter().map(|r| (r.min - 0.2)..(r.max + 0.2)).collect();
        ranges.prop_map(|v| <[f64; 6]>::try_from(v).unwrap())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// The pruned search gives the full search's answer to the bit: from near the target
        /// (a step along a path), from anywhere, and at configurations where branches meet
        /// (θ5 = 0, the stretched elbow, the upright arm).
        #[test]
        fn nearest_solution_equals_the_search_over_all_branches(
            q in joints(),
            from in joints(),
            nudge in prop::array::uniform6(-0.05f64..0.05),
            singular in 0usize..4,
        ) {
            let arm = Puma560::new().tool(Isometry3::translation(0.0, 0.0, 0.2));
            let mut q = q;
            match singular {
                1 => q[4] = 0.0,
                2 => q[2] = -(0.4318f64).atan2(0.0203),
                3 => { q[1] = FRAC_PI_2; q[2] = -FRAC_PI_2; }
                _ => {}
            }
            let target = arm.forward(&q);
            let near: [f64; 6] = std::array::from_fn(|i| q[i] + nudge[i]);
            for current in [near, from, q] {
                let pruned = arm.nearest_solution(&target, &current).map(|s| s.map(f64::to_bits));
                let full = nearest_of_all_branches(&arm, &target, &current).map(|s| s.map(f64::to_bits));
                prop_assert_eq!(pruned, full, "target from q = {:?}, current = {:?}", q, current);
            }
        }
    }
}

#[test]
fn world_pose_and_link_frames_together_equal_each_alone_to_the_bit() {
    let arm = Puma560::new()
        .base(Isometry3::new(Vector3::new(0.0, -0.62, 0.42), Vector3::new(0.0, 0.0, FRAC_PI_2)))
        .tool(Isometry3::translation(0.0, 0.0, 0.125));
    let bits = |p: &Isometry3<f64>| {
        let (t, r) = (p.translation.vector, p.rotation.coords);
        [t.x, t.y, t.z, r.x, r.y, r.z, r.w].map(f64::to_bits)
    };
    for q in random_configurations(50, 11) {
        let (pose, frames) = arm.world_pose_and_link_frames(&q);
        assert_eq!(bits(&pose), bits(&arm.world_pose(&q)));
        for (a, b) in frames.iter().zip(arm.link_frames(&q)) {
            assert_eq!(bits(a), bits(&b));
        }
    }
}
