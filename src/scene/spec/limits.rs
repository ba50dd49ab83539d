//! The work a scene sets, known before a trial starts: the physics steps of each phase (from
//! the durations, distances and speeds over the time steps), the solver substeps they cost
//! and the scanner's rays. [`SceneSpec::validate`](super::SceneSpec::validate) refuses a
//! scene above any cap here, naming the field that sets the most work, so no scene file can
//! make a trial run for hours (`integration.dt_s = 1e-12` is refused by its own bound, long
//! durations by the step cap).
//!
//! The counts are upper bounds of what the trial does: a guarded phase (the approach, the
//! close) may stop early, a glided tick costs less than a step, and the lift is counted at
//! `h/v + v/a`, which is its trapezoid's duration when it reaches its cruise speed and more
//! than its triangle's when it does not.

use super::SceneSpec;

/// Most physics steps in one trial (settle, transit, approach, close, grip, lift, hold).
/// The lab scene's trial is at most 776 (2.05 s); at the lab's durations this admits time
/// steps down to about 41 µs.
pub const MAX_TRIAL_STEPS: f64 = 50_000.0;
/// Most solver substeps in one trial: its steps times (`integration.substeps` +
/// `foam.extra_substeps`). The lab scene's trial is at most 3,104.
pub const MAX_TRIAL_SUBSTEPS: f64 = 400_000.0;
/// Most samples of one sweep (each casts up to two rays: the laser's and the camera's). The
/// lab scene's sweep has 214 × 214 = 45,796.
pub const MAX_SCAN_SAMPLES: f64 = 1_000_000.0;
/// The smallest time step, s: below it the lab's 1.4 s trial would be over 100,000 steps.
pub const MIN_DT_S: f64 = 1e-5;
/// The close's settling wait once both fingers hold, s (the trial's `wait(0.1)` after the close).
pub const GRIP_WAIT_S: f64 = 0.1;

/// One phase's share of a trial's work.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseWork {
    /// The phase (`settle`, `transit`, `approach`, `close`, `grip`, `lift`, `hold`).
    pub phase: &'static str,
    /// The scene field that sets its length, as the file spells it.
    pub field: &'static str,
    /// That field's value (in its own unit).
    pub value: f64,
    /// The speed field the distance is covered at, and its value, for a phase set by a
    /// distance (the approach, the lift).
    pub speed: Option<(&'static str, f64)>,
    /// The time step field of the phase (`integration.dt_s` or `integration.held_dt_s`).
    pub step_field: &'static str,
    /// Its value, s.
    pub step_s: f64,
    /// Its simulated duration (at most), s.
    pub seconds: f64,
    /// Its physics steps (at most).
    pub steps: f64,
}

/// The work of one trial and one scan, from the scene alone.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialWork {
    /// Each phase's steps, in the trial's order.
    pub phases: Vec<PhaseWork>,
    /// Solver substeps per step (`integration.substeps` + `foam.extra_substeps`).
    pub substeps_per_step: f64,
    /// Samples of one sweep of the scanner.
    pub scan_samples: f64,
}

impl TrialWork {
    /// The work `spec` sets (every field already finite and within its own bounds).
    pub fn of(spec: &SceneSpec) -> TrialWork {
        let (t, i) = (&spec.trial, &spec.integration);
        let (dt, held) = (i.dt_s, i.held_dt());
        let lift_s = match t.lift_accel_m_s2 {
            Some(a) => t.lift_height_m / t.lift_speed_m_s + t.lift_speed_m_s / a,
            None => t.lift_height_m / t.lift_speed_m_s,
        };
        let (fast, slow) = (("integration.dt_s", dt), ("integration.held_dt_s", held));
        let phase = |phase, (field, value), seconds: f64, speed, (step_field, step_s): (&'static str, f64)| PhaseWork {
            phase,
            field,
            value,
            speed,
            step_field,
            step_s,
            seconds,
            steps: steps_for(seconds, step_s),
        };
        let phases = vec![
            phase("settle", ("trial.settle_s", t.settle_s), t.settle_s, None, fast),
            phase("transit", ("trial.move_s", t.move_s), t.move_s, None, fast),
            phase(
                "approach",
                ("trial.standoff_m", t.standoff_m),
                t.standoff_m / t.approach_speed_m_s,
                Some(("trial.approach_speed_m_s", t.approach_speed_m_s)),
                fast,
            ),
            phase("close", ("trial.max_close_s", t.max_close_s), t.max_close_s, None, fast),
            phase("grip", slow, GRIP_WAIT_S, None, slow),
            phase("lift", ("trial.lift_height_m", t.lift_height_m), lift_s, Some(("trial.lift_speed_m_s", t.lift_speed_m_s)), slow),
            phase("hold", ("trial.hold_s", t.hold_s), t.hold_s, None, slow),
        ];
        let sc = &spec.scanner;
        let samples = |half: f64| (2.0 * half / sc.resolution_m).round() + 1.0;
        TrialWork {
            phases,
            substeps_per_step: (i.substeps + spec.foam.extra_substeps) as f64,
            scan_samples: samples(sc.half_window_m[0]) * samples(sc.half_window_m[1]),
        }
    }

