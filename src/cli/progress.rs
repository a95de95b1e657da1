//! Progress bars on stderr, shown only when it is a terminal.

/// A progress bar on stderr when it is a terminal; hidden otherwise (CI, pipes).
pub(crate) fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    bar(len, "", what)
}

/// A progress bar of one phase of a command (`search`, `intervals`), named at its left.
pub(crate) fn phase_progress(phase: &str, len: u64, what: &str) -> indicatif::ProgressBar {
    bar(len, &format!("{phase} "), what)
}

fn bar(len: u64, prefix: &str, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "{prefix}{{bar:40}} {{pos}}/{{len}} {what} {{per_sec}} {{eta}}"
    )) {
        bar.set_style(style.with_key("eta", settled_eta));
    }
    bar
}

/// The time left at the mean rate so far, shown once it has settled: after 2 s and 5 % of
/// the work (a batch's first items finish together, after its slowest start).
fn settled_eta(state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write) {
    let (pos, len, elapsed) = (state.pos(), state.len().unwrap_or(0), state.elapsed());
    if pos == 0 || elapsed.as_secs_f64() < 2.0 || pos * 20 < len {
        let _ = w.write_str("eta …");
        return;
    }
    let left = elapsed.as_secs_f64() * len.saturating_sub(pos) as f64 / pos as f64;
    let _ = write!(w, "eta {:.0} s", left);
}
