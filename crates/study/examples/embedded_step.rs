//! Runs one million embedded controller steps (f64) for instruction counting:
//! `valgrind --tool=callgrind target/release/examples/embedded_step [lasers,gyro|all]`, then
//! divide the count of `step` by 10⁶ (see README). The default design is the half-car LQG
//! with every sensor (12 estimator states, 2 actuators, 9 sensors); `lasers,gyro` gives the
//! chassis design (6 states, 3 sensors).
use rideheight_controller::{Controller, Gains};
use rideheight_study::digital::{LqgOptions, lqg_design};
use rideheight_vehicle::HalfCarParams;
use rideheight_vehicle::sensors::parse_set;

fn main() {
    let set = std::env::args().nth(1).unwrap_or_else(|| "all".into());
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
