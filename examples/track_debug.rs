use railvib::track::{self, CarConfig, DefectConfig, DefectSpec, TrackConfig, TrainConfig};
fn main() {
    let hvb = CarConfig::am96_unit().remove(1);
    let train = TrainConfig { units: 1, cars: vec![hvb], ..Default::default() };
    let t = TrackConfig { export_from: -5.0, export_to: 5.0, lead_in: 3.0, end_margin: 10.0, ..Default::default() };
    for d in [vec![], vec![DefectSpec::StepUp { x: 0.0, height: 0.005 }], vec![DefectSpec::StepDown { x: 0.0, height: 0.005 }], vec![DefectSpec::Gap { x: 0.0, length: 0.02 }]] {
        let out = track::run(&train, &t, &DefectConfig { list: d.clone() }, true).unwrap();
        let s = &out.summary;
        println!("{:?}: dt {:.2e} steps {} iters {} eerr {:.2e} static {:.0} max {:?} min {:?} lost {:?} wall {:.2}", d, s.time_step, s.steps, s.max_contact_iterations, s.contact_energy_error, out.contact.static_force[0], out.contact.max.iter().map(|x| (x/1e3).round()).collect::<Vec<_>>(), out.contact.min.iter().map(|x| (x/1e3).round()).collect::<Vec<_>>(), out.contact.time_without_contact, s.wall_seconds);
        let f = &out.contact.force[0];
        let (imax, fmax) = f.iter().enumerate().fold((0, 0.0), |a, (i, &v)| if v > a.1 { (i, v) } else { a });
        println!("  recorded max wheel0 {:.0} at t {:.4}; sum sleepers at mid {:.0}", fmax, out.contact.times[imax], out.sleeper_loads.force.iter().map(|s| s[s.len()/2]).sum::<f64>());
    }
}
