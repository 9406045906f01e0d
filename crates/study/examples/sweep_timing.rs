//! Times `sweep` (design + 10 s / 1 ms initial-pitch simulation + metrics per ρ) for
//! `bench/sweep_peers.py`. Prints JSON: seconds per ρ on one thread and on all threads.

use rideheight_study::sweep::{logspace, sweep};
use rideheight_vehicle::{HalfCarParams, model, road_filter};
use std::time::Instant;

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(200);
    let p = HalfCarParams::march_83c();
    let sys = model(&p);
    let ad = road_filter(&p);
    let rhos = logspace(1e0, 1e9, n);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let time = |pool: Option<&rayon::ThreadPool>| {
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            let r = match pool {
                Some(pl) => pl.install(|| {
                    sweep(
                        &sys,
                        &ad,
                        &rhos,
                        Some(rideheight_study::sweep::InitialPitch::PAPER),
                        &|| {},
                    )
                }),
                None => sweep(
                    &sys,
                    &ad,
                    &rhos,
                    Some(rideheight_study::sweep::InitialPitch::PAPER),
                    &|| {},
                ),
            };
            std::hint::black_box(r.unwrap());
            best = best.min(t.elapsed().as_secs_f64());
        }
        best / n as f64
    };
    let t1 = time(Some(&one));
    let tn = time(None);
    println!(
        "{{\"points\": {n}, \"per_rho_1_thread_s\": {t1}, \"per_rho_all_threads_s\": {tn}, \"threads\": {}}}",
        rayon::current_num_threads()
    );
}
