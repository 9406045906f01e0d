//! Times a 10 s non-linear simulation of the built-in ground-effect car for
//! `bench/aero_peers.py`: fourth-order Runge–Kutta at 1 ms on the analytic floor (its lag, the
//! springs, dampers, tyres, bump stops and actuator lag of the car), passive, from the trim at
//! `SPEED` (default 70 m/s: attached flow, no floor contact, a smooth right-hand side that an
//! adaptive peer integrates fairly) with 1 mm of heave added.
//!
//! `--dump FILE` writes what the peer needs as JSON: every parameter of the equations, the
//! initial state and rideheight's c.p. ride height at every millisecond. Otherwise `[REPS]`
//! (default 50): the median wall time of REPS runs after a warm-up, as JSON.

use rideheight_study::aero::porpoise::{kicked, simulate};
use rideheight_study::aero::trim::continue_to;
use rideheight_vehicle::aero::{AeroMap, GroundEffectCar};
use serde_json::json;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let speed: f64 = std::env::var("SPEED").ok().and_then(|s| s.parse().ok()).unwrap_or(70.0);
    let car = GroundEffectCar::ground_effect();
    let rest = rideheight_vehicle::aero::trim::trim(&car, 0.0, [0.0; 2], [0.0; 4]).expect("rest");
    let t = continue_to(&car, &rest, speed, [0.0; 2]).expect("trim");
    let x0 = kicked::<GroundEffectCar>(&t, 1e-3);
    let (h, n) = (1e-3, 10_000);
    if args.first().map(String::as_str) == Some("--dump") {
        let (_, _, hcp, fr) = simulate(&car, &t, None, &x0, t.flow, h, n);
        let AeroMap::Floor(f) = &car.map else {
            unreachable!("the built-in car has the analytic floor")
        };
        let p = &car.car;
        let v = json!({
            "speed": speed, "step": h, "steps": n,
            "car": {
                "m_f": p.m_f, "m_r": p.m_r, "m_2": p.m_2, "I": p.inertia, "l_f": p.l_f, "l_r": p.l_r,
                "p_f": p.p_f, "p_r": p.p_r, "k_f": p.k_f, "k_r": p.k_r, "c_tf": p.c_tf, "c_tr": p.c_tr,
                "k_sf": p.k_sf, "k_sr": p.k_sr, "c_sf": p.c_sf, "c_sr": p.c_sr,
                "stroke_limit": p.stroke_limit, "bump_stop_stiffness": p.bump_stop_stiffness.unwrap_or(10.0 * p.k_f),
                "actuator_bandwidth": p.actuator_bandwidth,
                "static_ride_height": car.static_ride_height, "air_density": car.air_density,
                "floor_contact_stiffness": car.floor_contact_stiffness, "floor_contact_damping": car.floor_contact_damping,
            },
            "floor": f,
            "x0": x0,
            "h_cp": hcp,
            "fractions": fr,
        });
        std::fs::write(&args[1], serde_json::to_string(&v).expect("json")).expect("write the dump");
        return;
    }
    let reps: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(50);
    let _ = simulate(&car, &t, None, &x0, t.flow, h, n);
    let mut times: Vec<f64> = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            let r = simulate(&car, &t, None, &x0, t.flow, h, n);
            std::hint::black_box(&r);
            t0.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    println!(
        "{}",
        json!({"median_s": times[reps / 2], "min_s": times[0], "reps": reps, "speed": speed})
    );
}
