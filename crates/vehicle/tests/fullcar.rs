//! The full car against an independent derivation (Lagrange's equations from the energies,
//! written here separately), against the half-car when driven symmetrically, against the
//! closed-form static load transfer, and its refusals.

use rideheight_control::{Mat, Weights, design_lqr_feedforward};
use rideheight_vehicle::fullcar::{self, FullCarParams, RollGeometry};
use rideheight_vehicle::{HalfCarParams, model as half_model, road_filter};

/// A small deterministic generator (64-bit LCG, top bits) for random parameter sets.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[lo, hi]`.
    fn in_range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn random_car(g: &mut Lcg) -> FullCarParams {
    let l_f = g.in_range(1.0, 1.8);
    let l_r = g.in_range(0.8, 1.5);
    let p_f = g.in_range(0.5, 2.0);
    let corner = |g: &mut Lcg, lo: f64, hi: f64| {
        [
            g.in_range(lo, hi),
            g.in_range(lo, hi),
            g.in_range(lo, hi),
            g.in_range(lo, hi),
        ]
    };
    FullCarParams {
        name: "random".into(),
        speed: 80.0,
        m_s: g.in_range(500.0, 800.0),
        i_pitch: g.in_range(500.0, 1000.0),
        i_roll: g.in_range(100.0, 300.0),
        l_f,
        l_r,
        p_f,
        p_r: l_f + l_r - p_f,
        track: [g.in_range(1.4, 1.8), g.in_range(1.3, 1.7)],
        h_cg: g.in_range(0.2, 0.4),
        h_rc: [g.in_range(0.0, 0.1), g.in_range(0.0, 0.15)],
        anti: [g.in_range(0.0, 0.6), g.in_range(0.0, 0.6)],
        m_u: corner(g, 10.0, 30.0),
        k_t: corner(g, 2e5, 4e5),
        c_t: corner(g, 0.0, 500.0),
        k_s: corner(g, 5e4, 2e5),
        c_s: corner(g, 2e3, 6e3),
        k_arb: [g.in_range(0.0, 5e4), g.in_range(0.0, 5e4)],
        k_heave: [g.in_range(0.0, 1e5), g.in_range(0.0, 1e5)],
        k_a: g.in_range(0.0, 1e5),
        // Half the random cars carry their aero spring per axle.
        k_a_axle: if g.in_range(0.0, 1.0) < 0.5 {
            Some([g.in_range(0.0, 6e4), g.in_range(0.0, 6e4)])
        } else {
            None
        },
        road_pole: 10.0,
        accel_pole: 1.0,
        actuator_bandwidth: None,
        ride_height: None,
        force_limit: [None, None],
    }
}

/// The energies of the full car, written from scratch: generalized coordinates
/// `q = [z_fl, z_fr, z_rl, z_rr, z, θ, φ]`, road `w` (4), actuator forces `F` (4),
/// accelerations `[a_x, a_y]`.
struct Energies<'a>(&'a FullCarParams);

