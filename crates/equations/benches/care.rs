//! Criterion benchmark of the CARE on seeded random systems (n = 4, 10, 30, 100, 200) and on
//! the paper's half-car at ρ = 1e6. The same systems are timed against scipy and
//! python-control by `bench/care_peers.py`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rideheight_equations::{Mat, RiccatiOptions, care};

/// Same generator as `examples/care_timing.rs`.
fn system(n: usize) -> (Mat, Mat, Mat, Mat) {
    let mut rng = ChaCha8Rng::seed_from_u64(1000 + n as u64);
    let m = (n / 4).max(1);
    let a = Mat::from_fn(n, n, |_, _| (rng.random::<f64>() * 2.0 - 1.0) / (n as f64).sqrt());
    let b = Mat::from_fn(n, m, |_, _| rng.random::<f64>() * 2.0 - 1.0);
    (a, b, Mat::identity(n, n), Mat::identity(m, m))
}

fn halfcar() -> (Mat, Mat, Mat, Mat) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/carex/paper_halfcar_rho1e+06.json"
    ))
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mat = |f: &str| {
        let r: Vec<Vec<f64>> = v[f]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
            .collect();
        Mat::from_fn(r.len(), r[0].len(), |i, j| r[i][j])
    };
    (mat("A"), mat("B"), mat("Q"), mat("R"))
}

fn bench(c: &mut Criterion) {
    let opts = RiccatiOptions::default();
    let mut g = c.benchmark_group("care");
    for n in [4usize, 10, 30, 100, 200] {
        let (a, b, q, r) = system(n);
        if n >= 100 {
            g.sample_size(10);
        }
        g.bench_with_input(BenchmarkId::new("random", n), &n, |bch, _| {
            bch.iter(|| care(&a, &b, &q, &r, None, &opts).unwrap())
        });
    }
    let (a, b, q, r) = halfcar();
    g.bench_function("halfcar_rho1e6", |bch| {
        bch.iter(|| care(&a, &b, &q, &r, None, &opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
