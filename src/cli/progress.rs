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
        "{prefix}{{bar:40}} {{pos}}/{{len}} {what} {{per_sec}} eta {{eta}}"
    )) {
        bar.set_style(style);
    }
    bar
}