impl Energies<'_> {
    /// Where each corner of the body is, and each corner's axle (0 front, 1 rear).
    fn corner(&self, i: usize) -> (f64, f64, usize) {
        let p = self.0;
        match i {
            0 => (p.l_f, 0.5 * p.track[0], 0),
            1 => (p.l_f, -0.5 * p.track[0], 0),
            2 => (-p.l_r, 0.5 * p.track[1], 1),
            _ => (-p.l_r, -0.5 * p.track[1], 1),
        }
    }
    /// Suspension strokes (bump positive) for coordinates `q`.
    fn strokes(&self, q: &[f64]) -> [f64; 4] {
        std::array::from_fn(|i| {
            let (x, y, _) = self.corner(i);
            q[i] - (q[4] + x * q[5] + y * q[6])
        })
    }
    /// Potential energy: tyres, springs, bars, heave springs, minus the aero spring's.
    fn potential(&self, q: &[f64], w: &[f64]) -> f64 {
        let p = self.0;
        let s = self.strokes(q);
        let mut v = 0.0;
        for i in 0..4 {
            v += 0.5 * p.k_t[i] * (q[i] - w[i]).powi(2) + 0.5 * p.k_s[i] * s[i].powi(2);
        }
        for a in 0..2 {
            let (l, r) = (s[2 * a], s[2 * a + 1]);
            v += 0.5 * p.k_arb[a] * (l - r).powi(2) + 0.5 * p.k_heave[a] * (0.5 * (l + r)).powi(2);
        }
        // The aero springs: at the c.p., or at each axle where the car gives them.
        match p.k_a_axle {
            None => {
                let z_cp = q[4] - (p.p_f - p.l_f) * q[5];
                v - 0.5 * p.k_a * z_cp * z_cp
            }
            Some([kf, kr]) => {
                let (zf, zr) = (q[4] + p.l_f * q[5], q[4] - p.l_r * q[5]);
                v - 0.5 * kf * zf * zf - 0.5 * kr * zr * zr
            }
        }
    }
    /// Rayleigh's dissipation function: tyre and suspension dampers.
    fn dissipation(&self, qd: &[f64], wd: &[f64]) -> f64 {
        let p = self.0;
        let sd = self.strokes(qd);
        (0..4)
            .map(|i| 0.5 * p.c_t[i] * (qd[i] - wd[i]).powi(2) + 0.5 * p.c_s[i] * sd[i].powi(2))
            .sum()
    }
    /// Kinetic energy.
    fn kinetic(&self, qd: &[f64]) -> f64 {
        let p = self.0;
        let wheels: f64 = (0..4).map(|i| 0.5 * p.m_u[i] * qd[i].powi(2)).sum();
        wheels + 0.5 * p.m_s * qd[4].powi(2) + 0.5 * p.i_pitch * qd[5].powi(2) + 0.5 * p.i_roll * qd[6].powi(2)
    }
    /// The virtual work of the actuators, the inertial moments and the roll-centre transfer
    /// for a virtual displacement `dq`.
    fn virtual_work(&self, dq: &[f64], f: &[f64], acc: &[f64]) -> f64 {
        let p = self.0;
        let ds = self.strokes(dq);
        let mut work: f64 = (0..4).map(|i| f[i] * ds[i]).sum();
        let l = p.l_f + p.l_r;
        let h_rc = p.h_rc[0] + (p.h_rc[1] - p.h_rc[0]) * p.l_f / l;
        work += p.m_s * p.h_cg * acc[0] * dq[5] + p.m_s * (p.h_cg - h_rc) * acc[1] * dq[6];
        for (a, share) in [(0usize, p.l_r / l), (1, p.l_f / l)] {
            let geo = p.m_s * share * acc[1] * p.h_rc[a] / p.track[a];
            work += geo * dq[2 * a] - geo * dq[2 * a + 1];
        }
        // Anti-pitch links: the fraction anti_a of the axle's longitudinal transfer
        // (front −m·h·a_x/l, rear +m·h·a_x/l) pushes the axle's wheels down and its body up,
        // half per corner: the work of a force pair across each stroke.
        for i in 0..4 {
            let a = i / 2;
            let transfer = p.m_s * p.h_cg * acc[0] / l * if a == 0 { -1.0 } else { 1.0 };
            work += -p.anti[a] * transfer / 2.0 * ds[i];
        }
        work
    }
}

/// The Hessian of a quadratic form `f` of `n` variables, by polarization (exact for a
/// quadratic, up to rounding).
fn hessian(n: usize, f: &dyn Fn(&[f64]) -> f64) -> Mat {
    let unit = |i: usize, j: Option<usize>| {
        let mut v = vec![0.0; n];
        v[i] = 1.0;
        if let Some(j) = j {
            v[j] += 1.0;
        }
        v
    };
    Mat::from_fn(n, n, |i, j| {
        if i == j {
            2.0 * f(&unit(i, None))
        } else {
            f(&unit(i, Some(j))) - f(&unit(i, None)) - f(&unit(j, None))
        }
    })
}

