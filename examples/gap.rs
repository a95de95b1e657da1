//! Largest toe bend and toe-joint gap over whole rollouts of the shipped scenes.
use squatjump::*;
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let o: Vec<Override> = args.iter().map(|s| Override::Set(s.clone())).collect();
    for f in ["sj_bw", "sj_bw_model_a", "sj_25kg", "sj_50kg"] {
        let sc = load_scene(std::path::Path::new(&format!("scenes/{f}.ron")), &o).unwrap();
        let r = simulate(&Model::build(&sc), RolloutOptions::default());
        print!(
            "{f}: bend {:.0} gap {:.2}  ",
            r.constraint.toe_bend_rad.to_degrees(),
            r.constraint.toe_gap_m * 1e3
        );
    }
    println!();
}
