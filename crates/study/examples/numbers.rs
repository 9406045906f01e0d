//! Runs the study once and prints the claims (a quick look without the CLI).
fn main() {
    let car = rideheight_vehicle::HalfCarParams::march_83c();
    let t = std::time::Instant::now();
    let s = rideheight_study::paper::run_study(&car, &Default::default(), &|_, _| {}).unwrap();
    let dt = t.elapsed().as_secs_f64();
    let p = rideheight_study::report::write_study(&s, std::path::Path::new("/tmp/paper-out"), dt).unwrap();
    println!(
        "study {dt:.3} s, total {:.3} s -> {}",
        t.elapsed().as_secs_f64(),
        p.display()
    );
    for c in &s.claims {
        println!("[{}] {}: {}", if c.passed { "pass" } else { "FAIL" }, c.id, c.evidence);
    }
}
