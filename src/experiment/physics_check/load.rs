//! The load test: boxes of increasing mass lifted with the scene's grip, the drop threshold
//! against Coulomb's limit, and the slip at fractions of it.

use super::{bisect, box_trial, held, lift_accel, pad_mu, PhysicsCheckConfig, G};
use crate::scene::spec::SceneSpec;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One slip measurement of the load test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlipRow {
    /// Fraction of the Coulomb limit.
    pub fraction: f64,
    /// Mass of the box, kg.
    pub mass_kg: f64,
    /// The trial's outcome.
    pub outcome: String,
    /// Slip relative to the fingers from the end of the close to the end of the lift, mm.
    pub lift_slip_mm: f64,
    /// ... to the end of the hold (the check), mm.
    pub total_slip_mm: f64,
}

/// The load test's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadTest {
    /// The combined friction coefficient of pad and box (rapier's Max rule).
    pub mu: f64,
    /// Commanded force of each finger, N.
    pub grip_n: f64,
    /// The lift's peak acceleration, m/s².
    pub lift_accel_m_s2: f64,
    /// Coulomb's limit with the lift's acceleration: μ·(F₁ + F₂)/(g + a), kg.
    pub coulomb_kg: f64,
    /// Coulomb's limit at rest, μ·(F₁ + F₂)/g, kg.
    pub coulomb_rest_kg: f64,
    /// The heaviest box held (bisection's lower end), kg.
    pub threshold_kg: f64,
    /// The bisection's bracket [held, not held], kg.
    pub bracket_kg: [f64; 2],
    /// Slip at fractions of the limit.
    pub slips: Vec<SlipRow>,
    /// The same with the lift's velocity as a step ([`STEP_ACCEL_M_S2`]: the lift before the
    /// trapezoidal profile), at the same masses: where the creep came from.
    #[serde(default)]
    pub step_slips: Vec<SlipRow>,
}

/// A lift acceleration that reaches any lift speed within one physics step: the velocity
/// step of the straight-line lift the trial had before its trapezoidal profile, m/s².
pub const STEP_ACCEL_M_S2: f64 = 1e5;

impl LoadTest {
    /// The threshold's error relative to Coulomb, a fraction (negative: drops early).
    pub fn threshold_error(&self) -> f64 {
        self.threshold_kg / self.coulomb_kg - 1.0
    }
}

/// Coulomb's limit of the test box in `spec` (the pads' combined μ, the lift's acceleration),
/// kg, and the bisection's bracket [held, not held] of the heaviest box held, kg.
pub(super) fn drop_threshold(spec: &SceneSpec, steps: usize) -> (f64, [f64; 2]) {
    let coulomb = pad_mu(spec) * 2.0 * spec.gripper.grip_force_n / (G + lift_accel(spec));
    (coulomb, bisect(0.5 * coulomb, 2.0 * coulomb, steps, &|m| held(&box_trial(spec, m, 0.0), spec)))
}

pub(super) fn load_test(spec: &SceneSpec, config: &PhysicsCheckConfig) -> LoadTest {
    let mu = pad_mu(spec);
    let grip = spec.gripper.grip_force_n;
    let a = lift_accel(spec);
    let (coulomb, bracket) = drop_threshold(spec, config.bisect_steps);
    let slip_rows = |spec: &SceneSpec| -> Vec<SlipRow> {
        config
            .load_fractions
            .par_iter()
            .map(|&fraction| {
                let r = box_trial(spec, fraction * coulomb, 0.0);
                SlipRow {
                    fraction,
                    mass_kg: fraction * coulomb,
                    outcome: r.outcome.name().into(),
                    lift_slip_mm: r.lift_slip_m * 1e3,
                    total_slip_mm: r.slip_m * 1e3,
                }
            })
            .collect()
    };
    let slips = slip_rows(spec);
    let mut stepped = spec.clone();
    stepped.trial.lift_accel_m_s2 = Some(STEP_ACCEL_M_S2);
    let step_slips = slip_rows(&stepped);
    LoadTest {
        mu,
        grip_n: grip,
        lift_accel_m_s2: a,
        coulomb_kg: coulomb,
        coulomb_rest_kg: mu * 2.0 * grip / G,
        threshold_kg: bracket[0],
        bracket_kg: bracket,
        slips,
        step_slips,
    }
}
