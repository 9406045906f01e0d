//! Runs one million embedded controller steps (f64) for instruction counting:
//! `valgrind --tool=callgrind target/release/examples/embedded_step [lasers,gyro|all]`, then
//! divide the count of `step` by 10⁶ (see README). The default design is the half-car LQG
//! with every sensor (12 estimator states, 2 actuators, 9 sensors); `lasers,gyro` gives the
//! chassis design (6 states, 3 sensors); `fullcar` the active full car's LQG (22 estimator
//! states, 4 actuators, 10 sensors: four lasers, pitch and roll gyros, four strokes).
use rideheight_controller::{Controller, Gains};
use rideheight_study::digital::{LqgOptions, lqg_design};
use rideheight_vehicle::HalfCarParams;
use rideheight_vehicle::sensors::parse_set;

fn main() {
    let set = std::env::args().nth(1).unwrap_or_else(|| "all".into());
    if set == "fullcar" {
        println!("{}", run_full());
        return;
    }
    let p = HalfCarParams::march_83c();
    let d = lqg_design(&p, &LqgOptions::new(&p, parse_set(&set).expect("sensor set")))
        .expect("design")
        .design;
    let acc = match (d.phi.nrows(), d.c.nrows()) {
        (12, 9) => run::<12, 9>(&d),
        (6, 3) => run::<6, 3>(&d),
        other => panic!("no example for sizes {other:?}"),
    };
    println!("{acc}");
}

fn run<const N: usize, const P: usize>(d: &rideheight_control::digital::SampledLqg) -> f64 {
    let g: Gains<N, 2, P> = rideheight_study::export::to_gains(d, [-1e4; 2], [1e4; 2]);
    let mut ctl = Controller::<f64, N, 2, P>::new(&g);
    let mut acc = 0.0;
    for k in 0..1_000_000u32 {
        let y: [f64; P] = std::array::from_fn(|i| 1e-3 * ((k as usize + i) % 7) as f64);
        let u = step(&mut ctl, &y);
        acc += u[0];
    }
    acc
}

#[inline(never)]
fn step<const N: usize, const P: usize>(c: &mut Controller<f64, N, 2, P>, y: &[f64; P]) -> [f64; 2] {
    c.step(y)
}

fn run_full() -> f64 {
    use rideheight_study::fullcar::{lqg, weights_by_name};
    use rideheight_vehicle::four_tracks::FourTracks;
    use rideheight_vehicle::fullcar::{FullCarParams, model};
    use rideheight_vehicle::road::{IsoClass, RoadModel};
    let car = FullCarParams::builtin("march-83c-active-full").expect("built-in");
    let road = FourTracks::new(
        RoadModel::iso(IsoClass::A, car.speed, 0.01),
        car.track[0],
        car.speed,
        None,
    )
    .expect("road");
    let deg = std::f64::consts::PI / 180.0;
    let q = [
        ("CPDP", 2.5e5),
        ("pitch", 1.0 / (0.1 * deg).powi(2)),
        ("roll", 1.0 / (0.1 * deg).powi(2)),
    ];
    let w = weights_by_name(&model(&car).expect("model"), &q, 1.0 / 1500f64.powi(2)).expect("weights");
    let d = lqg(&car, &road, &w, 1e-3, 0.5e-3).expect("design").design;
    let g: Gains<22, 4, 10> = rideheight_study::export::to_gains(&d, [-5e3; 4], [5e3; 4]);
    let mut ctl = Controller::<f64, 22, 4, 10>::new(&g);
    let mut acc = 0.0;
    for k in 0..1_000_000u32 {
        let y: [f64; 10] = std::array::from_fn(|i| 1e-3 * ((k as usize + i) % 7) as f64);
        let u = step_full(&mut ctl, &y);
        acc += u[0];
    }
    acc
}

#[inline(never)]
fn step_full(c: &mut Controller<f64, 22, 4, 10>, y: &[f64; 10]) -> [f64; 4] {
    c.step(y)
}