    /// Physics steps of the whole trial (at most).
    pub fn steps(&self) -> f64 {
        self.phases.iter().map(|p| p.steps).sum()
    }

    /// Solver substeps of the whole trial (at most).
    pub fn substeps(&self) -> f64 {
        self.steps() * self.substeps_per_step
    }

    /// Simulated time of the whole trial (at most), s.
    pub fn seconds(&self) -> f64 {
        self.phases.iter().map(|p| p.seconds).sum()
    }

    /// `Err((field, why))` when the trial or the scan is over its cap: the field is the one
    /// of the phase with the most steps (or the scanner's resolution).
    pub fn check(&self) -> Result<(), (String, String)> {
        let (steps, substeps) = (self.steps(), self.substeps());
        if steps > MAX_TRIAL_STEPS || substeps > MAX_TRIAL_SUBSTEPS {
            let worst = self.phases.iter().max_by(|a, b| a.steps.total_cmp(&b.steps)).expect("invariant: a trial has phases");
            let cap = if steps > MAX_TRIAL_STEPS {
                format!("a trial may take at most {MAX_TRIAL_STEPS} physics steps")
            } else {
                format!(
                    "a trial may take at most {MAX_TRIAL_SUBSTEPS} solver substeps ({} per step: integration.substeps + foam.extra_substeps)",
                    self.substeps_per_step
                )
            };
            return Err((
                worst.field.to_string(),
                format!("{} and the trial {steps:.3e} steps: {cap}; {}", worst.describe(), self.breakdown()),
            ));
        }
        if self.scan_samples > MAX_SCAN_SAMPLES {
            return Err((
                "scanner.resolution_m".into(),
                format!(
                    "{:.3e} samples in the sweep of scanner.half_window_m: at most {MAX_SCAN_SAMPLES} (each casts up to two rays)",
                    self.scan_samples
                ),
            ));
        }
        Ok(())
    }

    /// `settle 50, transit 200, …` steps.
    fn breakdown(&self) -> String {
        let parts: Vec<String> = self.phases.iter().map(|p| format!("{} {:.3e}", p.phase, p.steps)).collect();
        format!("steps by phase: {}", parts.join(", "))
    }
}

impl PhaseWork {
    /// `0.06 (at trial.approach_speed_m_s = 0.3) makes the approach phase 1.000e2 steps of
    /// integration.dt_s = 0.002 s (0.2 s)`.
    fn describe(&self) -> String {
        let speed = self.speed.map_or(String::new(), |(f, v)| format!(" (at {f} = {v})"));
        format!(
            "{}{speed} makes the {} phase {:.3e} steps of {} = {} s ({:.4e} s)",
            self.value, self.phase, self.steps, self.step_field, self.step_s, self.seconds
        )
    }
}

