//! The per-step record as an OpenSim storage file (.sto), which OpenSim's plotter opens:
//! a name line, `version=1`, `nRows`, `nColumns`, `inDegrees=no`, `endheader`, then a
//! tab-separated label row starting with `time` and one row per step.

use crate::output::{csv_values, CSV_COLUMNS};
use crate::rollout::Sample;

/// The record as .sto text: the CSV's columns and values (`time` for `t`; `NaN` where the
/// CSV has an empty cell), angles in rad.
pub fn record_sto(name: &str, record: &[Sample]) -> Vec<u8> {
    let mut out = String::with_capacity(record.len() * 300 + 512);
    let title: String = name
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    out.push_str(&format!(
        "{}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader\n",
        if title.trim().is_empty() {
            "squatjump"
        } else {
            title.trim()
        },
        record.len(),
        CSV_COLUMNS.len()
    ));
    out.push_str("time");
    for c in &CSV_COLUMNS[1..] {
        out.push('\t');
        out.push_str(c);
    }
    out.push('\n');
    for s in record {
        for (i, v) in csv_values(s).iter().enumerate() {
            if i > 0 {
                out.push('\t');
            }
            match v {
                Some(v) => out.push_str(&format!("{v}")),
                None => out.push_str("NaN"),
            }
        }
        out.push('\n');
    }
    out.into_bytes()
}