/// `A, B, E, E_rate` in the model's state order from the energies: `M·q̈ + C·q̇ + K·q =
/// E_q·w + E_r·ẇ + B_q·F + G·a`.
fn lagrange_model(p: &FullCarParams) -> (Mat, Mat, Mat, Mat) {
    let en = Energies(p);
    // Joint Hessians over [q (7); w (4)] and [q̇; ẇ].
    let hv = hessian(11, &|v| en.potential(&v[..7], &v[7..]));
    let hd = hessian(11, &|v| en.dissipation(&v[..7], &v[7..]));
    let m = hessian(7, &|v| en.kinetic(v));
    let k = hv.view((0, 0), (7, 7)).into_owned();
    let e_q = -hv.view((0, 7), (7, 4)).into_owned();
    let c = hd.view((0, 0), (7, 7)).into_owned();
    let e_r = -hd.view((0, 7), (7, 4)).into_owned();
    // Generalized forces: the virtual work is linear in the forces and accelerations.
    let unit = |n: usize, i: usize| {
        let mut v = vec![0.0; n];
        v[i] = 1.0;
        v
    };
    let bq = Mat::from_fn(7, 4, |i, j| en.virtual_work(&unit(7, i), &unit(4, j), &[0.0, 0.0]));
    let g = Mat::from_fn(7, 2, |i, j| en.virtual_work(&unit(7, i), &[0.0; 4], &unit(2, j)));
    let mi = m.clone().try_inverse().unwrap();
    // Model order: per corner (z_u, v_u), then (z, ż), (θ, θ̇), (φ, φ̇).
    let pos = [0usize, 2, 4, 6, 8, 10, 12];
    let mut a = Mat::zeros(14, 14);
    let mut b = Mat::zeros(14, 4);
    let mut e = Mat::zeros(14, 6);
    let mut er = Mat::zeros(14, 6);
    let (mk, mc) = (&mi * &k, &mi * &c);
    let (mb, me, mer, mg) = (&mi * &bq, &mi * &e_q, &mi * &e_r, &mi * &g);
    for i in 0..7 {
        a[(pos[i], pos[i] + 1)] = 1.0;
        for j in 0..7 {
            a[(pos[i] + 1, pos[j])] = -mk[(i, j)];
            a[(pos[i] + 1, pos[j] + 1)] = -mc[(i, j)];
        }
        for j in 0..4 {
            b[(pos[i] + 1, j)] = mb[(i, j)];
            e[(pos[i] + 1, j)] = me[(i, j)];
            er[(pos[i] + 1, j)] = mer[(i, j)];
        }
        for j in 0..2 {
            e[(pos[i] + 1, 4 + j)] = mg[(i, j)];
        }
    }
    (a, b, e, er)
}

/// Entry by entry: `|x − y| ≤ tol·(scale of the row)`, the row's scale at least 1e-3 of
/// the matrix's (a row that is exactly zero in one is computed from cancelling terms of the
/// matrix's size in the other).
fn assert_close(what: &str, x: &Mat, y: &Mat, tol: f64) {
    assert_eq!(x.shape(), y.shape(), "{what}: shapes");
    let floor = 1e-3 * x.amax().max(y.amax()).max(f64::MIN_POSITIVE);
    for i in 0..x.nrows() {
        let scale = x.row(i).amax().max(y.row(i).amax()).max(floor);
        for j in 0..x.ncols() {
            let d = (x[(i, j)] - y[(i, j)]).abs();
            assert!(
                d <= tol * scale,
                "{what}[{i},{j}]: model {:e}, independent {:e} (row scale {scale:e})",
                x[(i, j)],
                y[(i, j)]
            );
        }
    }
}

#[test]
fn the_model_is_lagranges_equations_on_random_cars() {
    let mut g = Lcg(0x5eed_1983);
    let mut kinds = [0, 0];
    for _ in 0..8 {
        let p = random_car(&mut g);
        kinds[usize::from(p.k_a_axle.is_some())] += 1;
        let sys = fullcar::model(&p).unwrap();
        let (a, b, e, er) = lagrange_model(&p);
        // Polarization computes each entry from energies of the largest coefficients' size.
        let tol = 1e4 * f64::EPSILON;
        assert_close("A", &sys.a, &a, tol);
        assert_close("B", &sys.b, &b, tol);
        assert_close("E", &sys.e, &e, tol);
        assert_close("E_rate", &sys.e_rate, &er, tol);
    }
    assert!(
        kinds[0] > 0 && kinds[1] > 0,
        "cars with the aero spring at the c.p. and per axle: {kinds:?}"
    );
}

