//! The `squatjump` command line: a thin layer over the library.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use rayon::prelude::*;

use squatjump::predict::{self, loads, one_rep_max};
use squatjump::scene::TorqueModel;
use squatjump::search::{self, Goal, Method, ScoreTerm, SearchOptions};
use squatjump::{analysis, bench, output, Model, Override, Protocol, RolloutOptions, StopAt};

mod cli;

use cli::args::*;
use cli::exit::*;
use cli::fit as cli_fit;
use cli::predict::*;
use cli::search::*;

fn until_name(u: Until) -> &'static str {
    match u {
        Until::ToeOff => "toe-off",
        Until::Landing => "landing",
        Until::End => "end",
    }
}

/// A progress bar on stderr when it is a terminal; hidden otherwise (CI, pipes).
fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "{{bar:40}} {{pos}}/{{len}} {what} {{per_sec}} eta {{eta}}"
    )) {
        bar.set_style(style);
    }
    bar
}

/// Rollouts that continue through the flight to landing (for the flight time).
fn landing() -> RolloutOptions {
    RolloutOptions {
        protocol: Protocol::SquatJump(StopAt::Landing),
        ..RolloutOptions::default()
    }
}

fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Bench {
            scene,
            rollouts,
            threads,
            until,
            seed,
            rerun_hold,
            per_world,
            json,
        } => {
            let sc = squatjump::load_scene(&scene.scene, &scene.overrides())?;
            anyhow::ensure!(rollouts > 0, "--rollouts must be at least 1");
            let threads = threads
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            anyhow::ensure!(threads > 0, "--threads must be at least 1");
            let stop = match until {
                Until::ToeOff => StopAt::ToeOff,
                Until::Landing => StopAt::Landing,
                Until::End => StopAt::End,
            };
            let timings = bench::draw_timings(&sc, rollouts, seed);
            let bar = progress(rollouts as u64, "rollouts");
            let start = std::time::Instant::now();
            anyhow::ensure!(
                !(rerun_hold && per_world.is_some_and(|k| k > 1)),
                "--rerun-hold steps each rollout in its own world: it takes no --per-world over 1"
            );
            let start_at = match (rerun_hold, per_world.unwrap_or(16)) {
                (true, _) => bench::Start::FromZero,
                (false, 1) => bench::Start::FromHold,
                (false, k) => bench::Start::Together(k as usize),
            };
            let timed =
                bench::run_batch_with(&sc, &timings, threads, stop, start_at, &|| bar.inc(1))?;
            let wall = start.elapsed().as_secs_f64();
            bar.finish_and_clear();
            let report = bench::report(&timed, threads, wall);
            if json {
                #[derive(serde::Serialize)]
                struct BenchJson<'a> {
                    #[serde(flatten)]
                    report: &'a bench::BenchReport,
                    activation_clock: &'static str,
                    hold_s: f64,
                }
                let out = BenchJson {
                    report: &report,
                    activation_clock: sc.activation.clock.name(),
                    hold_s: sc.hold_s,
                };
                println!("{}", serde_json::to_string_pretty(&out)?);
            } else {
                print!(
                    "{}",
                    output::bench_text(&sc, &report, until_name(until), seed)
                );
            }
        }
        Command::Compare {
            mut scene,
            json,
            report,
        } => {
            let contacts = scene.contact.take();
            let base = squatjump::load_scene(&scene.scene, &scene.overrides())?;
            let names: Vec<String> = match contacts {
                None => base.contact_settings.keys().cloned().collect(),
                Some(list) => list.split(',').map(|n| n.trim().to_string()).collect(),
            };
            let measured = squatjump::scene::load_measured_grf(&base)?;
            // Each setting is the base scene with `--contact NAME` applied, validated as such.
            let scenes = names
                .iter()
                .map(|name| {
                    let mut overrides = scene.overrides();
                    overrides.push(Override::Contact(name.clone()));
                    squatjump::load_scene(&scene.scene, &overrides)
                })
                .collect::<Result<Vec<_>, _>>()?;
            let simulate = if report.is_some() {
                squatjump::rollout::simulate_with_poses
            } else {
                squatjump::simulate
            };
            let results: Vec<squatjump::RolloutResult> = scenes
                .par_iter()
                .map(|sc| simulate(&Model::build(sc), landing()))
                .collect();
            let runs: Vec<output::ContactRun> = results
                .iter()
                .zip(&names)
                .map(|(result, name)| output::ContactRun {
                    contact: name.clone(),
                    summary: analysis::summarize_against(result, measured.as_ref()),
                })
                .collect();
            if let Some(dir) = &report {
                output::report::write_report(
                    dir,
                    &output::report::Report {
                        title: format!("{} — contact settings compared", base.name),
                        notes: vec![format!(
                            "model {:?}, dt {} s, settings: {}",
                            base.torque_model,
                            base.integration.dt_s,
                            names.join(", ")
                        )],
                        runs: scenes
                            .iter()
                            .zip(&names)
                            .zip(&results)
                            .map(|((scene, label), result)| output::report::ReportRun {
                                label,
                                scene,
                                result,
                            })
                            .collect(),
                        measured_grf: measured.as_ref(),
                        summary_json: serde_json::to_value(&runs)?,
                        history: None,
                        extra_charts: Vec::new(),
                    },
                )?;
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&runs)?);
            } else {
                print!("{}", output::compare_table(&base, &runs));
            }
        }
        Command::Match { search, score } => {
            let sc = squatjump::load_scene(&search.scene.scene, &search.scene.overrides())?;
            let terms = if score.is_empty() {
                sc.match_score.clone()
            } else {
                score
                    .iter()
                    .map(|n| {
                        ScoreTerm::parse(n).ok_or_else(|| {
                            anyhow::anyhow!(
                                "--score: `{n}` is none of {}",
                                ScoreTerm::ALL.map(ScoreTerm::name).join(", ")
                            )
                        })
                    })
                    .collect::<anyhow::Result<Vec<_>>>()?
            };
            squatjump::search::check_targets(&sc, &terms)?;
            run_search(&sc, Goal::Match(terms), &search, false)?;
        }
        Command::Profile {
            scene,
            timings_from,
            profile,
            seed,
            threads,
            json,
        } => {
            let sc = squatjump::load_scene(&scene.scene, &scene.overrides())?;
            let text = std::fs::read_to_string(&timings_from)
                .map_err(|e| anyhow::anyhow!("{}: {e}", timings_from.display()))?;
            let saved = search::SavedResult::parse(&text)
                .map_err(|m| anyhow::anyhow!("{}: {m}", timings_from.display()))?;
            let goal = saved.goal()?;
            if let Goal::Match(terms) = &goal {
                search::check_targets(&sc, terms)?;
            }
            let vars = search::variables(&sc, &goal, saved.has_initial_activation());
            let best_x = saved.values(&vars)?;
            let best_score = search::score(&sc, &vars, &goal, &best_x);
            if best_score >= search::FAILURE_SCORE {
                return Err(RunFailed(format!(
                    "the timings of {} do not jump in this scene",
                    timings_from.display()
                ))
                .into());
            }
            let threads = threads
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            let p = run_profile(
                &sc,
                &vars,
                &goal,
                &best_x,
                best_score,
                &profile.options(seed, threads),
            )?;
            if json {
                let (profiled, fixed) = interval_maps(&p);
                let v = serde_json::json!({
                    "goal": goal_name(&goal),
                    "score_terms": goal_terms(&goal),
                    "best_variables": vars.iter().zip(&best_x).map(|(v, x)| (v.name.clone(), *x)).collect::<std::collections::BTreeMap<_, _>>(),
                    "best_score": best_score,
                    "intervals": profiled,
                    "intervals_others_fixed": fixed,
                    "profile": p,
                    "activation_clock": sc.activation.clock.name(),
                    "hold_s": sc.hold_s,
                });
                println!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                println!(
                    "{} — {} ({}), activation clock {}, hold {} s, score {:.4} at the given timings",
                    sc.name,
                    goal_name(&goal),
                    goal_terms(&goal).join(", "),
                    sc.activation.clock.name(),
                    sc.hold_s,
                    best_score
                );
                print!("{}", output::intervals_text(&p, &vars));
            }
        }
        Command::Optimize {
            search,
            initial_activation,
        } => {
            let sc = squatjump::load_scene(&search.scene.scene, &search.scene.overrides())?;
            run_search(&sc, Goal::Optimize, &search, initial_activation)?;
        }
        Command::Loads { search, loads } => {
            anyhow::ensure!(
                search.scene.load.is_none(),
                "--load does not apply to `loads`: give the loads with --loads"
            );
            anyhow::ensure!(
                search.write_scene.is_none(),
                "--write-scene does not apply to `loads`"
            );
            let sc = squatjump::load_scene(&search.scene.scene, &search.scene.overrides())?;
            let options = loads::LoadsOptions {
                search: search.options(0.2)?,
                checkpoints: search.checkpoint_dirs(),
            };
            let bar = progress((search.budget * loads.len()) as u64, "evaluations");
            let report = loads::run(&sc, &loads, &options, &|n| bar.set_position(n as u64))?;
            bar.finish_and_clear();
            let json = serde_json::to_string_pretty(&report)?;
            if let Some(path) = &search.out {
                output::write_atomic(path, json.as_bytes())?;
            }
            if search.json {
                println!("{json}");
                // The human report lists these; beside JSON they go to stderr.
                for m in &report.messages {
                    eprintln!("note: {m}");
                }
            } else {
                print!(
                    "{}",
                    output::predict::loads_text(&sc, &report, options.search.threads)
                );
            }
            if let Some(dir) = &search.report {
                loads_report(dir, &sc, &report)?;
            }
        }
        Command::OneRepMax {
            search,
            angle_tol_deg,
            height_tol_m,
            lift_ramp_s,
            lift_onset_s,
            start_kg,
            step_kg,
            resolution_kg,
            max_kg,
            end_s,
            csv,
        } => {
            let pair = |v: &[f64], flag: &str| -> anyhow::Result<[f64; 2]> {
                anyhow::ensure!(
                    v.len() == 2 && v.iter().all(|x| x.is_finite()) && 0.0 <= v[0] && v[0] < v[1],
                    "{flag}: give LO,HI in s with 0 <= LO < HI"
                );
                Ok([v[0], v[1]])
            };
            let bounds = squatjump::scene::SearchBounds {
                ramp_s: pair(&lift_ramp_s, "--lift-ramp-s")?,
                onset_s: pair(&lift_onset_s, "--lift-onset-s")?,
            };
            anyhow::ensure!(bounds.ramp_s[0] > 0.0, "--lift-ramp-s: ramps must be > 0");
            anyhow::ensure!(
                search.scene.load.is_none(),
                "--load does not apply to `one-rep-max`: see --start-kg"
            );
            anyhow::ensure!(
                angle_tol_deg >= 0.0 && height_tol_m >= 0.0,
                "--angle-tol-deg and --height-tol-m must be >= 0"
            );
            let mut overrides = vec![Override::Set(format!("integration.end_s={end_s:?}"))];
            overrides.extend(search.scene.overrides());
            let sc = squatjump::load_scene(&search.scene.scene, &overrides)?;
            let options = one_rep_max::OneRepMaxOptions {
                search: search.options(0.2)?,
                checkpoints: search.checkpoint_dirs(),
                standing: squatjump::rollout::Standing {
                    angle_tol_rad: angle_tol_deg.to_radians(),
                    height_tol_m,
                },
                bounds,
                start_kg,
                step_kg,
                resolution_kg,
                max_kg,
            };
            let bar = progress(search.budget as u64, "evaluations");
            let (report, lift) = one_rep_max::run(&sc, &options, &|load, n, best| {
                bar.set_position(n as u64);
                bar.set_message(format!("{load} kg, best {best:.3}"));
            })?;
            bar.finish_and_clear();
            let json = serde_json::to_string_pretty(&report)?;
            if let Some(path) = &search.out {
                output::write_atomic(path, json.as_bytes())?;
            }
            if let (Some(path), Some(lift)) = (&csv, &lift) {
                output::write_atomic(path, &output::record_csv(&lift.record)?)?;
            }
            if let (Some(path), Some(kg), Some(t)) =
                (&search.write_scene, report.one_rep_max_kg, &report.timings)
            {
                let mut loaded = predict::with_load(&sc, kg);
                loaded.search_bounds = options.bounds;
                let best = with_timings(&loaded, &Goal::Lift(options.standing), t)?;
                output::write_atomic(path, squatjump::scene::to_ron(&best)?.as_bytes())?;
            }
            if search.json {
                println!("{json}");
            } else {
                print!("{}", output::predict::one_rep_max_text(&sc, &report));
            }
            if csv.is_some() && lift.is_none() {
                eprintln!("note: no load was lifted, so no CSV was written");
            }
            if let Some(dir) = &search.report {
                one_rep_max_report(dir, &sc, &report, &options)?;
            }
        }
        Command::CompareModels(args) => cli::compare_models::compare_models_command(&args)?,
        Command::FitTorque(args) => cli_fit::fit_torque(&args)?,
        Command::Subject(args) => cli_fit::subject(&args)?,
        Command::Sweep(args) => cli::sweep::sweep(&args)?,
        Command::SweepMerge(args) => cli::sweep::sweep_merge(&args)?,
        Command::Run {
            scene,
            json,
            csv,
            sto,
            report,
        } => {
            let sc = squatjump::load_scene(&scene.scene, &scene.overrides())?;
            let measured = squatjump::scene::load_measured_grf(&sc)?;
            let model = Model::try_build(&sc).map_err(|e| Internal(e.to_string()))?;
            let result = if report.is_some() {
                squatjump::rollout::simulate_with_poses(&model, landing())
            } else {
                squatjump::simulate(&model, landing())
            };
            let summary = analysis::summarize_against(&result, measured.as_ref());
            if let Some(path) = csv {
                output::write_atomic(&path, &output::record_csv(&result.record)?)?;
                // FILE.json beside FILE.csv: the scene's settings and the summary.
                let mut sidecar = path.clone().into_os_string();
                sidecar.push(".json");
                output::write_atomic(
                    std::path::Path::new(&sidecar),
                    &output::run_settings_json(&sc, &summary)?,
                )?;
            }
            if let Some(path) = sto {
                output::write_atomic(&path, &output::sto::record_sto(&sc.name, &result.record))?;
            }
            if let Some(dir) = &report {
                output::report::write_report(
                    dir,
                    &output::report::Report {
                        title: format!("{} — run", sc.name),
                        notes: vec![format!(
                            "model {:?}, contact {}, dt {} s, hold {} s, outcome {}",
                            sc.torque_model,
                            sc.contact,
                            sc.integration.dt_s,
                            sc.hold_s,
                            summary.outcome.name()
                        )],
                        runs: vec![output::report::ReportRun {
                            label: "simulated",
                            scene: &sc,
                            result: &result,
                        }],
                        measured_grf: measured.as_ref(),
                        summary_json: serde_json::to_value(&summary)?,
                        history: None,
                        extra_charts: Vec::new(),
                    },
                )?;
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&summary)?);
            } else {
                print!(
                    "{}",
                    output::human_summary(&sc, &summary, &analysis::extras(&result))
                );
            }
            require_jump(&format!("the run of {}", sc.name), &summary)?;
        }
    }
    Ok(())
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
        Ok(Err(e)) => {
            eprintln!("error: {}", error_line(&e));
            ExitCode::from(exit_code(&e))
        }
        Err(_) => ExitCode::from(EXIT_INTERNAL),
    }
}
