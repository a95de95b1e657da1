//! Simulated annealing (docs/model.md §10): the sequential chain of Corana et al. (1987) and
//! Goffe et al. (1994), made parallel by speculation without changing a single step.
//!
//! The chain moves one variable at a time, in turn (a cycle moves each once): a proposal
//! moves variable h by r·v_h, r uniform in [−1, 1] and v_h its step length (a value outside
//! the bounds is redrawn uniformly within them, on the variable's grid), and is accepted when
//! it is not worse or, worse by Δ, with probability exp(−Δ/T) (Metropolis). After every
//! `cycles` (N_S) cycles each step length is adjusted from the fraction of its moves accepted
//! ([`adjusted_step`]); after every `adjustments` (N_T) adjustments the temperature falls by
//! the cooling fraction and the chain goes back to the best point so far. It stops below the
//! minimum temperature (or at the budget).
//!
//! The random numbers of step k are a function of the seed and k only ([`draws`]), so the
//! chain is the same however its points are evaluated. To use several threads, the driver
//! builds, from the current state, the next proposals the chain would make if every proposal
//! not yet evaluated were rejected, until it has `lookahead` of them, and evaluates those in
//! parallel. The chain itself then advances only on known values: at the first of them that
//! it accepts, the later ones (built from a point the chain has left) are not used and
//! speculation starts again from the new state. Every evaluated point is remembered, so a
//! discarded proposal that the chain asks for later costs nothing. A run is bit-identical to
//! a purely sequential one whatever the lookahead and the thread count; only the number of
//! rollouts depends on the lookahead.

use std::collections::{HashMap, HashSet};

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::evaluator::{key, Evaluator};
use super::Variable;

/// The annealing schedule (Corana et al. 1987): temperatures, and how many moves each
/// variable makes per step-length adjustment and per temperature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// Initial temperature T0 (score units).
    pub t0: f64,
    /// Fraction by which T falls at each reduction (T ← (1 − cooling) T), in (0, 1).
    pub cooling: f64,
    /// N_S: cycles (one move of every variable) between step-length adjustments.
    pub cycles: usize,
    /// N_T: step-length adjustments per temperature.
    pub adjustments: usize,
    /// The chain stops once T is at or below this.
    pub t_min: f64,
}

/// The uniform random numbers in [0, 1) of chain step `k` (0 is the first move after the
/// start point): the move's r (as (r + 1) / 2), the redraw used when the move leaves the
/// bounds, and the Metropolis uniform. ChaCha8 stream 1 of the seed, 3 numbers per step.
pub fn draws(seed: u64, k: u64) -> [f64; 3] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    rng.set_word_pos(6 * k as u128);
    [unit(&mut rng), unit(&mut rng), unit(&mut rng)]
}

/// The start point: each variable drawn uniformly on its grid (ChaCha8 stream 0 of the seed).
pub fn start(seed: u64, vars: &[Variable]) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    vars.iter().map(|v| on_grid(v, unit(&mut rng))).collect()
}

/// A uniform number in [0, 1) from 53 random bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// The grid value of a variable that a uniform `u` in [0, 1) picks, every grid point of the
/// bounds equally likely.
pub fn on_grid(v: &Variable, u: f64) -> f64 {
    let n = ((v.hi - v.lo) / v.resolution).round() + 1.0;
    super::snap(v, v.lo + (u * n).floor().min(n - 1.0) * v.resolution)
}

/// Corana's step-length rule: with a fraction ρ = accepted / cycles of a variable's moves
/// accepted, the step v grows to v (1 + 2 (ρ − 0.6) / 0.4) above ρ = 0.6 and shrinks to
/// v / (1 + 2 (0.4 − ρ) / 0.4) below 0.4 (c = 2); then it is held within [resolution,
/// range] (Goffe et al. cap it at the range; below one resolution every move would snap back
/// to the current point).
pub fn adjusted_step(v: &Variable, step: f64, accepted: usize, cycles: usize) -> f64 {
    let ratio = accepted as f64 / cycles.max(1) as f64;
    let s = if ratio > 0.6 {
        step * (1.0 + 2.0 * (ratio - 0.6) / 0.4)
    } else if ratio < 0.4 {
        step / (1.0 + 2.0 * (0.4 - ratio) / 0.4)
    } else {
        step
    };
    s.clamp(v.resolution, v.hi - v.lo)
}

/// The state of one annealing chain.
#[derive(Debug, Clone)]
pub struct Chain<'a> {
    vars: &'a [Variable],
    schedule: Schedule,
    seed: u64,
    /// Moves judged so far.
    k: u64,
    x: Vec<f64>,
    f: f64,
    best: (Vec<f64>, f64),
    step: Vec<f64>,
    accepted: Vec<usize>,
    cycle: usize,
    adjustment: usize,
    t: f64,
}

