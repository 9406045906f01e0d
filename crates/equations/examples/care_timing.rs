//! Times `care` on benchmark systems, for `bench/care_peers.py`.
//!
//! `care_timing --write DIR` writes the seeded random systems (n = 4, 10, 30, 100, 200) and the
//! paper's half-car as JSON (fields A, B, Q, R as in the CAREX files) into DIR;
//! `care_timing FILE...` prints one JSON object `{file: median seconds}`.

use rideheight_equations::{Mat, RiccatiOptions, care};
use std::time::Instant;

#[path = "../benches/common/systems.rs"]
mod systems;
use systems::{from_json, system};

fn rows(m: &Mat) -> serde_json::Value {
    serde_json::Value::Array(
        (0..m.nrows())
            .map(|i| serde_json::Value::Array((0..m.ncols()).map(|j| serde_json::json!(m[(i, j)])).collect()))
            .collect(),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--write") {
        let dir = std::path::PathBuf::from(&args[1]);
        std::fs::create_dir_all(&dir).unwrap();
        for n in [4usize, 10, 30, 100, 200] {
            let (a, b, q, r) = system(n);
            let v = serde_json::json!({"name": format!("random_n{n}"), "A": rows(&a), "B": rows(&b), "Q": rows(&q), "R": rows(&r)});
            std::fs::write(dir.join(format!("random_n{n:03}.json")), v.to_string()).unwrap();
        }
        let hc = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/carex/paper_halfcar_rho1e+06.json"
        );
        std::fs::copy(hc, dir.join("halfcar_rho1e6.json")).unwrap();
        return;
    }
    let mut out = serde_json::Map::new();
    for f in &args {
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
        let (a, b, q, r) = from_json(&v);
        let opts = RiccatiOptions::default();
        let n = a.nrows();
        let reps = if n >= 100 {
            7
        } else if n >= 30 {
            50
        } else {
            500
        };
        let mut times = Vec::with_capacity(reps);
        for _ in 0..reps {
            let t = Instant::now();
            let s = care(&a, &b, &q, &r, None, &opts).unwrap();
            times.push(t.elapsed().as_secs_f64());
            std::hint::black_box(s);
        }
        times.sort_by(|x, y| x.partial_cmp(y).unwrap());
        out.insert(f.clone(), serde_json::json!(times[reps / 2]));
    }
    println!("{}", serde_json::Value::Object(out));
}
