//! The aero platform's vehicle layer against independent references: the paper's A matrix,
//! closed-form trims, central differences of the non-linear model, file errors.

use rideheight_control::Mat;
use rideheight_vehicle::aero::GroundEffectCar;
use rideheight_vehicle::aero::dynamics::Dynamics;
use rideheight_vehicle::aero::grid::GridMap;
use rideheight_vehicle::aero::linear::LinearMap;
use rideheight_vehicle::aero::linearise::{linearise, static_stiffness};
use rideheight_vehicle::aero::map::{AeroMap, AeroReference, FlowState};
use rideheight_vehicle::aero::trim::{positions, trim};
use rideheight_vehicle::{HalfCarParams, halfcar};

fn max_rel(a: &Mat, b: &Mat) -> f64 {
    let scale = b.amax();
    (a - b).amax() / scale
}

/// The paper's k_a as a linear map gives today's A matrix, B, E and C to 1e-12 (relative to
/// the largest entry; each entry also to 1e-12 of its own size where it is not zero).
#[test]
fn the_linear_map_reproduces_the_papers_matrices() {
    for p in [HalfCarParams::march_83c(), HalfCarParams::march_83c_active()] {
        let car = GroundEffectCar::paper_linear(&p);
        let t = trim(&car, p.speed, [0.0; 2], [0.0; 4]).unwrap();
        let lin = linearise(&car, &t, true);
        let today = halfcar::model(&p);
        assert_eq!(lin.sys.n(), today.n());
        assert!(
            max_rel(&lin.sys.a, &today.a) < 1e-12,
            "{}",
            max_rel(&lin.sys.a, &today.a)
        );
        for i in 0..today.n() {
            for j in 0..today.n() {
                let (x, y) = (lin.sys.a[(i, j)], today.a[(i, j)]);
                assert!((x - y).abs() <= 1e-12 * y.abs().max(1e-300), "A[{i},{j}] {x} vs {y}");
            }
        }
        assert_eq!(lin.sys.b, today.b);
        assert_eq!(lin.sys.e, today.e);
        assert_eq!(lin.sys.c, today.c);
        // Symmetric rank one: K = −k_a·g·gᵀ.
        let k = lin.stiffness;
        assert!((k[0][1] - k[1][0]).abs() <= 1e-15 * k[0][1].abs());
        let det = k[0][0] * k[1][1] - k[0][1] * k[1][0];
        assert!(det.abs() <= 1e-14 * k[0][0].abs() * k[1][1].abs());
        let l = p.p_f + p.p_r;
        assert!((k[0][0] + k[0][1] + k[1][0] + k[1][1] + p.k_a).abs() < 1e-12 * p.k_a);
        assert!((k[0][0] + p.k_a * (p.p_r / l).powi(2)).abs() < 1e-12 * p.k_a);
    }
}

fn sampled_grid(m: &AeroMap, hf: &[f64], hr: &[f64]) -> GridMap {
    let mut f = Vec::new();
    let mut r = Vec::new();
    for &a in hf {
        for &b in hr {
            let s = m.sample([a, b], m.reference().speed, m.reference().density, FlowState::Attached);
            f.push(s.force[0]);
            r.push(s.force[1]);
        }
    }
    GridMap::new(hf.to_vec(), hr.to_vec(), f, r, m.reference()).unwrap()
}

/// A grid sampled from the linear map, non-uniform, gives the same model (the bicubic
/// Hermite interpolant with PCHIP slopes reproduces a linear function).
#[test]
fn a_grid_of_the_linear_map_is_the_linear_map() {
    let p = HalfCarParams::march_83c_active();
    let mut car = GroundEffectCar::paper_linear(&p);
    if let AeroMap::Linear(m) = &mut car.map {
        m.d_0 = 4000.0;
    }
    let hf = [0.0, 0.01, 0.02, 0.027, 0.04, 0.06, 0.1];
    let hr = [0.0, 0.015, 0.03, 0.05, 0.08];
    let grid = GroundEffectCar {
        map: AeroMap::Grid(sampled_grid(&car.map, &hf, &hr)),
        ..car.clone()
    };
    for v in [30.0, 60.0, 89.408] {
        let a = trim(&car, v, [0.0; 2], [0.0; 4]).unwrap();
        let b = trim(&grid, v, [0.0; 2], [0.0; 4]).unwrap();
        for i in 0..2 {
            assert!((a.ride_height[i] - b.ride_height[i]).abs() < 1e-12, "{a:?} {b:?}");
            assert!((a.downforce[i] - b.downforce[i]).abs() < 1e-9 * a.downforce[i].abs().max(1.0));
        }
        let la = linearise(&car, &a, true);
        let lb = linearise(&grid, &b, true);
        assert!(max_rel(&lb.sys.a, &la.sys.a) < 1e-12);
    }
}

