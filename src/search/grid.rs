//! The exhaustive grid search.

use crate::error::{Error, Result};

use super::evaluator::Evaluator;
use super::{snap, Variable};

pub(super) fn grid_axes(
    here: &[f64],
    vars: &[Variable],
    step: u32,
    window: Option<u32>,
) -> Vec<Vec<f64>> {
    vars.iter()
        .zip(here.iter().copied())
        .map(|(v, c)| {
            let (lo, hi) = match window {
                Some(w) => {
                    let half = w as f64 * v.resolution;
                    (snap(v, c - half), snap(v, c + half))
                }
                None => (v.lo, v.hi),
            };
            let stride = step.max(1) as f64 * v.resolution;
            let n = ((hi - lo) / stride + 1e-9).floor() as usize + 1;
            (0..n).map(|i| snap(v, lo + i as f64 * stride)).collect()
        })
        .collect()
}

pub(super) fn grid(
    ev: &Evaluator,
    here: &[f64],
    vars: &[Variable],
    step: u32,
    window: Option<u32>,
) -> Result<()> {
    let axes = grid_axes(here, vars, step, window);
    let total: usize = axes.iter().map(|a| a.len()).product();
    if total > ev.budget {
        return Err(Error::option(
            "budget",
            format!(
                "the grid has {total} points, over the budget of {}: narrow it (the window, \
                 the step) or raise the budget",
                ev.budget
            ),
        ));
    }
    const BATCH: usize = 256;
    let mut index = vec![0usize; axes.len()];
    let mut batch = Vec::with_capacity(BATCH);
    for _ in 0..total {
        batch.push(
            index
                .iter()
                .zip(&axes)
                .map(|(&i, a)| a[i])
                .collect::<Vec<f64>>(),
        );
        for d in (0..axes.len()).rev() {
            index[d] += 1;
            if index[d] < axes[d].len() {
                break;
            }
            index[d] = 0;
        }
        if batch.len() == BATCH {
            if ev.batch(&batch).is_err() || ev.is_interrupted() {
                return Ok(());
            }
            batch.clear();
        }
    }
    if !batch.is_empty() {
        let _ = ev.batch(&batch);
    }
    Ok(())
}
