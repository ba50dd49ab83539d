//! The lift's motion: a trapezoidal velocity profile, as an arm controller lifts, instead of a
//! velocity step. The step (0 to `lift_speed_m_s` within one 2 ms physics step, 200 m/s²)
//! made the held object slip millimetres down the fingers at its start, whatever its weight;
//! with a bounded acceleration `a` the load on the fingers is at most m·(g + a) and the
//! Coulomb limit of the grip is μ·(F₁ + F₂)/(g + a).

use crate::scene::spec::TrialSpec;

/// A rest-to-rest lift of `height_m` with the speed capped at `speed_m_s` and the acceleration
/// (and deceleration) at `accel_m_s2`: accelerate, cruise, decelerate (a triangle when the
/// height is too short to reach the cruise speed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftProfile {
    /// Height of the lift, m.
    pub height_m: f64,
    /// Largest speed, m/s.
    pub speed_m_s: f64,
    /// Acceleration and deceleration, m/s².
    pub accel_m_s2: f64,
}

impl LiftProfile {
    /// The lift of a scene's trial; `None` when the scene gives no acceleration (its lift's
    /// velocity is a step, as before the profile).
    pub fn of(trial: &TrialSpec) -> Option<Self> {
        trial.lift_accel_m_s2.map(|a| LiftProfile { height_m: trial.lift_height_m, speed_m_s: trial.lift_speed_m_s, accel_m_s2: a })
    }

    /// The speed actually reached, m/s (below the cap on a short lift).
    pub fn peak_speed_m_s(&self) -> f64 {
        self.speed_m_s.min((self.height_m * self.accel_m_s2).sqrt())
    }

    /// Duration of the acceleration (and of the deceleration), s.
    fn ramp_s(&self) -> f64 {
        self.peak_speed_m_s() / self.accel_m_s2
    }

    /// Duration of the whole lift, s.
    pub fn duration_s(&self) -> f64 {
        let v = self.peak_speed_m_s();
        let ramp_distance = v * v / self.accel_m_s2;
        2.0 * self.ramp_s() + (self.height_m - ramp_distance).max(0.0) / v
    }

    /// The largest upward acceleration of the lift, m/s² (the one that loads the grip most).
    pub fn peak_accel_m_s2(&self) -> f64 {
        self.accel_m_s2
    }

    /// Height above the start at time `t_s`, m (0 before, `height_m` after).
    pub fn height_at(&self, t_s: f64) -> f64 {
        let (a, v, total) = (self.accel_m_s2, self.peak_speed_m_s(), self.duration_s());
        let ramp = self.ramp_s();
        let t = t_s.clamp(0.0, total);
        if t <= ramp {
            0.5 * a * t * t
        } else if t <= total - ramp {
            0.5 * a * ramp * ramp + v * (t - ramp)
        } else {
            let left = total - t;
            self.height_m - 0.5 * a * left * left
        }
    }

    /// Heights at the end of each physics step of `dt_s`, the last one exactly `height_m`.
    pub fn samples(&self, dt_s: f64) -> Vec<f64> {
        let n = (self.duration_s() / dt_s).ceil().max(1.0) as usize;
        (1..=n).map(|k| if k == n { self.height_m } else { self.height_at(k as f64 * dt_s) }).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_reaches_the_height_with_bounded_acceleration() {
        let p = LiftProfile { height_m: 0.10, speed_m_s: 0.4, accel_m_s2: 2.0 };
        assert!((p.duration_s() - 0.45).abs() < 1e-12, "{}", p.duration_s());
        let dt = 0.002;
        let h = p.samples(dt);
        assert_eq!(h.len(), 225);
        assert!((h[h.len() - 1] - 0.10).abs() < 1e-12);
        // Second differences are the acceleration: never above the profile's.
        let mut prev = [0.0, 0.0];
        for &z in &h {
            let acc = (z - 2.0 * prev[1] + prev[0]) / (dt * dt);
            assert!((-2.0 - 1e-6..=2.0 + 1e-6).contains(&acc), "{acc}");
            prev = [prev[1], z];
        }
        assert!((p.height_at(0.2) - 0.04).abs() < 1e-12);
    }

    #[test]
    fn short_lift_is_a_triangle() {
        let p = LiftProfile { height_m: 0.01, speed_m_s: 0.4, accel_m_s2: 1.0 };
        assert!((p.peak_speed_m_s() - 0.1).abs() < 1e-12);
        assert!((p.duration_s() - 0.2).abs() < 1e-12);
        assert!((p.height_at(0.1) - 0.005).abs() < 1e-12);
    }
}