/// The aero spring per axle against the closed form: heave stiffness `k_f + k_r`, pitch
/// stiffness `k_f·l_f² + k_r·l_r²`, coupling `k_f·l_f − k_r·l_r` (negative springs); the
/// per-axle split of the c.p. spring (`k_f = k_a·p_r/l`, `k_r = k_a·p_f/l`) has the c.p.
/// spring's heave stiffness and coupling but a pitch stiffness larger by `k_a·p_f·p_r`.
#[test]
fn the_aero_spring_per_axle_is_the_closed_form() {
    let (_, mut f) = symmetric_car();
    let (lf, lr, l) = (f.l_f, f.l_r, f.wheelbase());
    let (kf, kr) = (f.k_a * f.p_r / l, f.k_a * f.p_f / l);
    let cp = fullcar::model(&f).unwrap();
    f.k_a_axle = Some([kf, kr]);
    let ax = fullcar::model(&f).unwrap();
    let heave = cp.state_index("heave").unwrap();
    let pitch = cp.state_index("pitch").unwrap();
    let (hr, pr) = (heave + 1, pitch + 1);
    // Rows of the chassis accelerations: the aero part is what differs from the car without it.
    let mut none = f.clone();
    none.k_a_axle = Some([0.0, 0.0]);
    let bare = fullcar::model(&none).unwrap();
    let aero = |s: &rideheight_control::StateSpace, r: usize, c: usize| s.a[(r, c)] - bare.a[(r, c)];
    let (m, ip) = (f.m_s, f.i_pitch);
    let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{what}: {a} vs {b}");
    close(aero(&ax, hr, heave), (kf + kr) / m, "heave stiffness per axle");
    close(
        aero(&ax, hr, pitch),
        (kf * lf - kr * lr) / m,
        "heave–pitch coupling per axle",
    );
    close(
        aero(&ax, pr, pitch),
        (kf * lf * lf + kr * lr * lr) / ip,
        "pitch stiffness per axle",
    );
    close(
        aero(&ax, pr, heave),
        (kf * lf - kr * lr) / ip,
        "pitch–heave coupling per axle",
    );
    let d = f.p_f - f.l_f;
    close(aero(&cp, hr, heave), f.k_a / m, "heave stiffness at the c.p.");
    close(aero(&cp, pr, pitch), f.k_a * d * d / ip, "pitch stiffness at the c.p.");
    close(
        aero(&ax, hr, heave),
        aero(&cp, hr, heave),
        "the split keeps the heave stiffness",
    );
    close(aero(&ax, hr, pitch), aero(&cp, hr, pitch), "and the coupling");
    close(
        aero(&ax, pr, pitch) - aero(&cp, pr, pitch),
        f.k_a * f.p_f * f.p_r / ip,
        "its pitch stiffness exceeds the c.p. spring's by k_a·p_f·p_r",
    );
    // A file gives it per axle, not beside k_a.
    let text = f.to_toml_commented();
    assert!(
        text.contains("k_a_front =") && !text.lines().any(|l| l.starts_with("k_a =")),
        "{text}"
    );
    let back = FullCarParams::from_toml(&text).unwrap();
    let [bf, br] = back.k_a_axle.expect("per axle read back");
    // Written in lbf/in to the shortest decimal: the same to 1e-9.
    assert!(
        (bf - kf).abs() <= 1e-9 * kf && (br - kr).abs() <= 1e-9 * kr,
        "{bf} {br} vs {kf} {kr}"
    );
    let both = format!("{text}\nk_a = \"300 lbf/in\"\n");
    let e = FullCarParams::from_toml(&both).unwrap_err().to_string();
    assert!(e.contains("k_a_front") && e.contains("either"), "{e}");
}

fn symmetric_car() -> (HalfCarParams, FullCarParams) {
    let h = HalfCarParams::march_83c_active();
    let h = HalfCarParams {
        actuator_bandwidth: None,
        ..h
    };
    let f = FullCarParams::from_half_car(&h, &RollGeometry::march_83c()).unwrap();
    (h, f)
}

#[test]
fn a_symmetric_car_moves_as_the_half_car() {
    let (h, f) = symmetric_car();
    let (hs, fs) = (half_model(&h), fullcar::model(&f).unwrap());
    let (t, u) = fullcar::symmetric_embedding();
    let tol = 1e-15;
    assert_close("A·T = T·A_half", &(&fs.a * &t), &(&t * &hs.a), tol);
    assert_close("B·U = T·B_half", &(&fs.b * &u), &(&t * &hs.b), tol);
    // The same road under both wheels of an axle: E·[w_f, w_f, w_r, w_r] = T·E_half.
    let mut wmap = Mat::zeros(6, 2);
    wmap[(0, 0)] = 1.0;
    wmap[(1, 0)] = 1.0;
    wmap[(2, 1)] = 1.0;
    wmap[(3, 1)] = 1.0;
    assert_close("E·W = T·E_half", &(&fs.e * &wmap), &(&t * &hs.e), tol);
    assert_close(
        "E_rate·W = T·E_rate_half",
        &(&fs.e_rate * &wmap),
        &(&t * &hs.e_rate),
        tol,
    );
    // CPDP and pitch are the same outputs.
    assert_close("C·T (CPDP, pitch)", &(fs.c.rows(0, 2) * &t), &hs.c, tol);
}