/// Trim against the closed form of a linear map on linear springs in series with the tyres:
/// heave `−k_f'·y_f − k_r'·y_r − D = 0`, pitch `−l_f·k_f'·y_f + l_r·k_r'·y_r + d·D = 0`,
/// `y_f = z + l_f·θ`, `y_r = z − l_r·θ`, `D = σ·(D_0 − k_a·(z − d·θ))`, `σ = (V/V_ref)²`.
#[test]
fn trim_of_a_linear_map_on_linear_springs_is_the_closed_form() {
    let p = HalfCarParams::march_83c_active();
    let mut car = GroundEffectCar::paper_linear(&p);
    let d0 = 6000.0;
    if let AeroMap::Linear(m) = &mut car.map {
        m.d_0 = d0;
    }
    let series = |k_s: f64, k_t: f64| k_s * k_t / (k_s + k_t);
    let (kf, kr) = (series(p.k_sf, p.k_f), series(p.k_sr, p.k_r));
    let d = p.p_f - p.l_f;
    let mut start = [0.0; 4];
    for v in [20.0, 50.0, 80.0, 95.0] {
        let s = (v / p.speed).powi(2);
        // Unknowns (z, θ): a·[z, θ] = rhs.
        let a11 = -kf - kr + s * p.k_a;
        let a12 = -kf * p.l_f + kr * p.l_r - s * p.k_a * d;
        let a21 = -p.l_f * kf + p.l_r * kr - d * s * p.k_a;
        let a22 = -p.l_f * p.l_f * kf - p.l_r * p.l_r * kr + d * d * s * p.k_a;
        let (b1, b2) = (s * d0, -d * s * d0);
        let det = a11 * a22 - a12 * a21;
        let z = (b1 * a22 - a12 * b2) / det;
        let th = (a11 * b2 - a21 * b1) / det;
        let t = trim(&car, v, [0.0; 2], start).unwrap();
        start = positions(&t);
        assert!((t.x[2] - z).abs() < 1e-12, "z {} vs {z}", t.x[2]);
        assert!((t.x[6] - th).abs() < 1e-12, "θ {} vs {th}", t.x[6]);
    }
}

/// Divergence where `det K_s = 0`: for the linear map on springs in series with the tyres,
/// `K_s(σ) = K_0 − σ·k_a·c·cᵀ` on `(z, θ)` with `c = (1, −d)`, so
/// `σ_div = 1/(k_a·cᵀK_0⁻¹c)`, `V_div = V_ref·√σ_div` (written here independently of the
/// code); the code's 4×4 static stiffness changes sign across it.
#[test]
fn static_stiffness_vanishes_at_the_closed_form_divergence_speed() {
    let mut p = HalfCarParams::march_83c_active();
    p.k_sf = 2.0e5;
    p.k_sr = 2.0e5;
    let car = GroundEffectCar::paper_linear(&p);
    let series = |k_s: f64, k_t: f64| k_s * k_t / (k_s + k_t);
    let (kf, kr) = (series(p.k_sf, p.k_f), series(p.k_sr, p.k_r));
    let d = p.p_f - p.l_f;
    let k0 = [
        [kf + kr, kf * p.l_f - kr * p.l_r],
        [kf * p.l_f - kr * p.l_r, kf * p.l_f * p.l_f + kr * p.l_r * p.l_r],
    ];
    let det0 = k0[0][0] * k0[1][1] - k0[0][1] * k0[1][0];
    let c = [1.0, -d];
    let ctkc = (c[0] * (k0[1][1] * c[0] - k0[0][1] * c[1]) + c[1] * (-k0[1][0] * c[0] + k0[0][0] * c[1])) / det0;
    let v_div = p.speed * (1.0 / (p.k_a * ctkc)).sqrt();
    let det_at = |v: f64| {
        let t = trim(&car, v, [0.0; 2], [0.0; 4]).unwrap();
        static_stiffness(&car, &t).determinant()
    };
    assert!(det_at(v_div * (1.0 - 1e-6)) > 0.0);
    assert!(det_at(v_div * (1.0 + 1e-6)) < 0.0);
}

