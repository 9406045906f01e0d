//! The passive quarter car on a white-noise road velocity: Lyapunov against closed forms.
//!
//! With road velocity `ż_r` white of intensity `W` (`E{ż_r(t)ż_r(s)} = W·δ(t − s)`), sprung mass
//! `m_s`, unsprung `m_u`, suspension `k_s`, `c_s`, undamped tyre `k_t`, the stationary mean
//! squares are (M. Gobbi and G. Mastinu, "Analytical description and optimization of the
//! dynamic behaviour of passively suspended road vehicles", J. Sound Vib. 245 (2001)
//! 457–481, with their road constant written as the intensity `W`):
//!
//! - suspension stroke `z_s − z_u`: `W·(m_s + m_u)/(2·c_s)`,
//! - body acceleration `z̈_s`: `(W/2)·(c_s·k_t/m_s² + k_s²·(m_s + m_u)/(c_s·m_s²))`.
//!
//! The road itself is integrated white noise (an undamped integrator): absolute heights have
//! no stationary variance, relative ones do, and the solver must tell them apart.

use rideheight_control::Mat;
use rideheight_control::stochastic::{Stationary, output_covariance};

fn quarter_car(ms: f64, mu: f64, ks: f64, cs: f64, kt: f64) -> (Mat, Mat) {
    // States: z_s, ż_s, z_u, ż_u, z_r; input: road velocity.
    #[rustfmt::skip]
    let a = Mat::from_row_slice(5, 5, &[
        0.0, 1.0, 0.0, 0.0, 0.0,
        -ks / ms, -cs / ms, ks / ms, cs / ms, 0.0,
        0.0, 0.0, 0.0, 1.0, 0.0,
        ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu, kt / mu,
        0.0, 0.0, 0.0, 0.0, 0.0,
    ]);
    let g = Mat::from_row_slice(5, 1, &[0.0, 0.0, 0.0, 0.0, 1.0]);
    (a, g)
}

#[test]
fn stroke_and_body_acceleration_closed_forms() {
    for &(ms, mu, ks, cs, kt, w) in &[
        (250.0, 35.0, 16_000.0, 1_000.0, 160_000.0, 1e-4),
        (400.0, 50.0, 30_000.0, 3_500.0, 250_000.0, 3e-3),
        (635.0, 22.6, 1.75e6, 5_000.0, 612_944.0, 2e-4),
    ] {
        let (a, g) = quarter_car(ms, mu, ks, cs, kt);
        let wm = Mat::from_element(1, 1, w);
        let stroke = Mat::from_row_slice(1, 5, &[1.0, 0.0, -1.0, 0.0, 0.0]);
        let accel = a.rows(1, 1).into_owned();
        let got_s = output_covariance(&a, &g, &wm, &stroke).unwrap().bounded().unwrap()[(0, 0)];
        let got_a = output_covariance(&a, &g, &wm, &accel).unwrap().bounded().unwrap()[(0, 0)];
        let want_s = w * (ms + mu) / (2.0 * cs);
        let want_a = 0.5 * w * (cs * kt / (ms * ms) + ks * ks * (ms + mu) / (cs * ms * ms));
        assert!((got_s / want_s - 1.0).abs() < 1e-10, "stroke {got_s:e} vs {want_s:e}");
        assert!(
            (got_a / want_a - 1.0).abs() < 1e-10,
            "acceleration {got_a:e} vs {want_a:e}"
        );
        // The absolute body height drifts with the road: unbounded, and said so.
        let height = Mat::from_row_slice(1, 5, &[1.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(matches!(
            output_covariance(&a, &g, &wm, &height).unwrap(),
            Stationary::Unbounded(_)
        ));
    }
}