#[test]
fn the_symmetric_full_car_design_is_the_half_cars_per_corner() {
    // The half-car's weights are per axle: Q on CPDP and pitch, R = I on F_f, F_r. The full
    // car's per-corner force is half the axle's, so the same cost needs R = 2·I per corner;
    // roll is weighted too (it is not part of the half-car, and the symmetric design does not
    // see it). Then the per-corner gains on symmetric motions are half the per-axle gains:
    // K_full·T = U·K_half, and the cost is the same: Tᵀ·P_full·T = P_half.
    let (h, f) = symmetric_car();
    let (hs, fs) = (half_model(&h), fullcar::model(&f).unwrap());
    let rho = 1e8;
    let wh = Weights::rho(rho, 2, 2);
    let mut q = vec![0.0; fs.c.nrows()];
    q[0] = rho;
    q[1] = rho;
    q[2] = rho;
    let wf = Weights { q, r: vec![2.0; 4] };
    let rh = design_lqr_feedforward(&hs, &road_filter(&h), &wh).unwrap();
    let rf = design_lqr_feedforward(&fs, &fullcar::disturbance_filter(&f), &wf).unwrap();
    let (t, u) = fullcar::symmetric_embedding();
    let tol = 1e-12;
    assert_close("K_full·T = U·K_half", &(&rf.f1 * &t), &(&u * &rh.f1), tol);
    assert_close("Tᵀ·P_full·T = P_half", &(t.transpose() * &rf.p11 * &t), &rh.p11, tol);
    // The road feedforward on the same road left and right: per corner half the axle's.
    let mut wmap = Mat::zeros(6, 2);
    wmap[(0, 0)] = 1.0;
    wmap[(1, 0)] = 1.0;
    wmap[(2, 1)] = 1.0;
    wmap[(3, 1)] = 1.0;
    assert_close("F2_full·W = U·F2_half", &(&rf.f2 * &wmap), &(&u * &rh.f2), tol);
}

#[test]
fn roll_inputs_leave_heave_and_pitch_alone() {
    // On a left–right symmetric car, lateral acceleration and an antisymmetric road excite
    // only antisymmetric motion: every Krylov vector A^k·e has zero heave and pitch (to
    // rounding), so no response of any length reaches them.
    let (_, mut f) = symmetric_car();
    f.h_rc = [0.04, 0.07];
    f.k_arb = [3e4, 1e4];
    f.k_heave = [5e4, 5e4];
    let s = fullcar::model(&f).unwrap();
    let mut anti = Mat::zeros(6, 2);
    anti.column_mut(0).copy_from_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    anti.column_mut(1).copy_from_slice(&[1.0, -1.0, 1.0, -1.0, 0.0, 0.0]);
    let heave_pitch = [8usize, 9, 10, 11];
    for col in 0..2 {
        let mut v = &s.e * anti.column(col);
        for k in 0..14 {
            let scale = v.amax();
            assert!(scale > 0.0, "the input reaches the car");
            for &i in &heave_pitch {
                assert!(
                    v[i].abs() <= 1e-14 * scale,
                    "A^{k}·e: state {i} is {:e} of {scale:e}",
                    v[i]
                );
            }
            v = &s.a * v / scale;
        }
    }
    // And a left turn (a_y > 0) rolls the car onto its right wheels: the roll acceleration
    // (left side up positive) it gives the chassis is positive, and the right tyres are
    // loaded by the roll-centre part directly (their unsprung masses pushed down).
    let ay = s.e.column(5).into_owned();
    assert!(ay[13] > 0.0, "roll acceleration {} from a_y", ay[13]);
    assert!(
        ay[3] < 0.0 && ay[7] < 0.0 && ay[1] > 0.0 && ay[5] > 0.0,
        "roll-centre transfer to the right wheels"
    );
}