/// The linear model against central differences of the non-linear equations at several
/// trims of the built-in floor (lag, non-symmetric stiffness, actuator lag).
#[test]
fn linearisation_matches_central_differences_of_the_nonlinear_model() {
    let car = GroundEffectCar::ground_effect();
    let mut start = [0.0; 4];
    let mut checked = 0;
    for v in [20.0, 40.0, 60.0, 75.0, 85.0] {
        let t = trim(&car, v, [0.0; 2], start).unwrap();
        start = positions(&t);
        if t.floor_contact {
            continue;
        }
        let lin = linearise(&car, &t, true);
        let dy = Dynamics::new(&car, v);
        let n = dy.layout.n;
        assert_eq!(n, lin.sys.n());
        let f = |x: &[f64], u: [f64; 2]| {
            let mut dx = vec![0.0; n];
            dy.rhs(x, u, [0.0; 2], [0.0; 2], t.flow, &mut dx);
            dx
        };
        let mut a_fd = Mat::zeros(n, n);
        for j in 0..n {
            let h = 1e-6 * t.x[j].abs().max(if j >= 8 { 1.0 } else { 1e-3 });
            let (mut xp, mut xm) = (t.x.clone(), t.x.clone());
            xp[j] += h;
            xm[j] -= h;
            let (fp, fm) = (f(&xp, [0.0; 2]), f(&xm, [0.0; 2]));
            for i in 0..n {
                a_fd[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        let err = max_rel(&a_fd, &lin.sys.a);
        assert!(err < 1e-7, "{v} m/s: {err:e}");
        let k = lin.stiffness;
        assert!(
            (k[0][1] - k[1][0]).abs() > 1e-3 * k[0][0].abs(),
            "the floor's stiffness is not symmetric: {k:?}"
        );
        checked += 1;
    }
    assert!(checked >= 3);
}

/// A 1 µm perturbation of the non-linear car from its trim follows the linear model: after
/// 0.2 s the two responses agree to a small multiple of the perturbation's relative size.
#[test]
fn a_small_perturbation_follows_the_linear_model() {
    let car = GroundEffectCar::ground_effect();
    let v = 50.0;
    let t = trim(&car, v, [0.0; 2], [0.0; 4]).unwrap();
    let lin = linearise(&car, &t, true);
    let dy = Dynamics::new(&car, v);
    let n = dy.layout.n;
    let h = 1e-5;
    let steps = 20_000;
    let rk4 = |x: &mut Vec<f64>, f: &dyn Fn(&[f64], &mut [f64])| {
        let mut k1 = vec![0.0; n];
        let mut k2 = vec![0.0; n];
        let mut k3 = vec![0.0; n];
        let mut k4 = vec![0.0; n];
        let add = |x: &[f64], k: &[f64], s: f64| x.iter().zip(k).map(|(a, b)| a + s * b).collect::<Vec<_>>();
        f(x, &mut k1);
        f(&add(x, &k1, h / 2.0), &mut k2);
        f(&add(x, &k2, h / 2.0), &mut k3);
        f(&add(x, &k3, h), &mut k4);
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    };
    let mut xn = t.x.clone();
    xn[2] += 1e-6;
    let mut dl = vec![0.0; n];
    dl[2] = 1e-6;
    let nl = |x: &[f64], dx: &mut [f64]| dy.rhs(x, [0.0; 2], [0.0; 2], [0.0; 2], t.flow, dx);
    let ln = |x: &[f64], dx: &mut [f64]| {
        let y = &lin.sys.a * Mat::from_column_slice(n, 1, x);
        dx.copy_from_slice(y.as_slice());
    };
    let mut peak: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        rk4(&mut xn, &nl);
        rk4(&mut dl, &ln);
        let dev = xn[2] - t.x[2];
        peak = peak.max(dl[2].abs());
        worst = worst.max((dev - dl[2]).abs());
    }
    assert!(worst < 1e-3 * peak, "linear {peak:e}, difference {worst:e}");
}

#[test]
fn map_files_name_what_is_wrong() {
    let head = "# reference_speed = 200 mph\nride_height_front (mm),ride_height_rear (mm),downforce_front (N),downforce_rear (N)\n";
    let ok = format!("{head}10,20,1,2\n10,30,1,2\n20,20,1,2\n20,30,1,2\n");
    let m = GridMap::from_csv(&ok).unwrap();
    assert_eq!(m.front.x(), &[0.01, 0.02]);
    assert!((m.reference.speed - 89.408).abs() < 1e-12);
    let rt = GridMap::from_csv(&m.to_csv()).unwrap();
    assert_eq!(rt.front.x(), m.front.x());
    let err = |t: &str| GridMap::from_csv(t).unwrap_err().to_string();
    let e = err(&format!("{head}10,20,1,2\n10,30,1,2\n20,20,1,2\n"));
    assert!(
        e.contains("no row for ride_height_front = 0.02 m, ride_height_rear = 0.03 m") && e.contains("gap"),
        "{e}"
    );
    let e = err(&format!("{head}10,20,NaN,2\n10,30,1,2\n20,20,1,2\n20,30,1,2\n"));
    assert!(e.contains("downforce_front") && e.contains("finite"), "{e}");
    let e = err(&format!("{head}-10,20,1,2\n-10,30,1,2\n20,20,1,2\n20,30,1,2\n"));
    assert!(e.contains("ride_height_front") && e.contains("-10"), "{e}");
    let e = err("ride_height_front (mm),ride_height_rear (mm),downforce_front (N),downforce_rear (N)\n10,20,1,2\n");
    assert!(e.contains("reference_speed"), "{e}");
    let e = err(
        "# reference_speed = 50 m/s\nride_height_front (furlong),ride_height_rear (mm),downforce_front (N),downforce_rear (N)\n",
    );
    assert!(e.contains("furlong"), "{e}");
    let e = GridMap::from_toml(
        "reference_speed = \"50 m/s\"\nride_height_front = [0.01, 0.03, 0.02]\nride_height_rear = [0.01, 0.02]\ndownforce_front = [[1,2],[1,2],[1,2]]\ndownforce_rear = [[1,2],[1,2],[1,2]]\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("ride_height_front[2]") && e.contains("strictly increasing"),
        "{e}"
    );
    let t = GridMap::from_toml(
        "reference_speed = \"50 m/s\"\nride_height_front = [\"10 mm\", \"20 mm\"]\nride_height_rear = [0.01, 0.02]\ndownforce_front = [[\"1 kN\",2],[1,2]]\ndownforce_rear = [[1,2],[1,2]]\n",
    )
    .unwrap();
    assert_eq!(t.front.node(0, 0), 1000.0);
}

/// The interpolant's stiffness is continuous across cell edges (C¹): its jump over ±ε at an
/// interior node is O(ε), not O(1).
#[test]
fn the_grid_stiffness_is_continuous_across_cells() {
    let floor = GroundEffectCar::ground_effect().map;
    let hf = [0.0, 0.008, 0.015, 0.02, 0.03, 0.045, 0.07];
    let hr = [0.0, 0.01, 0.025, 0.04, 0.06, 0.09];
    let g = sampled_grid(&floor, &hf, &hr);
    for eps in [1e-6, 1e-8] {
        let a = g.front.eval(0.02 - eps, 0.031);
        let b = g.front.eval(0.02 + eps, 0.031);
        assert!(
            (a.fx - b.fx).abs() < 1e3 * eps * a.fx.abs().max(1.0) / 1e-3,
            "{a:?} {b:?}"
        );
        let a = g.rear.eval(0.033, 0.025 - eps);
        let b = g.rear.eval(0.033, 0.025 + eps);
        assert!(
            (a.fy - b.fy).abs() < 1e3 * eps * a.fy.abs().max(1.0) / 1e-3,
            "{a:?} {b:?}"
        );
    }
    // Beyond the edge: continued linearly (stiffness constant, value continuous).
    let e = g.front.eval(0.07, 0.03);
    let o = g.front.eval(0.08, 0.03);
    assert!(o.outside && !e.outside);
    assert!((o.f - (e.f + e.fx * 0.01)).abs() < 1e-9 * e.f.abs());
}

#[test]
fn the_car_file_reads_the_aero_table() {
    let mut text = HalfCarParams::march_83c_active().to_toml_commented();
    text.push_str("\n[aero]\nstatic_ride_height_front = \"32 mm\"\nstatic_ride_height_rear = \"44 mm\"\nmap = \"floor\"\n[aero.floor]\nreference_speed = \"200 mph\"\npeak_downforce = \"15 kN\"\ncritical_height = \"25 mm\"\nfloor_length = \"3 m\"\ncp_shift = 0.5\n");
    let c = GroundEffectCar::from_toml(&text, None).unwrap();
    assert_eq!(c.static_ride_height, [0.032, 0.044]);
    let AeroMap::Floor(f) = &c.map else { panic!() };
    assert_eq!(f.peak_downforce, 15e3);
    let bad = text.replace("critical_height = \"25 mm\"", "critical_height = \"25 kg\"");
    let e = GroundEffectCar::from_toml(&bad, None).unwrap_err().to_string();
    assert!(e.contains("aero.floor.critical_height"), "{e}");
    let lin = text.replace("map = \"floor\"", "map = \"linear\"");
    let c = GroundEffectCar::from_toml(&lin, None).unwrap();
    assert!(matches!(c.map, AeroMap::Linear(LinearMap { .. })));
    let _ = AeroReference {
        speed: 1.0,
        density: 1.0,
    };
}

/// The simulation's force-only evaluation is the sampled force, on both flow branches.
#[test]
fn force_alone_is_the_sampled_force() {
    let car = GroundEffectCar::ground_effect();
    for flow in [FlowState::Attached, FlowState::Stalled] {
        for h in [[0.01, 0.02], [0.03, 0.05], [-0.001, 0.004]] {
            let a = car.map.force(h, 70.0, 1.2, flow);
            let b = car.map.sample(h, 70.0, 1.2, flow).force;
            for i in 0..2 {
                assert!((a[i] - b[i]).abs() <= 1e-12 * b[i].abs().max(1.0), "{a:?} {b:?}");
            }
        }
    }
}

/// With the ride height to the local track, the road enters the aero forces: the linear
/// model's road columns `E` against central differences of the non-linear equations in the
/// road heights, with and without lag; from the mean plane they stay the paper's (tyres only).
#[test]
fn the_local_track_model_matches_central_differences_in_the_road() {
    use rideheight_vehicle::aero::linearise::{RideHeightReference, linearise_with};
    let mut car = GroundEffectCar::ground_effect();
    for lagged in [true, false] {
        if let (false, AeroMap::Floor(f)) = (lagged, &mut car.map) {
            f.lag_factor = 0.0;
        }
        let t = trim(&car, 60.0, [0.0; 2], [0.0; 4]).unwrap();
        let lin = linearise_with(&car, &t, true, RideHeightReference::LocalTrack);
        let mean = linearise_with(&car, &t, true, RideHeightReference::MeanPlane);
        let mut dy = Dynamics::new(&car, 60.0);
        dy.local_track = true;
        let n = dy.layout.n;
        let mut e_fd = Mat::zeros(n, 2);
        for j in 0..2 {
            let h = 1e-7;
            let mut w = [0.0; 2];
            w[j] = h;
            let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
            dy.rhs(&t.x, [0.0; 2], w, [0.0; 2], t.flow, &mut fp);
            w[j] = -h;
            dy.rhs(&t.x, [0.0; 2], w, [0.0; 2], t.flow, &mut fm);
            for i in 0..n {
                e_fd[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        let err = (&e_fd - &lin.sys.e).amax() / lin.sys.e.amax();
        assert!(err < 1e-7, "lag {lagged}: {err:e}\n{e_fd}\n{}", lin.sys.e);
        // The aero part is what differs from the mean-plane model, on the chassis (or lag) rows.
        let diff = &lin.sys.e - &mean.sys.e;
        assert!(diff.amax() > 0.0);
        for r in [0usize, 1, 4, 5] {
            assert_eq!(diff.row(r).amax(), 0.0, "row {r}");
        }
        assert_eq!(lin.sys.a, mean.sys.a);
    }
}

/// The active car holding its ride heights at rest: the chassis does not move, each axle's
/// spring and tyre carry its downforce, so the actuator force is the closed form
/// `F_i = −D_i·(1 + k_s,i/k_t,i)` (tyre deflection `D_i/k_t`, the spring compressed by it);
/// a set point the force limit cannot hold is an error naming the force.
#[test]
fn holding_the_ride_heights_needs_the_closed_form_force() {
    use rideheight_vehicle::aero::trim::{held_start, trim_held};
    let mut car = GroundEffectCar::ground_effect();
    car.car.force_limit = [None; 2];
    let p = car.car.clone();
    let mut start = [0.0; 4];
    for v in [30.0, 60.0, 90.0] {
        let t = trim_held(&car, v, car.static_ride_height, start).unwrap();
        start = held_start(&t);
        for i in 0..2 {
            assert!((t.ride_height[i] - car.static_ride_height[i]).abs() < 1e-15);
        }
        let ratio = [1.0 + p.k_sf / p.k_f, 1.0 + p.k_sr / p.k_r];
        for i in 0..2 {
            let want = -t.downforce[i] * ratio[i];
            assert!(
                (t.actuator_force[i] - want).abs() < 1e-6 * want.abs(),
                "{v}: {:?} vs {want}",
                t.actuator_force
            );
        }
    }
    let limited = GroundEffectCar::ground_effect();
    let e = trim_held(&limited, 90.0, limited.static_ride_height, [0.0; 4])
        .unwrap_err()
        .to_string();
    assert!(e.contains("beyond its 5000 N limit"), "{e}");
}
