//! Digital control with delay, against independent references: closed forms, fine-step
//! integration of the continuous plant, and long seeded simulations.

use rideheight_control::Mat;
use rideheight_control::delay::{DelayedCost, DelayedPlant, delay_aware_lqr, evaluate};
use rideheight_control::digital::{DelayAwareLqg, delay_aware_lqg};
use rideheight_control::sampled::{Policy, SampledOptions, SensedPlant, run_sampled};
use rideheight_equations::{RiccatiOptions, care, dlyap, eigenvalues, expm, van_loan_noise};

/// An unstable ground-effect chassis: heave and pitch of a 700 kg car with an aero negative
/// spring of 2e5 N/m acting 0.3 m ahead of the c.g.; actuators at 1.6 m ahead and 1.2 m
/// behind. States `[z, ż, θ, θ̇]`, inputs `[F_f, F_r]` (+F pushes the chassis down).
fn chassis() -> (Mat, Mat, Mat) {
    let (m2, inertia, ka, d, lf, lr) = (700.0, 800.0, 2.0e5, 0.3, 1.6, 1.2);
    let a = Mat::from_row_slice(
        4,
        4,
        &[
            0.0,
            1.0,
            0.0,
            0.0,
            ka / m2,
            0.0,
            -ka * d / m2,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            -ka * d / inertia,
            0.0,
            ka * d * d / inertia,
            0.0,
        ],
    );
    let b = Mat::from_row_slice(
        4,
        2,
        &[0.0, 0.0, -1.0 / m2, -1.0 / m2, 0.0, 0.0, -lf / inertia, lr / inertia],
    );
    // Outputs: c.p. displacement z − dθ and pitch θ.
    let c = Mat::from_row_slice(2, 4, &[1.0, 0.0, -d, 0.0, 0.0, 0.0, 1.0, 0.0]);
    (a, b, c)
}

fn weights(c: &Mat) -> (Mat, Mat) {
    (c.transpose() * c * 1e6, Mat::identity(2, 2))
}

fn rk4_step(a: &Mat, b: &Mat, q: &Mat, r: &Mat, x: &Mat, u: &Mat, dt: f64) -> (Mat, f64) {
    let f = |x: &Mat| a * x + b * u;
    let l = |x: &Mat| (x.transpose() * q * x)[(0, 0)] + (u.transpose() * r * u)[(0, 0)];
    let k1 = f(x);
    let x2 = x + &k1 * (dt / 2.0);
    let k2 = f(&x2);
    let x3 = x + &k2 * (dt / 2.0);
    let k3 = f(&x3);
    let x4 = x + &k3 * dt;
    let k4 = f(&x4);
    let cost = dt / 6.0 * (l(x) + 2.0 * l(&x2) + 2.0 * l(&x3) + l(&x4));
    (x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0), cost)
}

/// Fine-step integration of the continuous plant under `u_k = −K·[x_k; u_{k−1}]` sent `τ`
/// after each sample: the total cost over `[0, T]`.
fn integrated_cost(a: &Mat, b: &Mat, q: &Mat, r: &Mat, k: &Mat, h: f64, tau: f64, x0: &Mat, t_end: f64) -> f64 {
    let (n, m) = (a.nrows(), b.ncols());
    let sub = 40;
    let mut x = x0.clone();
    let mut u_prev = Mat::zeros(m, 1);
    let mut total = 0.0;
    let periods = (t_end / h).round() as usize;
    for _ in 0..periods {
        let mut z = Mat::zeros(n + m, 1);
        z.view_mut((0, 0), (n, 1)).copy_from(&x);
        z.view_mut((n, 0), (m, 1)).copy_from(&u_prev);
        let u = -(k * z);
        for (len, input) in [(tau, &u_prev), (h - tau, &u)] {
            if len <= 0.0 {
                continue;
            }
            let dt = len / sub as f64;
            for _ in 0..sub {
                let (nx, c) = rk4_step(a, b, q, r, &x, input, dt);
                x = nx;
                total += c;
            }
        }
        u_prev = u;
    }
    total
}

