//! `squatjump serve`: binds the page's server on loopback, opens a browser if asked, and
//! answers until Ctrl-C (or SIGTERM).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use squatjump::serve::{Catalogue, Limits, Server};

#[derive(clap::Args)]
/// `squatjump serve`.
pub(crate) struct ServeArgs {
    /// A scene file (RON) to serve beside the shipped ones, opened first; or the name of a
    /// shipped scene (sj_bw, athlete/sj_bw, ...) to open. Default: sj_bw.
    scene: Option<PathBuf>,
    /// The port on 127.0.0.1 (0: any free port; the address is printed).
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// Open the page in the default browser (xdg-open, or open on macOS).
    #[arg(long)]
    open: bool,
    /// Requests worked on at once; the others wait their turn (default: the cores, at most 4).
    #[arg(long)]
    workers: Option<usize>,
}

/// Runs `squatjump serve`.
pub(crate) fn serve(a: &ServeArgs) -> anyhow::Result<()> {
    let catalogue = Catalogue::load(a.scene.as_deref())?;
    let workers = a
        .workers
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get().min(4)));
    if workers == 0 {
        return Err(squatjump::Error::option("workers", "must be at least 1").into());
    }
    let server = Server::bind(catalogue, a.port, workers, Limits::default())?;
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, Arc::clone(&stop))
            .map_err(|e| super::exit::Internal(format!("cannot handle signal {signal}: {e}")))?;
    }
    let url = server.url();
    eprintln!("squatjump serve: listening on {url} (127.0.0.1 only); Ctrl-C stops it");
    if a.open {
        open_browser(&url);
    }
    server.run(&stop);
    eprintln!("squatjump serve: stopped");
    Ok(())
}

/// Opens `url` in the default browser; a note if none can be started.
fn open_browser(url: &str) {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else {
        "xdg-open"
    };
    let started = std::process::Command::new(opener)
        .arg(url)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    if let Err(e) = started {
        eprintln!("note: cannot open a browser ({opener}: {e}); open {url} yourself");
    }
}
