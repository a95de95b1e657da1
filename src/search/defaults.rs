//! The search settings used when none is given, by the commands and the sweep files alike.

use super::Goal;

/// Evaluations of a search.
pub const BUDGET: usize = 20_000;
/// CMA-ES: population size. The toe-off score is rugged (toe-off falls on whole steps), and
/// a population of 24 beats the textbook 4 + 3 ln n = 8 on it (docs/results.md).
pub const POPULATION: usize = 24;
/// CMA-ES: initial step size, as a fraction of each range.
pub const SIGMA: f64 = 0.3;
/// Simulated annealing: initial temperature.
pub const T0: f64 = 10.0;
/// Simulated annealing: stop below this temperature.
pub const T_MIN: f64 = 0.01;
/// Simulated annealing: moves of each variable per temperature (N_S x N_T).
pub const PER_VARIABLE: usize = 50;
/// Simulated annealing: N_S, cycles between step-length adjustments (Corana et al. 1987),
/// when it divides the moves per variable ([`cycles`]).
pub const CYCLES: usize = 10;
/// Simulated annealing: cooling fraction per temperature when matching.
pub const MATCH_COOLING: f64 = 0.1;
/// Simulated annealing: cooling fraction per temperature when optimising the jump height
/// or a lift.
pub const OPTIMIZE_COOLING: f64 = 0.2;
/// Grid: step, ms.
pub const GRID_STEP_MS: u32 = 1;
/// Intervals: the score tolerance above the best.
pub const INTERVAL_TOLERANCE: f64 = 0.5;
/// Intervals: step of the profile walk, ms.
pub const PROFILE_STEP_MS: u32 = 8;
/// Intervals: evaluations of each re-optimisation of the other variables.
pub const PROFILE_BUDGET: usize = 80;
/// Intervals: most evaluations of all the walks together, shared equally among them (two
/// per variable: 3 000 each for SJbw's five timings). The default `match` of SJbw needs
/// 7 760 in all and 1 974 for its longest walk (the hip ramp upwards), its `optimize` 3 856
/// and 1 079: neither is cut short.
pub const INTERVAL_BUDGET: usize = 30_000;

/// Simulated annealing's cooling fraction for a goal when none is given: 0.1 matching, 0.2
/// otherwise.
pub fn cooling(goal: &Goal) -> f64 {
    match goal {
        Goal::Match(_) => MATCH_COOLING,
        Goal::Optimize | Goal::Lift(_) => OPTIMIZE_COOLING,
    }
}

/// N_S when none is given: [`CYCLES`] when it divides `per_variable`, else `per_variable`
/// (one adjustment per temperature).
pub fn cycles(per_variable: usize) -> usize {
    if per_variable % CYCLES == 0 {
        CYCLES
    } else {
        per_variable
    }
}
