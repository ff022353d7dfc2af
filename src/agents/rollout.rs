//! The on-policy rollout: `n_steps × n_envs` transitions in step-major
//! order (slot `step · n_envs + env`), and GAE(λ) over them.
//!
//! A transition cut by a time limit is stored as its agent's `observe`
//! prepares it: the reward already carries `γ·V(s′)` of the truncated
//! observation and the transition counts as an episode end, so GAE needs
//! no other case (Stable-Baselines3 does the same).

/// Generalised advantage estimation (Schulman et al. 2016) in place.
///
/// `rewards`, `values` and `ends` (1 where the transition ended an
/// episode, else 0) hold `n_steps × n_envs` entries in step-major order;
/// `last_values[env]` is `V` of the observation after each environment's
/// last step. Writes `advantages` and `returns` (`advantage + value`).
/// One summation order, so the same bits everywhere.
#[allow(clippy::too_many_arguments)]
pub(crate) fn gae(
    n_envs: usize,
    n_steps: usize,
    gamma: f32,
    lambda: f32,
    rewards: &[f32],
    values: &[f32],
    ends: &[f32],
    last_values: &[f32],
    advantages: &mut [f32],
    returns: &mut [f32],
) {
    for (env, &last_value) in last_values.iter().enumerate().take(n_envs) {
        let mut running = 0.0f32;
        for step in (0..n_steps).rev() {
            let i = step * n_envs + env;
            let next_value = if step + 1 == n_steps {
                last_value
            } else {
                values[i + n_envs]
            };
            let live = 1.0 - ends[i];
            let delta = rewards[i] + gamma * next_value * live - values[i];
            running = delta + gamma * lambda * live * running;
            advantages[i] = running;
            returns[i] = running + values[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gae_with_lambda_one_is_the_discounted_return_less_the_value() {
        // One environment, 4 steps, an episode end after step 1.
        let rewards = [1.0, 2.0, 3.0, 4.0];
        let values = [0.5, 0.25, 1.0, 2.0];
        let ends = [0.0, 1.0, 0.0, 0.0];
        let last = [10.0];
        let (mut adv, mut ret) = ([0.0; 4], [0.0; 4]);
        gae(
            1, 4, 0.5, 1.0, &rewards, &values, &ends, &last, &mut adv, &mut ret,
        );
        // Returns: episode 1 ends at step 1; episode 2 bootstraps from 10.
        let expected = [
            1.0 + 0.5 * 2.0,
            2.0,
            3.0 + 0.5 * (4.0 + 0.5 * 10.0),
            4.0 + 0.5 * 10.0,
        ];
        assert_eq!(ret, expected);
        for i in 0..4 {
            assert_eq!(adv[i], ret[i] - values[i]);
        }
    }

    #[test]
    fn gae_with_lambda_zero_is_the_one_step_error() {
        let rewards = [1.0, -1.0, 0.5, 2.0, 0.0, 1.0];
        let values = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        let ends = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        let last = [3.0, -3.0];
        let (mut adv, mut ret) = ([0.0; 6], [0.0; 6]);
        // Two environments, three steps each, step-major.
        gae(
            2, 3, 0.9, 0.0, &rewards, &values, &ends, &last, &mut adv, &mut ret,
        );
        let next = [0.3, 0.4, 0.5, 0.6, 3.0, -3.0];
        for i in 0..6 {
            let live = 1.0 - ends[i];
            let delta = rewards[i] + 0.9 * next[i] * live - values[i];
            assert_eq!(adv[i], delta, "slot {i}");
        }
    }
}
