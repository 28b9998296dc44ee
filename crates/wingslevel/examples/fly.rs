//! Fly the paper's three plans with AOTC and RATC and print summary statistics.
use nalgebra::Vector3;
use wingslevel::autopilot::{Autopilot, AutopilotConfig};
use wingslevel::design::DesignSpec;
use wingslevel::guidance::plans::{Circle, FigureEight, Rectangle};
use wingslevel::guidance::{Follower, PathManager};
use wingslevel::sim::Simulator;
use wingslevel::wind::{GustIntensity, WindModel};
use wingslevel::{AircraftParams, Dynamics};

fn stats(v: &[f64]) -> (f64, f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt();
    (m, s, (m * m + s * s).sqrt())
}

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let mut spec = DesignSpec::default();
    if args.len() >= 2 {
        spec.roll.omega_n = args[0];
        spec.heading.omega_n = args[1];
    }
    if args.len() >= 3 {
        spec.heading.zeta = args[2];
    }
    let dynm = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    let plans = [
        ("fig8", FigureEight::default().plan().unwrap()),
        ("circle", Circle::default().plan().unwrap()),
        ("rect", Rectangle::default().plan().unwrap()),
    ];
    for (name, plan) in plans.iter() {
        for (apn, cfg) in [
            ("AOTC", AutopilotConfig::aotc()),
            ("RATC", AutopilotConfig::ratc()),
        ] {
            for windy in [false, true] {
                let ap = Autopilot::design(&dynm, 25.0, &spec, cfg).unwrap();
                let wind = if windy {
                    WindModel::from_table(
                        Vector3::new(0.0, 3.0, 0.0),
                        GustIntensity::Light,
                        150.0,
                        1,
                    )
                    .unwrap()
                } else {
                    WindModel::calm()
                };
                let mut sim = Simulator::new(
                    dynm.clone(),
                    ap,
                    PathManager::new(plan).unwrap(),
                    Follower::default(),
                    wind,
                    1,
                )
                .unwrap();
                match sim.run(600.0, true, 1) {
                    Ok((h, end)) => {
                        let phi: Vec<f64> = h.euler.chunks(3).map(|e| e[0].to_degrees()).collect();
                        let lat = &h.lateral_error;
                        let img: Vec<f64> = h
                            .euler
                            .chunks(3)
                            .zip(lat)
                            .map(|(e, l)| l - 450.0 * e[0].tan())
                            .collect();
                        let beta: Vec<f64> = h.beta.iter().map(|b| b.to_degrees()).collect();
                        let dr: Vec<f64> = h.inputs.chunks(4).map(|u| u[2].to_degrees()).collect();
                        let maxlat = lat.iter().fold(0.0f64, |a, b| a.max(b.abs()));
                        let (pm, ps, pr) = stats(&phi);
                        let (lm, ls, _) = stats(lat);
                        let (_, _, ir) = stats(&img);
                        let (bm, bs, _) = stats(&beta);
                        let drmax = dr.iter().fold(0.0f64, |a, b| a.max(b.abs()));
                        println!(
                            "{name:7}{apn} wind={windy:5} T={:6.1} {end:?} roll {pm:6.2}±{ps:5.2} rms {pr:5.2} | lat {lm:6.2}±{ls:5.2} max {maxlat:6.1} | img450 rms {ir:6.1} | beta {bm:6.2}±{bs:5.2} | drmax {drmax:5.1}",
                            h.t.last().unwrap()
                        );
                    }
                    Err(e) => println!("{name} {apn} wind={windy}: {e}"),
                }
            }
        }
    }
}