#[test]
fn the_delayed_sampling_matches_closed_forms_and_fine_integration() {
    let (a, b, _) = chassis();
    let (h, tau) = (0.004, 0.0013);
    let p = DelayedPlant::new(&a, &b, h, tau).unwrap();
    // The series Γ(t) = Σ_k A^k t^{k+1}/(k+1)!·B (A is singular here: the heave-pitch
    // combination that keeps the c.p. fixed feels no aero spring), summed to convergence.
    let gam = |t: f64| {
        let mut term = Mat::identity(4, 4) * t;
        let mut sum = term.clone();
        for k in 1..60 {
            term = &a * &term * (t / (k + 1) as f64);
            sum += &term;
        }
        sum * &b
    };
    let g0 = gam(h - tau);
    let g1 = expm(&(&a * (h - tau))).unwrap() * gam(tau);
    assert!((&p.gamma0 - &g0).norm() < 1e-12 * g0.norm(), "Γ0");
    assert!((&p.gamma1 - &g1).norm() < 1e-12 * g1.norm(), "Γ1");
    // Fine RK4 integration of one period with the input switching at τ.
    let x0 = Mat::from_column_slice(4, 1, &[0.004, -0.02, 0.003, 0.05]);
    let (u_prev, u) = (
        Mat::from_column_slice(2, 1, &[300.0, -150.0]),
        Mat::from_column_slice(2, 1, &[-80.0, 420.0]),
    );
    let zero = Mat::zeros(4, 4);
    let mut x = x0.clone();
    for (len, input) in [(tau, &u_prev), (h - tau, &u)] {
        let steps = 2000;
        for _ in 0..steps {
            x = rk4_step(&a, &b, &zero, &Mat::zeros(2, 2), &x, input, len / steps as f64).0;
        }
    }
    let want = &p.phi * &x0 + &p.gamma1 * &u_prev + &p.gamma0 * &u;
    assert!((&x - &want).norm() < 1e-12 * want.norm(), "{x} vs {want}");
}

#[test]
fn delay_aware_designs_are_stable_and_their_costs_match_fine_integration() {
    let (a, b, c) = chassis();
    let (q, r) = weights(&c);
    let f = care(&a, &b, &q, &r, None, &RiccatiOptions::default()).unwrap();
    let x0 = [0.0, 0.0, 0.01, 0.0];
    let x0m = Mat::from_column_slice(4, 1, &x0);
    let j_cont = (x0m.transpose() * &f.x * &x0m)[(0, 0)];
    for (h, frac) in [(0.002, 0.0), (0.005, 0.5), (0.01, 1.0), (0.02, 0.3)] {
        let tau = h * frac;
        let reg = delay_aware_lqr(&a, &b, &q, &r, h, tau).unwrap();
        let acl = reg.plant.closed_loop(&reg.riccati.k);
        for e in eigenvalues(&acl).unwrap() {
            assert!(e.0.hypot(e.1) < 1.0, "h = {h}, τ/h = {frac}: |λ| = {}", e.0.hypot(e.1));
        }
        let ev = evaluate(&reg.plant, &reg.cost, &reg.riccati.k, &x0).unwrap();
        let j = ev.cost.unwrap();
        let fine = integrated_cost(&a, &b, &q, &r, &reg.riccati.k, h, tau, &x0m, 6.0);
        assert!((j - fine).abs() < 1e-7 * fine, "h = {h}, τ/h = {frac}: {j} vs {fine}");
        // No sampled, delayed policy beats the continuous optimum.
        assert!(j >= j_cont * (1.0 - 1e-9), "{j} < {j_cont}");
        // The naive design (continuous gain at the samples) costs at least as much, when stable.
        let naive = reg.plant.naive_gain(&f.k);
        let ev_n = evaluate(&reg.plant, &reg.cost, &naive, &x0).unwrap();
        if let Some(jn) = ev_n.cost {
            assert!(jn >= j * (1.0 - 1e-9), "naive {jn} < aware {j}");
            let fine_n = integrated_cost(&a, &b, &q, &r, &naive, h, tau, &x0m, 6.0);
            assert!((jn - fine_n).abs() < 1e-7 * fine_n, "naive: {jn} vs {fine_n}");
        }
    }
}

