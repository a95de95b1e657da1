//! The `squatjump` command line: parses the arguments and hands each command to its module
//! in `cli/`; the library does the work.

use std::process::ExitCode;

mod cli;

use cli::args::Command;
use cli::exit::{error_line, exit_code, EXIT_INTERNAL, EXIT_OK};

/// Runs the command the arguments name.
fn run() -> anyhow::Result<()> {
    match cli::args::parse().command {
        Command::Run(a) => cli::run::run(&a),
        Command::Calibrate(a) => cli::calibrate::calibrate(&a),
        Command::Compare(a) => cli::compare::compare(&a),
        Command::Match(a) => cli::search::match_command(&a),
        Command::Optimize(a) => cli::search::optimize(&a),
        Command::Profile(a) => cli::profile::profile(&a),
        Command::Loads(a) => cli::loads::loads(&a),
        Command::OneRepMax(a) => cli::one_rep_max::one_rep_max(&a),
        Command::Bench(a) => cli::bench::bench(&a),
        Command::CompareModels(a) => cli::compare_models::compare_models_command(&a),
        Command::FitTorque(a) => cli::fit::fit_torque(&a),
        Command::Subject(a) => cli::fit::subject(&a),
        Command::Sweep(a) => cli::sweep::sweep(&a),
        Command::SweepMerge(a) => cli::sweep::sweep_merge(&a),
        Command::Serve(a) => cli::serve::serve(&a),
    }
}

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        eprintln!("error: internal error (a bug in squatjump, please report it): {info}");
    }));
    let outcome = std::panic::catch_unwind(|| {
        // Test hook: the internal-error exit, reached as a bug would reach it.
        if std::env::var_os("SQUATJUMP_TEST_INTERNAL_ERROR").is_some() {
            panic!("SQUATJUMP_TEST_INTERNAL_ERROR is set");
        }
        run()
    });
    match outcome {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => match exit_code(&e) {
            // A reader that closed standard output: the output is not wanted, quietly.
            EXIT_OK => ExitCode::SUCCESS,
            code => {
                eprintln!("error: {}", error_line(&e));
                ExitCode::from(code)
            }
        },
        Err(_) => ExitCode::from(EXIT_INTERNAL),
    }
}
