//! Runs the study once and prints the claims with their evidence: a quick look without the
//! CLI. Usage: `cargo run --release -p rideheight-study --example numbers [OUT_DIR]` (default:
//! a `rideheight-paper` folder in the system's temporary directory).
fn main() {
    let out = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("rideheight-paper"));
    let car = rideheight_vehicle::HalfCarParams::march_83c();
    let t = std::time::Instant::now();
    let s = rideheight_study::paper::run_study(&car, &Default::default(), &|_, _| {}).expect("the study runs");
    let dt = t.elapsed().as_secs_f64();
    let p = rideheight_study::report::write_study(&s, &out, dt).expect("the report is written");
    println!(
        "study {dt:.3} s, total {:.3} s -> {}",
        t.elapsed().as_secs_f64(),
        p.display()
    );
    for c in &s.claims {
        println!("[{}] {}: {}", if c.passed { "pass" } else { "FAIL" }, c.id, c.evidence);
    }
}