#[test]
fn the_naive_design_fails_where_the_delay_aware_one_holds() {
    // At 33 Hz with a full sample of delay the continuous gain loses the car; the DARE gain
    // does not.
    let (a, b, c) = chassis();
    let (q, r) = weights(&c);
    let f = care(&a, &b, &q, &r, None, &RiccatiOptions::default()).unwrap();
    let reg = delay_aware_lqr(&a, &b, &q, &r, 0.03, 0.03).unwrap();
    let naive = evaluate(
        &reg.plant,
        &reg.cost,
        &reg.plant.naive_gain(&f.k),
        &[0.0, 0.0, 0.01, 0.0],
    )
    .unwrap();
    let aware = evaluate(&reg.plant, &reg.cost, &reg.riccati.k, &[0.0, 0.0, 0.01, 0.0]).unwrap();
    assert!(naive.spectral_radius > 1.0, "naive ρ = {}", naive.spectral_radius);
    assert!(naive.cost.is_none());
    assert!(aware.spectral_radius < 1.0 && aware.cost.is_some());
}

/// Batch means: the mean of `v` and its standard error from `batches` batches.
fn batch_mean(v: &[f64], batches: usize) -> (f64, f64) {
    let per = v.len() / batches;
    let means: Vec<f64> = (0..batches)
        .map(|b| v[b * per..(b + 1) * per].iter().sum::<f64>() / per as f64)
        .collect();
    let mean = means.iter().sum::<f64>() / batches as f64;
    let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (batches - 1) as f64;
    (mean, (var / batches as f64).sqrt())
}

#[test]
fn the_lyapunov_cost_matches_a_long_seeded_simulation() {
    // White force disturbances at both axles; the delay-aware full-state design.
    let (a, b, c) = chassis();
    let (q, r) = weights(&c);
    let (h, tau) = (0.005, 0.002);
    let reg = delay_aware_lqr(&a, &b, &q, &r, h, tau).unwrap();
    let gwg = &b * Mat::identity(2, 2) * 400.0 * b.transpose();
    let plant = SensedPlant {
        a: a.clone(),
        b: b.clone(),
        noise: Some(gwg.clone()),
        c: Mat::zeros(0, 4),
        d: Mat::zeros(0, 2),
        sigma: vec![],
    };
    let periods = 200_000;
    let run = run_sampled(
        &plant,
        Policy::StateFeedback(&reg.riccati.k),
        &SampledOptions {
            h,
            tau,
            periods,
            u_min: vec![-1e9; 2],
            u_max: vec![1e9; 2],
            seed: 7,
        },
        &[0.0; 4],
    )
    .unwrap();
    // Predicted mean stage cost: trace(W_cl·P_z), P_z = A_cl P_z A_clᵀ + W_z.
    let acl = reg.plant.closed_loop(&reg.riccati.k);
    let (_, wd) = van_loan_noise(&a, &gwg, h).unwrap();
    let mut wz = Mat::zeros(6, 6);
    wz.view_mut((0, 0), (4, 4)).copy_from(&wd);
    let pz = dlyap(&acl, &wz).unwrap().x;
    let wcl = reg.cost.closed_loop_weight(&reg.riccati.k);
    let predicted = (&wcl * &pz).trace();
    // Simulated stage costs ℓ(z_k, u_k), skipping the first 2000 periods.
    let stage: Vec<f64> = (2000..periods)
        .map(|k| {
            let mut z = Mat::zeros(6, 1);
            z.view_mut((0, 0), (4, 1)).copy_from(&run.x.column(k));
            if k > 0 {
                z.view_mut((4, 0), (2, 1)).copy_from(&run.u.column(k - 1));
            }
            (z.transpose() * &wcl * &z)[(0, 0)]
        })
        .collect();
    let (mean, se) = batch_mean(&stage, 40);
    assert!(
        (mean - predicted).abs() < 4.0 * se,
        "simulated {mean} ± {se}, predicted {predicted}"
    );
    assert!(se < 0.05 * predicted, "too noisy to judge: {se} vs {predicted}");
    // And the state variances at the samples (batch means again: the slow pitch mode makes
    // neighbouring samples strongly correlated).
    for i in 0..4 {
        let sq: Vec<f64> = (2000..periods).map(|k| run.x[(i, k)].powi(2)).collect();
        let (v, se) = batch_mean(&sq, 40);
        assert!(
            (v - pz[(i, i)]).abs() < 4.0 * se,
            "state {i}: {v} ± {se} vs {}",
            pz[(i, i)]
        );
        assert!(se < 0.1 * pz[(i, i)], "state {i}: too noisy to judge");
    }
}