impl<'a> Chain<'a> {
    /// A chain at the start point `x` of score `f`, at T0, every step length half its range.
    pub fn new(vars: &'a [Variable], schedule: Schedule, seed: u64, x: Vec<f64>, f: f64) -> Self {
        Chain {
            vars,
            schedule,
            seed,
            k: 0,
            best: (x.clone(), f),
            x,
            f,
            step: vars.iter().map(|v| 0.5 * (v.hi - v.lo)).collect(),
            accepted: vec![0; vars.len()],
            cycle: 0,
            adjustment: 0,
            t: schedule.t0,
        }
    }

    /// Whether the temperature has reached the minimum.
    pub fn finished(&self) -> bool {
        self.t <= self.schedule.t_min
    }

    /// The current temperature.
    pub fn temperature(&self) -> f64 {
        self.t
    }

    /// The step lengths, in each variable's units.
    pub fn steps(&self) -> &[f64] {
        &self.step
    }

    /// The current point and its score.
    pub fn current(&self) -> (&[f64], f64) {
        (&self.x, self.f)
    }

    /// The best point so far and its score.
    pub fn best(&self) -> (&[f64], f64) {
        (&self.best.0, self.best.1)
    }

    /// Moves judged so far.
    pub fn moves(&self) -> u64 {
        self.k
    }

    /// The next proposal: the current point with variable k mod n moved.
    pub fn proposal(&self) -> Vec<f64> {
        let h = (self.k % self.vars.len() as u64) as usize;
        let v = &self.vars[h];
        let [r, redraw, _] = draws(self.seed, self.k);
        let moved = self.x[h] + (2.0 * r - 1.0) * self.step[h];
        let mut c = self.x.clone();
        c[h] = if moved < v.lo || moved > v.hi {
            on_grid(v, redraw)
        } else {
            super::snap(v, moved)
        };
        c
    }

    /// Judges the proposal `c` ([`Chain::proposal`]) of score `value` (`None`: take it as
    /// rejected, for speculation) and advances the schedule.
    pub fn advance(&mut self, c: Vec<f64>, value: Option<f64>) {
        let n = self.vars.len();
        let h = (self.k % n as u64) as usize;
        if let Some(s) = value {
            let [_, _, u] = draws(self.seed, self.k);
            let delta = s - self.f;
            if delta <= 0.0 || u < (-delta / self.t).exp() {
                self.x = c;
                self.f = s;
                self.accepted[h] += 1;
                if self.f < self.best.1 {
                    self.best = (self.x.clone(), self.f);
                }
            }
        }
        self.k += 1;
        if h + 1 < n {
            return;
        }
        self.cycle += 1;
        if self.cycle < self.schedule.cycles {
            return;
        }
        self.cycle = 0;
        for (i, v) in self.vars.iter().enumerate() {
            self.step[i] = adjusted_step(v, self.step[i], self.accepted[i], self.schedule.cycles);
        }
        self.accepted.fill(0);
        self.adjustment += 1;
        if self.adjustment < self.schedule.adjustments {
            return;
        }
        self.adjustment = 0;
        self.t *= 1.0 - self.schedule.cooling;
        self.x = self.best.0.clone();
        self.f = self.best.1;
    }
}

/// What the chain needs from the evaluator: a memory of scores, parallel evaluation of new
/// points, and the accounting of the chain's own evaluations.
pub trait Points: Sync {
    /// The score of `x` if it has been evaluated.
    fn known(&self, x: &[f64]) -> Option<f64>;
    /// Evaluates these distinct, unknown points (in parallel) and remembers their scores.
    fn evaluate(&self, xs: &[Vec<f64>]);
    /// Counts one evaluation of the chain (score `s` at `x`).
    fn record(&self, x: &[f64], s: f64);
    /// Chain evaluations still allowed by the budget (not by an interruption).
    fn remaining(&self) -> usize;
    /// Whether the chain must stop now (budget reached or interrupted).
    fn stop(&self) -> bool;
    /// Called after each parallel round (progress, checkpoints).
    fn after_round(&self);
}

/// Runs the chain from [`start`] to the end of its schedule or the budget, evaluating up to
/// `lookahead` speculative proposals at a time (see the module comment). Returns the chain's
/// final state.
pub fn run<'a, P: Points>(
    points: &P,
    vars: &'a [Variable],
    schedule: Schedule,
    seed: u64,
    lookahead: usize,
) -> Option<Chain<'a>> {
    if points.remaining() == 0 {
        return None;
    }
    let x0 = start(seed, vars);
    if points.known(&x0).is_none() {
        points.evaluate(std::slice::from_ref(&x0));
    }
    let f0 = points.known(&x0)?;
    points.record(&x0, f0);
    points.after_round();
    let mut chain = Chain::new(vars, schedule, seed, x0, f0);
    loop {
        // The chain proper, on known scores only.
        while !chain.finished() && !points.stop() {
            let c = chain.proposal();
            let Some(s) = points.known(&c) else { break };
            points.record(&c, s);
            chain.advance(c, Some(s));
        }
        if chain.finished() || points.stop() {
            return Some(chain);
        }
        // Speculation: the chain's next proposals if every unknown one were rejected.
        let mut spec = chain.clone();
        let mut pending: Vec<Vec<f64>> = Vec::new();
        let mut seen = HashSet::new();
        let mut moves = 0;
        let limit = points.remaining();
        while pending.len() < lookahead.max(1) && moves < limit && !spec.finished() {
            let c = spec.proposal();
            let s = points.known(&c);
            if s.is_none() && seen.insert(key(&c)) {
                pending.push(c.clone());
            }
            spec.advance(c, s);
            moves += 1;
        }
        points.evaluate(&pending);
        points.after_round();
    }
}

