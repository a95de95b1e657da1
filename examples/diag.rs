use squatjump::*;
use squatjump::rollout::Rollout;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sc = load_scene(std::path::Path::new(&args[1]), &args[2..].iter().map(|s| Override::Set(s.clone())).collect::<Vec<_>>()).unwrap();
    let model = Model::build(&sc);
    let mut r = Rollout::new(&model, RolloutOptions::default());
    let mut last_bend = 0.0;
    while r.step() {
        let b = &r.world.bodies;
        let h = &model.handles;
        let mut maxb: f64 = 0.0;
        let mut prev = b[h.foot].rotation().angle();
        for t in &h.toe { let a = b[*t].rotation().angle(); maxb = maxb.max(squatjump::model::wrap_angle(a - prev).abs()); prev = a; }
        let s = r.record.last().unwrap();
        if (maxb - last_bend as f64).abs() > 0.2 || r.steps % 50 == 0 {
            println!("t {:.4} bend {:.1} grf {:.1} {:.1} vx {:.3}", s.t, maxb.to_degrees(), s.grf_x, s.grf_y, s.com_v[0]);
            last_bend = maxb;
        }
    }
}