#[test]
fn the_kalman_filter_innovations_are_white() {
    // Lasers front and rear and a pitch gyro, with the delay-aware LQG in the loop.
    let (a, b, c) = chassis();
    let (q, r) = weights(&c);
    let (h, tau) = (0.002, 0.0005);
    let cs = Mat::from_row_slice(3, 4, &[1.0, 0.0, 1.6, 0.0, 1.0, 0.0, -1.2, 0.0, 0.0, 0.0, 0.0, 1.0]);
    let ds = Mat::zeros(3, 2);
    let sigma = vec![2e-4, 2e-4, 2e-3];
    let v = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_iterator(
        3,
        sigma.iter().map(|s| s * s),
    ));
    let gwg = &b * Mat::identity(2, 2) * 400.0 * b.transpose();
    let DelayAwareLqg { design, kalman: kf, .. } =
        delay_aware_lqg(&a, &b, &cs, &ds, (&q, &r), &gwg, &v, h, tau).unwrap();
    let plant = SensedPlant {
        a,
        b,
        noise: Some(gwg),
        c: cs,
        d: ds,
        sigma,
    };
    let periods = 100_000;
    let run = run_sampled(
        &plant,
        Policy::Lqg(&design),
        &SampledOptions {
            h,
            tau,
            periods,
            u_min: vec![-1e9; 2],
            u_max: vec![1e9; 2],
            seed: 11,
        },
        &[0.0; 4],
    )
    .unwrap();
    let skip = 1000;
    let nn = (periods - skip) as f64;
    let s_pred = &design.c * &kf.p * design.c.transpose() + &v;
    for i in 0..3 {
        let e: Vec<f64> = (skip..periods).map(|k| run.innovations[(i, k)]).collect();
        let mean = e.iter().sum::<f64>() / nn;
        let var = e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / nn;
        // Variance as predicted (χ² with ~1e5 degrees of freedom: ±1.5 % is > 3 sigma).
        assert!(
            (var / s_pred[(i, i)] - 1.0).abs() < 0.03,
            "sensor {i}: {var} vs {}",
            s_pred[(i, i)]
        );
        // Autocorrelations at lags 1..20 inside ±4/√N.
        for lag in 1..=20 {
            let rho = (0..e.len() - lag)
                .map(|k| (e[k] - mean) * (e[k + lag] - mean))
                .sum::<f64>()
                / (nn * var);
            assert!(rho.abs() < 4.0 / nn.sqrt(), "sensor {i}, lag {lag}: ρ = {rho}");
        }
    }
    // A filter tuned on the wrong noise is not white: the same check can fail.
    let wrong = delay_aware_lqg(
        &plant.a,
        &plant.b,
        &plant.c,
        &plant.d,
        (&q, &r),
        &(&plant.noise.clone().unwrap() * 1e-4),
        &v,
        h,
        tau,
    )
    .unwrap()
    .design;
    let run = run_sampled(
        &plant,
        Policy::Lqg(&wrong),
        &SampledOptions {
            h,
            tau,
            periods: 20_000,
            u_min: vec![-1e9; 2],
            u_max: vec![1e9; 2],
            seed: 11,
        },
        &[0.0; 4],
    )
    .unwrap();
    let e: Vec<f64> = (skip..20_000).map(|k| run.innovations[(2, k)]).collect();
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    let var = e.iter().map(|x| (x - mean).powi(2)).sum::<f64>();
    let rho1 = (0..e.len() - 1).map(|k| (e[k] - mean) * (e[k + 1] - mean)).sum::<f64>() / var;
    assert!(
        rho1.abs() > 4.0 / (e.len() as f64).sqrt(),
        "mistuned filter looked white: {rho1}"
    );
}