/// The outcome of [`anneal`].
#[derive(Debug, Clone, PartialEq)]
pub struct Annealed {
    /// Best point.
    pub best_x: Vec<f64>,
    /// Its score.
    pub best_score: f64,
    /// The chain's evaluations (start point included).
    pub evaluations: usize,
    /// Calls of the objective (distinct points evaluated, speculative ones included).
    pub calls: usize,
    /// The final temperature.
    pub temperature: f64,
    /// The final step lengths.
    pub steps: Vec<f64>,
    /// The chain's moves (evaluations after the start point).
    pub moves: u64,
}

/// Minimises `f` over `vars` by the chain, with a memory of every point and at most
/// `budget` chain evaluations, `lookahead` proposals evaluated at a time (in parallel on the
/// current rayon pool). For tests and for objectives outside a scene.
pub fn anneal(
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    vars: &[Variable],
    schedule: Schedule,
    seed: u64,
    lookahead: usize,
    budget: usize,
) -> Option<Annealed> {
    struct Memo<'f> {
        f: &'f (dyn Fn(&[f64]) -> f64 + Sync),
        seen: std::sync::Mutex<(HashMap<Vec<u64>, f64>, usize, usize)>,
        budget: usize,
    }
    impl Points for Memo<'_> {
        fn known(&self, x: &[f64]) -> Option<f64> {
            self.seen.lock().unwrap().0.get(&key(x)).copied()
        }
        fn evaluate(&self, xs: &[Vec<f64>]) {
            let v: Vec<f64> = xs.par_iter().map(|x| (self.f)(x)).collect();
            let mut st = self.seen.lock().unwrap();
            for (x, s) in xs.iter().zip(v) {
                st.0.insert(key(x), s);
                st.2 += 1;
            }
        }
        fn record(&self, _: &[f64], _: f64) {
            self.seen.lock().unwrap().1 += 1;
        }
        fn remaining(&self) -> usize {
            self.budget.saturating_sub(self.seen.lock().unwrap().1)
        }
        fn stop(&self) -> bool {
            self.remaining() == 0
        }
        fn after_round(&self) {}
    }
    let memo = Memo {
        f,
        seen: std::sync::Mutex::new((HashMap::new(), 0, 0)),
        budget,
    };
    let chain = run(&memo, vars, schedule, seed, lookahead)?;
    let st = memo.seen.lock().unwrap();
    let (x, s) = chain.best();
    Some(Annealed {
        best_x: x.to_vec(),
        best_score: s,
        evaluations: st.1,
        calls: st.2,
        temperature: chain.temperature(),
        steps: chain.steps().to_vec(),
        moves: chain.moves(),
    })
}

/// The search's evaluator as the chain's memory: the chain's evaluations are the search's
/// evaluations (the budget, the history, `stop_after`); the speculative rollouts are its
/// rollouts.
impl Points for Evaluator<'_> {
    fn known(&self, x: &[f64]) -> Option<f64> {
        self.lock()
            .cache
            .get(&key(x))
            .and_then(|c| c.get().copied())
    }

    fn evaluate(&self, xs: &[Vec<f64>]) {
        // The new points, in groups stepped together; known (and repeated) ones are skipped.
        self.prefetch(&xs.iter().collect::<Vec<_>>());
    }

    fn record(&self, x: &[f64], s: f64) {
        self.count(x, s);
        self.note_history();
        if self.stop_after.is_some_and(|n| self.evaluations() >= n) {
            self.interrupted
                .store(true, std::sync::atomic::Ordering::Relaxed);
        }
    }

    fn remaining(&self) -> usize {
        self.budget.saturating_sub(self.evaluations())
    }

    fn stop(&self) -> bool {
        self.done()
    }

    fn after_round(&self) {
        self.after_batch();
    }
}

/// Simulated annealing in a search ([`run`] on the evaluator).
pub(super) fn annealing(
    ev: &Evaluator,
    vars: &[Variable],
    schedule: Schedule,
    seed: u64,
    lookahead: usize,
) {
    run(ev, vars, schedule, seed, lookahead);
}
