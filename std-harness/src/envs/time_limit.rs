//! Gymnasium's `TimeLimit` wrapper, as a counter the ports carry.
//!
//! `gymnasium/wrappers/common.py`: every step increments the elapsed count;
//! once it reaches `max_episode_steps` the step is reported as `truncated`,
//! whether or not it is also `terminated`. `reset` sets the count to zero.

/// The step counter of Gymnasium's `TimeLimit`.
///
/// ```
/// use rlcore_harness::envs::TimeLimit;
/// let mut limit = TimeLimit::new(Some(2));
/// assert!(!limit.tick());
/// assert!(limit.tick());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TimeLimit {
    max_episode_steps: Option<u32>,
    elapsed_steps: u32,
}

impl TimeLimit {
    /// A limit of `max_episode_steps` steps, or none.
    pub const fn new(max_episode_steps: Option<u32>) -> Self {
        TimeLimit {
            max_episode_steps,
            elapsed_steps: 0,
        }
    }

    /// The limit, if any.
    pub fn max_episode_steps(&self) -> Option<u32> {
        self.max_episode_steps
    }

    /// Steps taken since the last reset.
    pub fn elapsed_steps(&self) -> u32 {
        self.elapsed_steps
    }

    /// Starts counting a new episode.
    pub fn reset(&mut self) {
        self.elapsed_steps = 0;
    }

    /// Counts one step; `true` if this step truncates the episode.
    #[inline]
    pub fn tick(&mut self) -> bool {
        self.elapsed_steps = self.elapsed_steps.saturating_add(1);
        self.max_episode_steps
            .is_some_and(|max| self.elapsed_steps >= max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truncates_at_the_limit_and_restarts_on_reset() {
        let mut limit = TimeLimit::new(Some(3));
        assert_eq!(
            [limit.tick(), limit.tick(), limit.tick()],
            [false, false, true]
        );
        assert!(limit.tick(), "stepping past the limit stays truncated");
        limit.reset();
        assert!(!limit.tick());
        let mut unlimited = TimeLimit::new(None);
        assert!((0..1000).all(|_| !unlimited.tick()));
    }
}