/// The steps of `seconds` at `dt` s a step, as the trial counts them (at least one).
fn steps_for(seconds: f64, dt: f64) -> f64 {
    (seconds / dt).ceil().max(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::spec::EMBEDDED_SCENE;
    use std::path::Path;

    fn refusal(from: &str, to: &str) -> String {
        assert!(EMBEDDED_SCENE.contains(from), "{from}");
        SceneSpec::parse(&EMBEDDED_SCENE.replacen(from, to, 1), Path::new("scenes/big.toml")).unwrap_err().to_string()
    }

    #[test]
    fn the_lab_trial_is_at_most_776_steps_of_4_substeps_and_a_45_796_sample_sweep() {
        let w = TrialWork::of(&SceneSpec::embedded());
        let steps: Vec<f64> = w.phases.iter().map(|p| p.steps).collect();
        // settle 0.1 s, transit 0.4 s, approach 0.06 m at 0.3 m/s at 2 ms; close 0.6 s at 2 ms;
        // the grip's 0.1 s, the lift's 0.25 + 0.2 s bound and the hold's 0.2 s at 6 ms.
        assert_eq!(steps, [50.0, 200.0, 100.0, 300.0, 17.0, 75.0, 34.0]);
        assert_eq!((w.steps(), w.substeps(), w.scan_samples), (776.0, 3104.0, 214.0 * 214.0));
        assert!((w.seconds() - 2.05).abs() < 1e-9, "{}", w.seconds());
        assert_eq!(w.check(), Ok(()));
    }

    #[test]
    fn every_work_setting_field_pushed_to_an_extreme_is_refused_by_name() {
        let cases = [
            ("dt_s = 0.002", "dt_s = 1e-12", "field `integration.dt_s`: 0.000000000001 must be from 0.00001 to 0.01"),
            ("held_dt_s = 0.006", "held_dt_s = 1e-9", "field `integration.held_dt_s`: 0.000000001 must be from 0.00001 to 0.01"),
            (
                "settle_s = 0.1",
                "settle_s = 1e9",
                "field `trial.settle_s`: 1000000000 makes the settle phase 5.000e11 steps of integration.dt_s = 0.002 s",
            ),
            ("move_s = 0.4", "move_s = 3600.0", "field `trial.move_s`: 3600 makes the transit phase 1.800e6 steps"),
            (
                "approach_speed_m_s = 0.3",
                "approach_speed_m_s = 1e-9",
                "field `trial.standoff_m`: 0.06 (at trial.approach_speed_m_s = 0.000000001) makes the approach phase",
            ),
            (
                "standoff_m = 0.06",
                "standoff_m = 1e6",
                "field `trial.standoff_m`: 1000000 (at trial.approach_speed_m_s = 0.3) makes the approach phase",
            ),
            ("max_close_s = 0.6", "max_close_s = 1e6", "field `trial.max_close_s`: 1000000 makes the close phase 5.000e8 steps"),
            (
                "lift_height_m = 0.10",
                "lift_height_m = 1000.0",
                "field `trial.lift_height_m`: 1000 (at trial.lift_speed_m_s = 0.4) makes the lift phase",
            ),
            (
                "lift_speed_m_s = 0.4",
                "lift_speed_m_s = 1e-6",
                "field `trial.lift_height_m`: 0.1 (at trial.lift_speed_m_s = 0.000001) makes the lift phase",
            ),
            (
                "lift_accel_m_s2 = 2.0",
                "lift_accel_m_s2 = 1e-9",
                "field `trial.lift_height_m`: 0.1 (at trial.lift_speed_m_s = 0.4) makes the lift phase 6.667e10 steps",
            ),
            ("hold_s = 0.2", "hold_s = 1e7", "field `trial.hold_s`: 10000000 makes the hold phase"),
            (
                "dt_s = 0.002",
                "dt_s = 0.00001",
                "field `trial.max_close_s`: 0.6 makes the close phase 6.000e4 steps of integration.dt_s = 0.00001 s",
            ),
            ("resolution_m = 0.0015", "resolution_m = 0.0001", "field `scanner.resolution_m`: 1.025e7 samples"),
        ];
        for (from, to, expected) in cases {
            let e = refusal(from, to);
            assert!(e.starts_with(&format!("scenes/big.toml: {expected}")), "{to}: {e}");
        }
        // 64 substeps are fine for the lab's trial, not for 20 s of settling (10,726 steps).
        let long = EMBEDDED_SCENE.replacen("settle_s = 0.1", "settle_s = 20.0", 1);
        let e = SceneSpec::parse(&long.replacen("substeps = 4", "substeps = 64", 1), Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.starts_with("s.toml: field `trial.settle_s`: 20 makes the settle phase 1.000e4 steps"), "{e}");
        assert!(e.contains("at most 400000 solver substeps (64 per step"), "{e}");
        assert!(refusal("settle_s = 0.1", "settle_s = 1e9").contains("at most 50000 physics steps"));
    }

    #[test]
    fn a_long_but_capped_trial_is_accepted() {
        // 20 s of settling at 2 ms is 10,000 steps: long, under the cap.
        let spec = SceneSpec::parse(&EMBEDDED_SCENE.replacen("settle_s = 0.1", "settle_s = 20.0", 1), Path::new("s.toml")).unwrap();
        let w = TrialWork::of(&spec);
        assert_eq!(w.phases[0].steps, 10_000.0);
        assert!(w.steps() < MAX_TRIAL_STEPS);
    }
}
