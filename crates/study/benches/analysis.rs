//! Criterion benchmarks of the study layer: the stationary analysis of one design (issue 4's
//! target: under 50 µs for 10–16 states), a 1000-design trade-off study (target: under 1 s
//! on 2 cores) and one sweep point (design + 10 s / 1 ms
//! initial-pitch simulation + metrics).

use criterion::{Criterion, criterion_group, criterion_main};
use rideheight_control::{Weights, design_lqr_feedforward};
use rideheight_study::analysis::analyze;
use rideheight_study::sweep::sweep;
use rideheight_vehicle::road::RoadModel;
use rideheight_vehicle::{HalfCarParams, model, road_filter};

fn bench(c: &mut Criterion) {
    let mut p = HalfCarParams::march_83c();
    p.k_sf = 10000.0 * 4.4482216152605 / 0.0254;
    p.k_sr = p.k_sf;
    p.c_sf = 5000.0;
    p.c_sr = 5000.0;
    p.ride_height = Some(0.02);
    let s = model(&p);
    let ad = road_filter(&p);
    let w = Weights::rho(1e6, 2, 2);
    let reg = design_lqr_feedforward(&s, &ad, &w).unwrap();
    // 16 states: the 10-state car with actuator lag, and a road whose rear track follows the
    // front through a 5th-order Padé delay (1 + 5 road states).
    let mut p16 = p.clone();
    p16.actuator_bandwidth = Some(2.0 * std::f64::consts::PI * 20.0);
    let s16 = model(&p16);
    let reg16 = design_lqr_feedforward(&s16, &ad, &w).unwrap();
    let road16 = RoadModel::paper(p16.road_pole, 0.01).with_rear_delay(p16.wheelbase() / p16.speed, 5);
    assert_eq!(s16.n() + 6, 16);
    c.bench_function("stationary_analysis_16_states", |b| {
        b.iter(|| analyze(&p16, &s16, &reg16, "bench", Some(&w), &road16).unwrap())
    });
    c.bench_function("stationary_analysis_10_states", |b| {
        b.iter(|| analyze(&p, &s, &reg, "bench", Some(&w), &RoadModel::paper(p.road_pole, 0.01)).unwrap())
    });
    let mut g = c.benchmark_group("tradeoff");
    g.sample_size(10);
    g.bench_function("tradeoff_1000_designs_with_analysis", |b| {
        b.iter(|| rideheight_study::tradeoff::tradeoff(&p, &s, &ad, 334, &RoadModel::paper(p.road_pole, 0.01)).unwrap())
    });
    g.finish();
    // Monte Carlo throughput on the 12-state model: 8 car states, 2 actuator-lag states and
    // 2 road-filter states, all updated every step with fresh noise.
    let mut lag = p.clone();
    lag.actuator_bandwidth = Some(2.0 * std::f64::consts::PI * 20.0);
    let sl = model(&lag);
    let regl = design_lqr_feedforward(&sl, &ad, &w).unwrap();
    let mut g = c.benchmark_group("monte_carlo");
    g.sample_size(10);
    g.throughput(criterion::Throughput::Elements(100_000));
    g.bench_function("steps_12_state_random_road", |b| {
        b.iter(|| {
            rideheight_study::scenario::run(
                &sl,
                &ad,
                &regl,
                &rideheight_study::scenario::Scenario::WhiteNoiseRoad { rms: 0.01, seed: 1 },
                100.0,
                1e-3,
            )
            .unwrap()
        })
    });
    // The step alone, streaming mean squares of three outputs (no trajectory stored).
    let road = RoadModel::paper(lag.road_pole, 0.01);
    let (az, gz, wz, _, _) = rideheight_study::analysis::closed_loop_with_road(&sl, &regl, &road).unwrap();
    let d = rideheight_control::Discretized::new(
        &az,
        &rideheight_control::Mat::zeros(12, 0),
        1e-3,
        Some(&(&gz * &wz * gz.transpose())),
    )
    .unwrap();
    let c3 = rideheight_control::Mat::from_fn(3, 12, |i, j| if j == [2, 6, 0][i] { 1.0 } else { 0.0 });
    g.bench_function("streaming_steps_12_state", |b| {
        b.iter(|| rideheight_control::sim::mean_squares(&d, &[0.0; 12], 0, 100_000, &c3, 1))
    });
    g.finish();
    let paper = HalfCarParams::march_83c();
    let sp = model(&paper);
    let adp = road_filter(&paper);
    c.bench_function("sweep_point_design_and_10s_simulation", |b| {
        b.iter(|| {
            sweep(
                &sp,
                &adp,
                &[1e6],
                Some(rideheight_study::sweep::InitialPitch::PAPER),
                &|| {},
            )
            .unwrap()
        })
    });
}

