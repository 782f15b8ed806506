//! How a driven body without an arm behind it follows its target (the door tasks' sphere): a
//! damped spring per axis, integrated implicitly over each physics step — a mocap weld seen
//! from the body. (The Fetch gripper follows its arm instead: [`crate::fetch_arm`].)

/// A per-axis damped spring `ẍ = ω²(target − x) − 2ζω ẋ + bias`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracker {
    /// Natural frequency per axis (rad/s).
    pub omega: [f32; 3],
    /// Damping ratio per axis.
    pub zeta: [f32; 3],
    /// Constant acceleration per axis (m/s²): the arm's slow drift under gravity.
    pub bias: [f32; 3],
}

impl Tracker {
    /// The velocity after one physics step of `h` seconds from position `x` and velocity `v`
    /// towards `target`: implicit Euler, stable at any step.
    pub fn velocity(&self, x: [f32; 3], v: [f32; 3], target: [f32; 3], h: f32) -> [f32; 3] {
        std::array::from_fn(|k| {
            let (w, z) = (self.omega[k], self.zeta[k]);
            let (stiffness, damping) = (w * w, 2.0 * z * w);
            (v[k] + h * (stiffness * (target[k] - x[k]) + self.bias[k]))
                / (1.0 + h * damping + h * h * stiffness)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_moves_most_of_the_way_and_settles_without_overshoot() {
        let t = Tracker {
            omega: [57.0; 3],
            zeta: [1.0; 3],
            bias: [0.0; 3],
        };
        let (mut x, mut v) = ([0.0f32; 3], [0.0f32; 3]);
        let h = 0.01;
        let mut peak = 0.0f32;
        for i in 0..40 {
            v = t.velocity(x, v, [0.05, 0.0, 0.0], h);
            for k in 0..3 {
                x[k] += h * v[k];
            }
            peak = peak.max(x[0]);
            if i == 3 {
                // After one control step the gripper has covered about 60 % of the way.
                assert!((0.025..0.04).contains(&x[0]), "{x:?}");
            }
        }
        assert!((x[0] - 0.05).abs() < 1e-4 && peak <= 0.0501, "{x:?} {peak}");
        assert_eq!((x[1], x[2]), (0.0, 0.0));
    }
}