#[test]
fn the_sampled_cost_of_a_zero_delay_plant_has_no_initial_segment() {
    let (a, b, c) = chassis();
    let (q, r) = weights(&c);
    let p = DelayedPlant::new(&a, &b, 0.01, 0.0).unwrap();
    let cost = DelayedCost::new(&a, &b, &q, &r, &p).unwrap();
    assert_eq!(cost.initial.norm(), 0.0);
    // With τ = 0 the window is the period and M = [I, 0]: Q_z's input block is zero.
    assert_eq!(cost.q.view((4, 4), (2, 2)).norm(), 0.0);
}

#[test]
fn continuous_lqr_loops_have_the_guaranteed_margins() {
    // Safonov & Athans (1977): each loop of an LQR with diagonal R has a phase margin of at
    // least 60°, an infinite upper gain margin and tolerates gain reductions to ½
    // (here checked on the sampled frequency grid, so the margin routine can fail them).
    use rideheight_control::margins::{margins, state_feedback_loop};
    let (a, b, c) = chassis();
    let (q, r) = weights(&c);
    let f = care(&a, &b, &q, &r, None, &RiccatiOptions::default()).unwrap();
    for i in 0..2 {
        let m = margins(&state_feedback_loop(&a, &b, &f.k, i), 1e-3, 1e4, 3000).unwrap();
        assert!(m.phase_deg >= 60.0 - 1e-6, "loop {i}: PM {}", m.phase_deg);
        assert!(m.gain_high.is_infinite(), "loop {i}: GM {}", m.gain_high);
        assert!(m.gain_low <= 0.5 + 1e-9, "loop {i}: lower GM {}", m.gain_low);
        assert!(m.gain_low > 0.0, "the open loop is unstable: some gain is needed");
        // |S| ≤ 1 (the return-difference inequality) gives |S − ½| ≤ 3/2: α ≥ 2/3.
        assert!(m.disk_alpha >= 2.0 / 3.0 - 1e-9, "loop {i}: disk α {}", m.disk_alpha);
    }
}

#[test]
fn lqg_gain_margins_agree_with_the_eigenvalues_of_the_scaled_loop() {
    use rideheight_control::margins::{DiscreteController, closed_loop, discrete_loop, margins};
    use rideheight_equations::spectral_radius;
    let (a, b, c) = chassis();
    let (q, r) = weights(&c);
    let (h, tau) = (0.004, 0.002);
    let cs = Mat::from_row_slice(3, 4, &[1.0, 0.0, 1.6, 0.0, 1.0, 0.0, -1.2, 0.0, 0.0, 0.0, 0.0, 1.0]);
    let v = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_vec(vec![
        4e-8, 4e-8, 4e-6,
    ]));
    let gwg = &b * 400.0 * b.transpose();
    let d = delay_aware_lqg(&a, &b, &cs, &Mat::zeros(3, 2), (&q, &r), &gwg, &v, h, tau)
        .unwrap()
        .design;
    let ctrl = DiscreteController::lqg(&d.phi, &d.gamma, &d.c, &d.k, &d.l);
    assert!(spectral_radius(&closed_loop(&d.phi, &d.gamma, &d.c, &ctrl)).unwrap() < 1.0);
    for i in 0..2 {
        let m = margins(&discrete_loop(&d.phi, &d.gamma, &d.c, &ctrl, i, h), 1e-2, 1e3, 4000).unwrap();
        let scaled = |k: f64| {
            let mut g = d.gamma.clone();
            g.column_mut(i).scale_mut(k);
            spectral_radius(&closed_loop(&d.phi, &g, &d.c, &ctrl)).unwrap()
        };
        assert!(m.gain_high.is_finite() && m.gain_low > 0.0, "{m:?}");
        assert!(
            scaled(m.gain_high * 0.99) < 1.0 && scaled(m.gain_high * 1.01) > 1.0,
            "upper {m:?}"
        );
        assert!(
            scaled(m.gain_low * 1.01) < 1.0 && scaled(m.gain_low * 0.99) > 1.0,
            "lower {m:?}"
        );
        assert!(m.phase_deg > 0.0 && m.delay > 0.0);
    }
}
