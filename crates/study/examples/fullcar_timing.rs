//! Times the full car's design and stationary analysis for `bench/fullcar_peers.py`: the case
//! of the default `rideheight fullcar` (the built-in `march-83c-active-full`, ISO class C at the
//! car's speed, the rear on the front's tracks through Padé order 6, Bryson's rule on 2 mm
//! CPDP, 0.1 deg pitch, 0.1 deg roll and 1.5 kN per corner).
//!
//! `--dump FILE` writes what a peer needs to repeat the computation as JSON: the car's `A`, `B`,
//! `E`, `E_rate`, `C` and its signal names, the road's `A_r`, `G_r`, `W`, `R`, the
//! accelerations' pole, the weights `q` (per output) and `r` (per corner force), the stroke rows
//! and tyre stiffnesses that define the analysed quantities, and rideheight's own `F1`, `F2` and
//! RMS values (by name, in order) to check against.
//!
//! Otherwise, `[REPS] [ROUNDS]` (default 200, 1): after a warm-up, each of ROUNDS rounds times
//! REPS calls of `design` + `analyze` (the RMS values and the named closed-loop modes),
//! `design` + `stationary` (the RMS values only), `design` alone and `closed_loop_modes` alone,
//! and prints JSON with the per-round medians in seconds. With `CLOCK=cpu` in the environment the
//! calls are timed by this thread's CPU time (`clock_gettime(CLOCK_THREAD_CPUTIME_ID)`, the clock
//! of Python's `time.thread_time`; Linux) instead of the wall clock.

use rideheight_control::Weights;
use rideheight_study::fullcar::{analyze, closed_loop_modes, design, stationary, weights_by_name};
use rideheight_vehicle::four_tracks::FourTracks;
use rideheight_vehicle::fullcar::{self, FullCarParams};
use rideheight_vehicle::road::{DEFAULT_PADE_ORDER, IsoClass, RoadModel};
use rideheight_vehicle::units::{Dimension, parse_quantity};
use serde_json::{Value, json};
use std::time::Instant;

/// `struct timespec` on 64-bit Linux.
#[repr(C)]
struct Timespec {
    tv_sec: i64,
    tv_nsec: i64,
}

unsafe extern "C" {
    fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
}

/// This thread's CPU time in seconds (Linux `CLOCK_THREAD_CPUTIME_ID`).
fn thread_cpu_time() -> f64 {
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut ts = Timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Times one call of `f` by the wall clock or (`cpu`) this thread's CPU time.
fn time<T>(cpu: bool, f: impl FnOnce() -> T) -> f64 {
    let (t, c) = (Instant::now(), if cpu { thread_cpu_time() } else { 0.0 });
    std::hint::black_box(f());
    if cpu {
        thread_cpu_time() - c
    } else {
        t.elapsed().as_secs_f64()
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The case of the default `rideheight fullcar` (crates/cli/src/fullcar.rs).
fn case() -> (FullCarParams, FourTracks, Weights) {
    let car = FullCarParams::builtin("march-83c-active-full").expect("built-in car");
    let base = RoadModel::iso(IsoClass::parse("C").expect("class C"), car.speed, 0.01);
    let tau = car.wheelbase() / car.speed;
    let road = FourTracks::new(base, car.track[0], car.speed, Some((tau, DEFAULT_PADE_ORDER))).expect("road");
    let sys = fullcar::model(&car).expect("model");
    let acceptable = |text: &str, dim| {
        let x = parse_quantity(text, dim).expect("a quantity");
        1.0 / (x * x)
    };
    let q = [
        ("CPDP", acceptable("2 mm", Dimension::Length)),
        ("pitch", acceptable("0.1 deg", Dimension::Angle)),
        ("roll", acceptable("0.1 deg", Dimension::Angle)),
    ];
    let w = weights_by_name(&sys, &q, acceptable("1.5 kN", Dimension::Force)).expect("weights");
    (car, road, w)
}

fn mat(m: &rideheight_control::Mat) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| json!(m[(i, j)])).collect()))
            .collect(),
    )
}

fn dump(path: &str) {
    let (car, road, w) = case();
    let d = design(&car, &road, &w).expect("design");
    let an = analyze(&car, &d, &road).expect("analysis");
    let (sys, rd) = (&d.sys, road.dynamics());
    let names = |s: &[rideheight_control::Signal]| s.iter().map(|x| x.name.clone()).collect::<Vec<_>>();
    let (strokes, _) = fullcar::stroke_rows(&car);
    let out = json!({
        "car": car.name,
        "road": road.describe(),
        "A": mat(&sys.a), "B": mat(&sys.b), "E": mat(&sys.e), "E_rate": mat(&sys.e_rate), "C": mat(&sys.c),
        "states": names(&sys.states), "inputs": names(&sys.inputs),
        "disturbances": names(&sys.disturbances), "outputs": names(&sys.outputs),
        "A_r": mat(&rd.a), "G_r": mat(&rd.g), "W": mat(&rd.w), "R": mat(&rd.r),
        "accel_pole": car.accel_pole,
        "q": w.q, "r": w.r,
        "strokes": mat(&strokes), "k_t": car.k_t,
        "F1": mat(&d.regulator.f1), "F2": mat(&d.regulator.f2),
        "rms": an.quantities.iter().map(|q| json!([q.name, q.value])).collect::<Vec<_>>(),
        "modes": an.modes.len(),
    });
    std::fs::write(path, serde_json::to_string(&out).expect("json")).expect("write the dump");
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(i) = args.iter().position(|a| a == "--dump") {
        dump(args.get(i + 1).expect("--dump FILE"));
        return;
    }
    let reps: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(200);
    let rounds: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let cpu = std::env::var("CLOCK").is_ok_and(|c| c == "cpu");
    let (car, road, w) = case();
    let d0 = design(&car, &road, &w).expect("design");
    for _ in 0..20 {
        std::hint::black_box(analyze(&car, &design(&car, &road, &w).unwrap(), &road).unwrap());
    }
    let mut keys: Vec<(&str, Vec<f64>)> = ["design_analyze_s", "design_stationary_s", "design_s", "modes_s"]
        .into_iter()
        .map(|k| (k, Vec::new()))
        .collect();
    for _ in 0..rounds {
        let mut t = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
        for _ in 0..reps {
            t[0].push(time(cpu, || {
                analyze(&car, &design(&car, &road, &w).unwrap(), &road).unwrap()
            }));
            t[1].push(time(cpu, || {
                stationary(&car, &design(&car, &road, &w).unwrap(), &road).unwrap()
            }));
            t[2].push(time(cpu, || design(&car, &road, &w).unwrap()));
            t[3].push(time(cpu, || closed_loop_modes(&d0)));
        }
        for (k, ts) in keys.iter_mut().zip(t) {
            k.1.push(median(ts));
        }
    }
    let mut out = serde_json::Map::new();
    out.insert("reps".into(), json!(reps));
    out.insert("clock".into(), json!(if cpu { "cpu" } else { "wall" }));
    out.insert("states".into(), json!(d0.sys.n()));
    out.insert("road_states".into(), json!(d0.road_states));
    for (k, v) in keys {
        out.insert(k.into(), json!(v));
    }
    println!("{}", Value::Object(out));
}
