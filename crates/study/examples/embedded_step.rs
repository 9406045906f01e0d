//! Runs one million embedded controller steps (chassis LQG, f64) for instruction counting:
//! `valgrind --tool=callgrind target/release/examples/embedded_step`, then divide the count
//! of `Controller::step` by 10⁶ (see README).
use rideheight_controller::{Controller, Gains};

fn main() {
    let d =
        rideheight_study::digital::chassis_lqg(&rideheight_vehicle::HalfCarParams::march_83c(), &Default::default())
            .expect("design");
    let g: Gains<4, 2, 3> = rideheight_study::export::to_gains(&d, [-1e4; 2], [1e4; 2]);
    let mut ctl = Controller::<f64, 4, 2, 3>::new(&g);
    let mut acc = 0.0;
    for k in 0..1_000_000u32 {
        let y = [1e-3 * (k % 7) as f64, -2e-3, 1e-2];
        let u = step(&mut ctl, &y);
        acc += u[0];
    }
    println!("{acc}");
}

#[inline(never)]
fn step(c: &mut Controller<f64, 4, 2, 3>, y: &[f64; 3]) -> [f64; 2] {
    c.step(y)
}
