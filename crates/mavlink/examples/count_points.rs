use escapefield_onboard::planner::PlannerKind;
use escapefield_sim::{run, Simulation, steps_per};
use escapefield_vehicle::VelocityCommand;
fn main() {
    let s = escapefield_scenario::load(std::path::Path::new("/work/main/scenarios/paper/exp1-shapes.toml")).unwrap();
    let log = run(&s, PlannerKind::Escape).unwrap();
    let mut sim = Simulation::new(&s);
    let every = steps_per(20.0);
    let mut row = 0;
    let mut stats = vec![];
    loop {
        if sim.scan_due() {
            let scan = sim.scan().unwrap();
            let n_az = scan.azimuth_count;
            let mut c = [0usize; 6];
            for (i, b) in scan.beams.iter().enumerate() {
                if !b.range_m.is_finite() { continue; }
                let p = scan.origin_m + b.dir_world * b.range_m;
                c[0] += 1;
                if p.z >= 0.3 {
                    c[1] += 1;
                    let (ring, az) = (i / n_az, i % n_az);
                    if az % 2 == 0 { c[2] += 1; }
                    if az % 2 == 0 && ring % 2 == 0 { c[3] += 1; }
                    if az % 3 == 0 && ring % 2 == 0 { c[4] += 1; }
                    if az % 4 == 0 && ring % 2 == 0 { c[5] += 1; }
                }
            }
            stats.push((sim.t_s(), c));
        }
        if sim.steps() % every == 0 { row = (sim.steps() / every) as usize; }
        if row >= log.rows.len() || sim.t_s() >= 50.0 { break; }
        let r = &log.rows[row];
        sim.step(&VelocityCommand { vel_mps: r.cmd_vel_mps, yaw_rad: Some(r.yaw_rad) });
    }
    let mut mx = [0usize; 6];
    let mut sum = [0usize; 6];
    for (t, c) in &stats { for k in 0..6 { mx[k] = mx[k].max(c[k]); sum[k] += c[k]; } if (*t * 10.0).round() as i64 % 50 == 0 { println!("{t:.1} {:?}", c); } }
    println!("max {:?}", mx);
    println!("mean {:?}", sum.map(|x| x / stats.len()));
}
