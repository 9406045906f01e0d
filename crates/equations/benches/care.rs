//! Criterion benchmark of the CARE on seeded random systems (n = 4, 10, 30, 100, 200) and on
//! the paper's half-car at ρ = 1e6. The same systems are timed against scipy and
//! python-control by `bench/care_peers.py`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rideheight_equations::{RiccatiOptions, care};

#[path = "common/systems.rs"]
mod systems;
use systems::{halfcar, system};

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
