//! scratch
use rideheight_equations::*;
fn mat(v: &serde_json::Value) -> Mat {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()).collect();
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}
fn main() {
    let name = std::env::args().nth(1).unwrap();
    let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(format!("crates/equations/tests/data/carex/{name}.json")).unwrap()).unwrap();
    let (a, _b, q, _r) = (mat(&d["A"]), mat(&d["B"]), mat(&d["Q"]), mat(&d["R"]));
    let o = observability(&a, &q, None).unwrap();
    println!("{:.3e}", o.staircase.z);
}