/// One embedded controller step (estimator update, saturated control law, time update) of
/// the sampled LQG with 0.5 ms delay at 1 kHz: the chassis design (lasers and gyro: 6
/// estimator states, 3 sensors) and the half-car design with every sensor (12 states, 9
/// sensors).
fn embedded(c: &mut Criterion) {
    use rideheight_controller::{Controller, Gains};
    use rideheight_study::digital::{LqgOptions, lqg_design};
    use rideheight_vehicle::sensors::parse_set;
    let p = HalfCarParams::march_83c();
    let d6 = lqg_design(&p, &LqgOptions::new(&p, parse_set("lasers,gyro").unwrap()))
        .unwrap()
        .design;
    let d12 = lqg_design(&p, &LqgOptions::new(&p, parse_set("all").unwrap()))
        .unwrap()
        .design;
    let g6: Gains<6, 2, 3> = rideheight_study::export::to_gains(&d6, [-1e4; 2], [1e4; 2]);
    let g12: Gains<12, 2, 9> = rideheight_study::export::to_gains(&d12, [-1e4; 2], [1e4; 2]);
    let mut c6 = Controller::<f64, 6, 2, 3>::new(&g6);
    let mut c6f = Controller::<f32, 6, 2, 3>::new(&g6);
    let mut c12 = Controller::<f64, 12, 2, 9>::new(&g12);
    let mut c12f = Controller::<f32, 12, 2, 9>::new(&g12);
    let y3 = [1e-3, -2e-3, 1e-2];
    let y3f = [1e-3f32, -2e-3, 1e-2];
    let y9: [f64; 9] = std::array::from_fn(|i| 1e-3 * i as f64);
    let y9f: [f32; 9] = std::array::from_fn(|i| 1e-3 * i as f32);
    c.bench_function("embedded_step_chassis_f64", |b| {
        b.iter(|| c6.step(std::hint::black_box(&y3)))
    });
    c.bench_function("embedded_step_chassis_f32", |b| {
        b.iter(|| c6f.step(std::hint::black_box(&y3f)))
    });
    c.bench_function("embedded_step_halfcar_f64", |b| {
        b.iter(|| c12.step(std::hint::black_box(&y9)))
    });
    c.bench_function("embedded_step_halfcar_f32", |b| {
        b.iter(|| c12f.step(std::hint::black_box(&y9f)))
    });
    // The full car: 18 states (four corners, actuator lag) and the 4 held forces, 4 actuators,
    // 10 sensors (four lasers, pitch and roll gyros, four strokes).
    let d22 = full_car_lqg();
    let g22: Gains<22, 4, 10> = rideheight_study::export::to_gains(&d22, [-5e3; 4], [5e3; 4]);
    let mut c22 = Controller::<f64, 22, 4, 10>::new(&g22);
    let mut c22f = Controller::<f32, 22, 4, 10>::new(&g22);
    let y10: [f64; 10] = std::array::from_fn(|i| 1e-3 * i as f64);
    let y10f: [f32; 10] = std::array::from_fn(|i| 1e-3 * i as f32);
    c.bench_function("embedded_step_fullcar_f64", |b| {
        b.iter(|| c22.step(std::hint::black_box(&y10)))
    });
    c.bench_function("embedded_step_fullcar_f32", |b| {
        b.iter(|| c22f.step(std::hint::black_box(&y10f)))
    });
}

/// The active full car's sampled LQG at 1 kHz with 0.5 ms delay (Bryson: 2 mm, 0.1°, 0.1°,
/// 1.5 kN per corner).
fn full_car_lqg() -> rideheight_control::digital::SampledLqg {
    use rideheight_study::fullcar::{lqg, weights_by_name};
    use rideheight_vehicle::four_tracks::FourTracks;
    use rideheight_vehicle::fullcar::{FullCarParams, model};
    use rideheight_vehicle::road::{IsoClass, RoadModel};
    let car = FullCarParams::builtin("march-83c-active-full").unwrap();
    let road = FourTracks::new(
        RoadModel::iso(IsoClass::A, car.speed, 0.01),
        car.track[0],
        car.speed,
        None,
    )
    .unwrap();
    let deg = std::f64::consts::PI / 180.0;
    let q = [
        ("CPDP", 2.5e5),
        ("pitch", 1.0 / (0.1 * deg).powi(2)),
        ("roll", 1.0 / (0.1 * deg).powi(2)),
    ];
    let w = weights_by_name(&model(&car).unwrap(), &q, 1.0 / 1500f64.powi(2)).unwrap();
    lqg(&car, &road, &w, 1e-3, 0.5e-3).unwrap().design
}

criterion_group!(benches, bench, embedded);
criterion_main!(benches);
