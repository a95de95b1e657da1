//! The simulated jump measured as the lab measured the athlete (docs/model.md §10.2,
//! `src/analysis/measured.rs`): sampled at the simulation's own rate and unfiltered it is the
//! raw record; the lab's setting adds measured values beside the raw ones and changes none of
//! them; an impossible setting is refused by name.

use crate::common;

use common::*;
use squatjump::analysis::{summarize, summarize_measured, Measured};
use squatjump::scene::{Measurement, Sampling};

/// Sampled at 1 / dt with no filter, the measured toe-off angles are the take-off state's
/// (the last frame falls on toe-off), and the measured peaks are the raw peaks to within the
/// change of one step (frames fall between rows and are interpolated linearly), never above.
#[test]
fn sampled_at_the_simulation_rate_unfiltered_the_measurement_is_the_record() {
    for contact in ["rigid", "hunt-crossley"] {
        let sc = scene("sj_bw.ron", &[squatjump::Override::Contact(contact.into())]);
        let rate = 1.0 / sc.integration.dt_s;
        let raw_only = Sampling {
            rate_hz: rate,
            cutoff_hz: None,
            order: 2,
        };
        let m = Measurement {
            kinematics: raw_only,
            force: raw_only,
        };
        let res = run(&sc);
        let raw = summarize(&res);
        let Measured::On(Some(lab)) = summarize_measured(&res, Some(&m)).measured_as else {
            panic!("{contact}: a jump is measured");
        };
        let a = raw.angles_toe_off_rad.unwrap();
        let la = lab.angles_toe_off_rad;
        for (x, y) in [(a.hip, la.hip), (a.knee, la.knee), (a.ankle, la.ankle)] {
            assert!(
                (x - y).abs() < 1e-9,
                "{contact}: toe-off angle {y} vs raw {x}"
            );
        }
        let to = res.toe_off.unwrap();
        let rows = &res.record[..=to];
        let largest_step = |f: &dyn Fn(&squatjump::rollout::Sample) -> f64| {
            rows.windows(2)
                .map(|w| (f(&w[1]) - f(&w[0])).abs())
                .fold(0.0, f64::max)
        };
        let w = raw.peak_omega_rad_s.unwrap();
        let lw = lab.peak_omega_rad_s;
        for (j, (x, y)) in [(w.hip, lw.hip), (w.knee, lw.knee), (w.ankle, lw.ankle)]
            .into_iter()
            .enumerate()
        {
            let step = largest_step(&|s| s.omega[j]);
            assert!(
                y <= x + 1e-9 && y >= x - step,
                "{contact}: joint {j} peak ω {y} vs raw {x} (step {step})"
            );
        }
        let (g, lg) = (raw.peak_grf_n.unwrap(), lab.peak_grf_n);
        let step = largest_step(&|s| s.grf_y);
        assert!(
            lg <= g + 1e-9 && lg >= g - step,
            "{contact}: peak GRF {lg} vs raw {g} (step {step})"
        );
    }
}

/// `measurement=Some(())` is the athlete's lab: `run --json` gains `measured_as` and every
/// other key is as without it; the summary shows the lab's rows beside the raw ones and says
/// how they were measured.
#[test]
fn the_lab_measurement_adds_measured_values_beside_the_raw_ones() {
    let bw = scene_path("sj_bw.ron");
    let bw = bw.to_str().unwrap();
    let json = |more: &[&str]| -> serde_json::Value {
        let mut args = vec!["run", bw, "--contact", "hunt-crossley", "--json"];
        args.extend(more);
        let o = squatjump(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str(&stdout(&o)).unwrap()
    };
    let plain = json(&[]);
    let mut lab = json(&["--set", "measurement=Some(())"]);
    let measured = lab
        .as_object_mut()
        .unwrap()
        .remove("measured_as")
        .expect("measured_as");
    assert_eq!(plain, lab, "the raw values are unchanged");
    assert!(plain.get("measured_as").is_none());
    for k in ["hip", "knee", "ankle"] {
        let raw = plain["peak_omega_rad_s"][k].as_f64().unwrap();
        let m = measured["peak_omega_rad_s"][k].as_f64().unwrap();
        assert!(
            m.is_finite() && m > 0.0 && m != raw,
            "{k}: {m} vs raw {raw}"
        );
        assert!(measured["angles_toe_off_rad"][k].is_f64());
    }
    assert!(measured["peak_grf_n"].as_f64().unwrap() > 1000.0);
    let o = squatjump(&["run", bw, "--set", "measurement=Some(())"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for row in [
        "knee angle at toe-off (lab)",
        "peak vertical GRF (lab)",
        "peak ankle angular velocity (lab)",
    ] {
        assert!(text.contains(row), "{row}: {text}");
    }
    assert!(
        text.contains("kinematics at 120 Hz, low-passed at 6 Hz"),
        "{text}"
    );
}

/// A cut-off at or above half the sample rate, a rate above the simulation's and an order of
/// 0 are refused, naming the field (exit 2).
#[test]
fn an_impossible_measurement_is_refused_by_name() {
    let bw = scene_path("sj_bw.ron");
    for (set, field) in [
        (
            "measurement=Some((kinematics: (rate_hz: 120.0, cutoff_hz: Some(60.0), order: 2)))",
            "measurement.kinematics.cutoff_hz",
        ),
        (
            "measurement=Some((force: (rate_hz: 5000.0, cutoff_hz: None, order: 2)))",
            "measurement.force.rate_hz",
        ),
        (
            "measurement=Some((force: (rate_hz: 960.0, cutoff_hz: Some(10.0), order: 0)))",
            "measurement.force.order",
        ),
    ] {
        let o = squatjump(&["run", bw.to_str().unwrap(), "--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
        assert!(stderr(&o).contains(field), "{set}: {}", stderr(&o));
    }
}

/// With a `measurement`, a search's rollout runs on past toe-off only as far as the filter
/// needs, and scores what a run to landing measures: the search's score of the scene's own
/// timings equals the match score of the run's measured summary, bit for bit.
#[test]
fn a_search_scores_what_the_run_measures() {
    use squatjump::search::{self, Goal, ScoreTerm};
    let sc = scene(
        "sj_bw.ron",
        &[
            squatjump::Override::Contact("hunt-crossley".into()),
            squatjump::Override::Set("measurement=Some(())".into()),
        ],
    );
    let terms = vec![
        ScoreTerm::HipAngle,
        ScoreTerm::KneeAngle,
        ScoreTerm::AnkleAngle,
        ScoreTerm::PeakGrf,
    ];
    let goal = Goal::Match(terms.clone());
    let vars = search::variables(&sc, &goal, false);
    let x = search::current(&sc, &vars);
    let searched = search::score(&sc, &vars, &goal, &x);
    let res = run(&sc);
    let lab = summarize_measured(&res, sc.measurement.as_ref());
    assert!(matches!(lab.measured_as, Measured::On(Some(_))));
    let ran = search::match_score(&sc, &terms, &lab);
    assert_eq!(searched.to_bits(), ran.to_bits(), "{searched} vs {ran}");
    // And the measured angles are not the raw ones: the score differs without it.
    let raw = search::match_score(&sc, &terms, &summarize(&res));
    assert!((raw - ran).abs() > 1e-3, "raw {raw} vs measured {ran}");
}
