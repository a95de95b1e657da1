use squatjump::*;
use squatjump::rollout::Rollout;
use rapier2d_f64::prelude::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sc = load_scene(std::path::Path::new(&args[1]), &args[2..].iter().map(|s| Override::Set(s.clone())).collect::<Vec<_>>()).unwrap();
    let model = Model::build(&sc);
    let mut r = Rollout::new(&model, RolloutOptions::default());
    let h = model.handles.clone();
    let dt = model.params.dt;
    let mut ix = 0.0; let mut islot = 0.0; let mut igrf=0.0;
    let mut pv = 0.0;
    while r.step() {
        let w = &r.world;
        let mut fric = Vector::ZERO;
        for pair in w.narrow_phase.contact_pairs_with(h.ground_collider) {
            let sign = if pair.collider1 == h.ground_collider { 1.0 } else { -1.0 };
            for m in pair.solver_manifolds() {
                let n = m.data.normal;
                let t = Vector::new(-n.y, n.x);
                for p in &m.points { fric += (n * p.data.impulse + t * p.data.tangent_impulse.x) * sign; }
            }
        }
        let j = w.impulse_joints.get(h.toe_slot).unwrap();
        let imp = j.impulses;
        let s = r.record.last().unwrap();
        if r.toe_off_row().is_none() { ix += fric.x; islot += imp[0]; igrf += s.grf_x*dt; }
        let dp = 62.69*(s.com_v[0]-pv)/dt; pv = s.com_v[0];
        if r.steps % 40 == 0 { println!("   dP/dt {:.1} fric {:.1} slot1/sub {:.1} slot1/dt {:.1}", dp, fric.x/dt, imp[1]/(dt/4.0), imp[1]/dt); }
        if r.steps % 40 == 0 { println!("t {:.4} fric {:.2} {:.2} slot {:?} vx {:.3} ballx {:.4} tipx {:.4}", s.t, fric.x/dt, fric.y/dt, imp, s.com_v[0], w.bodies[h.toe[0]].translation().x, (w.bodies[h.toe[4]].position() * Vector::new(0.01,0.0)).x); }
    }
    println!("sum fric impulse x {ix}, sum slot imp {islot}, grf_x integral {igrf}, M vx at end {}", 62.69*r.record.last().unwrap().com_v[0]);
}