/// The steady state under constant accelerations `acc`: `0 = A·x + E·[0; acc]`, and the
/// change of each tyre's load `k_t·(0 − z_u)`.
fn static_tyre_loads(f: &FullCarParams, acc: [f64; 2]) -> [f64; 4] {
    let s = fullcar::model(f).unwrap();
    let mut d = nalgebra::DVector::zeros(6);
    d[4] = acc[0];
    d[5] = acc[1];
    let rhs = -(&s.e * d);
    let x =
        s.a.clone()
            .lu()
            .solve(&rhs)
            .expect("a car on springs has a static equilibrium");
    std::array::from_fn(|i| -f.k_t[i] * x[2 * i])
}

#[test]
fn static_load_transfer_is_the_closed_form() {
    let (_, mut f) = symmetric_car();
    f.k_a = 0.0; // the aero spring would add a load of its own as the car pitches
    f.k_arb = [4e4, 1.5e4];
    let (m, h, l) = (f.m_s, f.h_cg, f.wheelbase());
    // Braking at 1.5 g: ΔF_front = −m·a_x·h/l, whatever the springs.
    let ax = -1.5 * 9.80665;
    let dfz = static_tyre_loads(&f, [ax, 0.0]);
    let front = dfz[0] + dfz[1];
    let rear = dfz[2] + dfz[3];
    let exact = -m * ax * h / l;
    assert!((front - exact).abs() <= 1e-9 * exact.abs(), "front {front} vs {exact}");
    assert!((rear + exact).abs() <= 1e-9 * exact.abs(), "rear {rear} vs {}", -exact);
    // Anti-pitch links carrying all of it: the same tyre loads, no spring deflects (every
    // stroke zero), and the body pitches only as far as the tyres let the wheels move:
    // (z_front − z_rear)/l with each wheel down by its tyre's share of the load.
    let mut g = f.clone();
    g.anti = [1.0, 1.0];
    let dfz = static_tyre_loads(&g, [ax, 0.0]);
    assert!(
        (dfz[0] + dfz[1] - exact).abs() <= 1e-9 * exact.abs(),
        "front with anti = 1"
    );
    let s = fullcar::model(&g).unwrap();
    let mut d = nalgebra::DVector::zeros(6);
    d[4] = ax;
    let x = s.a.clone().lu().solve(&(-(&s.e * d))).unwrap();
    let (strokes, _) = fullcar::stroke_rows(&g);
    let sx = &strokes * &x;
    assert!(
        sx.amax() <= 1e-12 * x.amax(),
        "strokes {:?} with anti = 1",
        sx.as_slice()
    );
    let pitch = s.states.iter().position(|st| st.name == "pitch").unwrap();
    let (zf, zr) = (-(exact / 2.0) / g.k_t[0], (exact / 2.0) / g.k_t[2]);
    let expected = (zf - zr) / l;
    assert!(
        (x[pitch] - expected).abs() <= 1e-9 * expected.abs(),
        "pitch {} vs {expected}",
        x[pitch]
    );
    // Cornering at 2 g with the roll centres on the ground: the roll moment m·a_y·h splits
    // between the axles as their roll stiffnesses (suspension k_s·t²/2 + bar k_arb·t² in
    // series with the tyres k_t·t²/2), each axle's transfer that moment over its track.
    let ay = 2.0 * 9.80665;
    let dfz = static_tyre_loads(&f, [0.0, ay]);
    let k_roll = |a: usize| {
        let t = f.track[a];
        let susp = f.k_s[2 * a] * t * t / 2.0 + f.k_arb[a] * t * t;
        let tyre = f.k_t[2 * a] * t * t / 2.0;
        1.0 / (1.0 / susp + 1.0 / tyre)
    };
    let (kf, kr) = (k_roll(0), k_roll(1));
    for (a, share) in [(0usize, kf / (kf + kr)), (1, kr / (kf + kr))] {
        let exact = m * ay * h * share / f.track[a];
        let (left, right) = (dfz[2 * a], dfz[2 * a + 1]);
        assert!(
            (right - exact).abs() <= 1e-9 * exact,
            "axle {a}: right {right} vs {exact}"
        );
        assert!(
            (left + exact).abs() <= 1e-9 * exact,
            "axle {a}: left {left} vs {}",
            -exact
        );
    }
    // Roll centres above the ground: the links carry m·a_y·h_rc straight to the tyres; with
    // tyres far stiffer than the suspension the split is the textbook one (Milliken & Milliken,
    // Race Car Vehicle Dynamics, 1995, ch. 18): elastic part by roll stiffness, geometric part
    // by axle load; and the whole car's transfer is m·a_y·h, exactly.
    f.h_rc = [0.03, 0.06];
    f.k_t = [1e4 * f.k_s[0]; 4];
    let dfz = static_tyre_loads(&f, [0.0, ay]);
    let total: f64 = (0..2).map(|a| (dfz[2 * a + 1] - dfz[2 * a]) / 2.0 * f.track[a]).sum();
    assert!(
        (total - m * ay * h).abs() <= 1e-9 * m * ay * h,
        "total moment {total} vs {}",
        m * ay * h
    );
    let h_rc = f.roll_axis_height();
    let ks = |a: usize| f.k_s[2 * a] * f.track[a].powi(2) / 2.0 + f.k_arb[a] * f.track[a].powi(2);
    for (a, load) in [(0usize, f.l_r / l), (1, f.l_f / l)] {
        let elastic = m * ay * (h - h_rc) * ks(a) / (ks(0) + ks(1));
        let geometric = m * load * ay * f.h_rc[a];
        let exact = (elastic + geometric) / f.track[a];
        let right = dfz[2 * a + 1];
        assert!(
            (right - exact).abs() <= 1e-3 * exact,
            "axle {a}: right {right} vs {exact}"
        );
    }
}

