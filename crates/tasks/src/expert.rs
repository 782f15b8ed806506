//! Scripted experts: sanity baselines that move straight to the goal.

/// The action that moves `achieved` straight towards `desired` when one unit of action moves
/// `step_per_unit`: `(desired − achieved) / step_per_unit`, scaled down as a whole (keeping its
/// direction) so no component leaves `[−1, 1]`.
pub fn straight_to_goal(achieved: &[f32], desired: &[f32], step_per_unit: f32) -> Vec<f32> {
    let mut action: Vec<f32> = desired
        .iter()
        .zip(achieved)
        .map(|(d, a)| (d - a) / step_per_unit)
        .collect();
    let largest = action.iter().fold(0.0f32, |m, a| m.max(a.abs()));
    if largest > 1.0 {
        action.iter_mut().for_each(|a| *a /= largest);
    }
    action
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lands_on_a_near_goal_and_keeps_direction_for_a_far_one() {
        let near = straight_to_goal(&[0.0, 0.0], &[0.02, -0.01], 0.05);
        assert!((near[0] - 0.4).abs() < 1e-6 && (near[1] + 0.2).abs() < 1e-6);
        let far = straight_to_goal(&[0.0, 0.0], &[0.4, -0.2], 0.05);
        assert!((far[0] - 1.0).abs() < 1e-6 && (far[1] + 0.5).abs() < 1e-6);
    }
}