#[test]
fn a_car_without_track_is_refused_by_name() {
    let (_, mut f) = symmetric_car();
    f.track[1] = 0.0;
    let e = fullcar::model(&f).unwrap_err().to_string();
    assert!(e.contains("track_rear") && e.contains("cannot roll"), "{e}");
    let (_, mut f) = symmetric_car();
    f.m_u[2] = f64::NAN;
    let e = f.check().unwrap_err().to_string();
    assert!(e.contains("m_u_rl"), "{e}");
    assert!(FullCarParams::builtin("march-83c-full").is_ok());
    assert!(
        FullCarParams::builtin("nope")
            .unwrap_err()
            .to_string()
            .contains("march-83c-full")
    );
}

#[test]
fn full_car_files_round_trip_and_name_their_errors() {
    for name in ["march-83c-full", "march-83c-active-full"] {
        let car = FullCarParams::builtin(name).unwrap();
        let text = car.to_toml_commented();
        let back = FullCarParams::from_toml(&text).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        let (a, b) = (fullcar::model(&car).unwrap(), fullcar::model(&back).unwrap());
        assert_close(&format!("{name}: A after the file"), &a.a, &b.a, 1e-12);
        assert_close(&format!("{name}: B after the file"), &a.b, &b.b, 1e-12);
        assert_eq!(car.actuator_bandwidth.is_some(), back.actuator_bandwidth.is_some());
    }
    let base = FullCarParams::builtin("march-83c-full").unwrap().to_toml_commented();
    // One corner overridden.
    let car = FullCarParams::from_toml(&format!("{base}\nk_t_rr = \"4000 lbf/in\"\n")).unwrap();
    assert!((car.k_t[3] - 4000.0 * 4.4482216152605 / 0.0254).abs() < 1e-6 && car.k_t[2] != car.k_t[3]);
    let again = FullCarParams::from_toml(&car.to_toml_commented()).unwrap();
    assert_eq!(again.k_t[3].to_bits(), car.k_t[3].to_bits());
    let car = FullCarParams::from_toml(&format!("{base}\nanti_front = 0.4\n")).unwrap();
    assert_eq!(car.anti, [0.4, 0.0]);
    assert_eq!(
        FullCarParams::from_toml(&car.to_toml_commented()).unwrap().anti,
        [0.4, 0.0]
    );
    for (edit, needle) in [
        (format!("{base}\nanti_rear = 2\n"), "anti_rear"),
        (format!("{base}\nanti_rear = \"30 %\"\n"), "anti_rear"),
        (
            base.replace("track_rear = \"64 in\"", "track_rear = \"0 in\""),
            "track_rear",
        ),
        (format!("{base}\nyaw_damper = 3\n"), "yaw_damper"),
        (base.replace("i_roll = ", "# i_roll = "), "i_roll"),
        (base.replace("h_cg = \"0.3 m\"", "h_cg = \"0.3 kg\""), "h_cg"),
    ] {
        let e = FullCarParams::from_toml(&edit).unwrap_err().to_string();
        assert!(e.contains(needle), "{needle}: {e}");
    }
}
