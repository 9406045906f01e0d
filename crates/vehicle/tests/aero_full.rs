//! The full car on the aero map: against the half-car, against finite differences of its own
//! non-linear equations, and its roll decoupling.

use rideheight_control::Mat;
use rideheight_vehicle::aero::fullcar_dynamics::{FullDynamics, HEAVE, PITCH, ROLL};
use rideheight_vehicle::aero::fullcar_linearise::{linearise, static_stiffness};
use rideheight_vehicle::aero::fullcar_trim::{self, FullTrim};
use rideheight_vehicle::aero::map::FlowState;
use rideheight_vehicle::aero::trim::{self, positions};
use rideheight_vehicle::aero::{AeroMap, FullGroundEffectCar, GroundEffectCar};
use rideheight_vehicle::fullcar::FullCarParams;

fn trims(car: &FullGroundEffectCar, speeds: &[f64]) -> Vec<FullTrim> {
    let mut start = [0.0; 7];
    speeds
        .iter()
        .map(|&v| {
            let t = fullcar_trim::trim(car, v, [0.0; 4], start).unwrap();
            start = fullcar_trim::positions(&t);
            t
        })
        .collect()
}

/// The symmetric full car (the half-car on four corners) sits where the half-car sits: ride
/// heights to 1e-9 m, downforce to 1e-9 of itself, no roll, at speeds from rest to beyond the
/// Hopf speed; both ride heights of an axle equal its centreline's.
#[test]
fn the_symmetric_full_car_trims_as_the_half_car() {
    let half = GroundEffectCar::ground_effect();
    let full = FullGroundEffectCar::ground_effect();
    let speeds = [0.0, 20.0, 40.0, 60.0, 76.0, 85.0];
    let mut start = [0.0; 4];
    for t in trims(&full, &speeds) {
        let h = trim::trim(&half, t.speed, [0.0; 2], start).unwrap();
        start = positions(&h);
        for a in 0..2 {
            assert!(
                (t.ride_height[a] - h.ride_height[a]).abs() < 1e-9,
                "{} m/s axle {a}: {} against {}",
                t.speed,
                t.ride_height[a],
                h.ride_height[a]
            );
            let scale = h.downforce[a].abs().max(1.0);
            assert!(
                (t.downforce[a] - h.downforce[a]).abs() < 1e-9 * scale,
                "{} m/s: {:?} against {:?}",
                t.speed,
                t.downforce,
                h.downforce
            );
            for c in [2 * a, 2 * a + 1] {
                assert!((t.ride_height_corner[c] - t.ride_height[a]).abs() < 1e-9);
            }
        }
        assert!(t.roll.abs() < 1e-12, "{} m/s: roll {}", t.speed, t.roll);
        assert_eq!(t.flow, h.flow);
    }
}

/// The linear model (with the aero lag and the actuator states) against central differences
/// of the non-linear right-hand side at several trims, in the state and in the commands: to
/// 1e-7 of the largest entry.
#[test]
fn full_car_linearisation_matches_central_differences() {
    let mut car = FullGroundEffectCar::ground_effect();
    // An asymmetric car too: a front anti-roll bar, a stiffer left-rear tyre.
    let mut asym = car.clone();
    asym.car.k_arb = [2.0e5, 0.0];
    asym.car.k_t[2] *= 1.3;
    let mut checked = 0;
    for c in [&mut car, &mut asym] {
        let c = &*c;
        for t in trims(c, &[20.0, 45.0, 70.0, 85.0]) {
            if t.floor_contact {
                continue;
            }
            let lin = linearise(c, &t, true).unwrap();
            let dy = FullDynamics::new(c, t.speed);
            let n = dy.layout.n;
            assert_eq!(n, lin.sys.n());
            assert_eq!(n, 14 + 2 + 4, "lag and actuator states");
            let f = |x: &[f64], u: [f64; 4]| {
                let mut dx = vec![0.0; n];
                dy.rhs(x, u, [0.0; 4], [0.0; 4], t.flow, &mut dx);
                dx
            };
            let mut a_fd = Mat::zeros(n, n);
            for j in 0..n {
                let h = 1e-6 * t.x[j].abs().max(if j >= 14 { 1.0 } else { 1e-3 });
                let (mut xp, mut xm) = (t.x.clone(), t.x.clone());
                xp[j] += h;
                xm[j] -= h;
                let (fp, fm) = (f(&xp, [0.0; 4]), f(&xm, [0.0; 4]));
                for i in 0..n {
                    a_fd[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
                }
            }
            let err = (&a_fd - &lin.sys.a).amax() / lin.sys.a.amax();
            assert!(err < 1e-7, "{} m/s: A off by {err:e}", t.speed);
            let mut b_fd = Mat::zeros(n, 4);
            for j in 0..4 {
                let h = 1.0;
                let (mut up, mut um) = ([0.0; 4], [0.0; 4]);
                up[j] += h;
                um[j] -= h;
                let (fp, fm) = (f(&t.x, up), f(&t.x, um));
                for i in 0..n {
                    b_fd[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
                }
            }
            let err = (&b_fd - &lin.sys.b).amax() / lin.sys.b.amax();
            assert!(err < 1e-9, "{} m/s: B off by {err:e}", t.speed);
            let names: Vec<&str> = lin.sys.states.iter().map(|s| s.name.as_str()).collect();
            assert_eq!(
                &names[14..],
                ["D_f", "D_r", "F_fl_actual", "F_fr_actual", "F_rl_actual", "F_rr_actual"]
            );
            assert_eq!(names[ROLL], "roll");
            checked += 1;
        }
    }
    assert!(checked >= 6, "{checked} trims checked");
}

/// On the symmetric car roll is decoupled: the linear model has no entry from roll (and its
/// rate) to any heave or pitch row, nor back; and a 1 µm perturbation of the non-linear car in
/// roll (1 µm at the front corners) leaves heave and pitch where the unperturbed run has them,
/// to 1e-6 of the perturbation, over half a second.
#[test]
fn a_roll_perturbation_never_moves_heave_or_pitch_on_the_symmetric_car() {
    let car = FullGroundEffectCar::ground_effect();
    for t in trims(&car, &[30.0, 70.0]) {
        let lin = linearise(&car, &t, true).unwrap();
        for r in [HEAVE, HEAVE + 1, PITCH, PITCH + 1] {
            for c in [ROLL, ROLL + 1] {
                assert_eq!(lin.sys.a[(r, c)], 0.0, "A[{r},{c}] at {} m/s", t.speed);
                assert_eq!(lin.sys.a[(c, r)], 0.0, "A[{c},{r}] at {} m/s", t.speed);
            }
        }
        let dy = FullDynamics::new(&car, t.speed);
        let n = dy.layout.n;
        let phi = 1e-6 / (car.car.track[0] / 2.0);
        let run = |kick: f64| {
            let mut x = t.x.clone();
            x[ROLL] += kick;
            let (h, steps) = (2e-4, 2500);
            let mut k = vec![vec![0.0; n]; 4];
            let mut out = Vec::new();
            for _ in 0..steps {
                let mut tmp = x.clone();
                for s in 0..4 {
                    let mut dx = vec![0.0; n];
                    dy.rhs(&tmp, [0.0; 4], [0.0; 4], [0.0; 4], FlowState::Attached, &mut dx);
                    k[s] = dx;
                    let w = [0.5, 0.5, 1.0, 0.0][s];
                    tmp = x.iter().zip(&k[s]).map(|(a, b)| a + w * h * b).collect();
                }
                for i in 0..n {
                    x[i] += h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
                }
                out.push((x[HEAVE], x[PITCH], x[ROLL]));
            }
            out
        };
        let (a, b) = (run(0.0), run(phi));
        let roll_max = b.iter().map(|s| s.2.abs()).fold(0.0, f64::max);
        assert!(
            roll_max > 0.5 * phi,
            "the roll perturbation did something: {roll_max:e}"
        );
        for (p, q) in a.iter().zip(&b) {
            assert!((p.0 - q.0).abs() <= 1e-12, "heave moved by {:e} m", p.0 - q.0);
            assert!((p.1 - q.1).abs() <= 1e-12, "pitch moved by {:e} rad", p.1 - q.1);
        }
    }
}

/// The static stiffness of the symmetric car at rest is positive definite, with a roll
/// stiffness equal to the corners' springs and tyres in series across the track.
#[test]
fn the_static_stiffness_has_the_closed_form_roll_stiffness() {
    let car = FullGroundEffectCar::ground_effect();
    let t = fullcar_trim::trim(&car, 0.0, [0.0; 4], [0.0; 7]).unwrap();
    let k = static_stiffness(&car, &t).unwrap();
    assert!(k.determinant() > 0.0);
    // Eliminating the unsprung positions: per corner springs k_s and k_t in series.
    let kk = k.view((0, 0), (4, 4)).into_owned();
    let kc = k.view((0, 4), (4, 3)).into_owned();
    let kr = k.view((4, 0), (3, 4)).into_owned();
    let kb = k.view((4, 4), (3, 3)).into_owned();
    let schur = kb - kr * kk.try_inverse().unwrap() * kc;
    let p = &car.car;
    let roll: f64 = p
        .corners()
        .iter()
        .enumerate()
        .map(|(i, &(_, y))| y * y * p.k_s[i] * p.k_t[i] / (p.k_s[i] + p.k_t[i]))
        .sum();
    assert!(
        (schur[(2, 2)] - roll).abs() < 1e-6 * roll,
        "{} against {roll}",
        schur[(2, 2)]
    );
}

/// A full-car file with the half-car's `[aero]` table reads; a wrong key is named with what is
/// allowed.
#[test]
fn the_full_car_file_reads_the_aero_table() {
    let mut text = FullCarParams::builtin("march-83c-active-full")
        .unwrap()
        .to_toml_commented();
    text.push_str("\n[aero]\nstatic_ride_height_front = \"32 mm\"\nstatic_ride_height_rear = \"44 mm\"\nstroke_limit_front = \"1 in\"\nmap = \"floor\"\n[aero.floor]\nreference_speed = \"200 mph\"\npeak_downforce = \"15 kN\"\ncritical_height = \"25 mm\"\nfloor_length = \"3 m\"\ncp_shift = 0.5\n");
    let c = FullGroundEffectCar::from_toml(&text, None).unwrap();
    assert_eq!(c.static_ride_height, [0.032, 0.044]);
    assert_eq!(c.stroke_limit, [Some(0.0254), None]);
    assert!(matches!(c.map, AeroMap::Floor(_)));
    let bad = text.replace("stroke_limit_front", "stroke_limt_front");
    let e = FullGroundEffectCar::from_toml(&bad, None).unwrap_err().to_string();
    assert!(
        e.contains("aero.stroke_limt_front") && e.contains("bump_stop_stiffness"),
        "{e}"
    );
    let bad = text.replace("\"1 in\"", "\"1 kg\"");
    let e = FullGroundEffectCar::from_toml(&bad, None).unwrap_err().to_string();
    assert!(e.contains("aero.stroke_limit_front"), "{e}");
    let e = FullGroundEffectCar::builtin("nope").unwrap_err().to_string();
    assert!(e.contains("ground-effect-full"), "{e}");
}

/// The axles' half-car of the symmetric full car sits where the half-car sits (to 1e-12 m),
/// with the half-car's masses, springs and limits per axle.
#[test]
fn the_axle_view_of_the_symmetric_full_car_is_the_half_car() {
    let half = GroundEffectCar::ground_effect();
    let view = FullGroundEffectCar::ground_effect().axle_view();
    for (a, b) in [
        (view.car.m_f, half.car.m_f),
        (view.car.k_f, half.car.k_f),
        (view.car.k_sr, half.car.k_sr),
        (view.car.c_tr, half.car.c_tr),
        (view.car.inertia, half.car.inertia),
    ] {
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} against {b}");
    }
    assert_eq!(view.car.force_limit, half.car.force_limit);
    assert_eq!(view.map, half.map);
    let (mut sv, mut sh) = ([0.0; 4], [0.0; 4]);
    for v in [0.0, 40.0, 80.0] {
        let (tv, th) = (
            trim::trim(&view, v, [0.0; 2], sv).unwrap(),
            trim::trim(&half, v, [0.0; 2], sh).unwrap(),
        );
        (sv, sh) = (positions(&tv), positions(&th));
        for k in 0..2 {
            assert!((tv.ride_height[k] - th.ride_height[k]).abs() < 1e-12, "{v} m/s");
        }
    }
}

/// Roll through the corners: with the left-rear tyre 30 % stiffer, the downforce compresses it
/// less than the right-rear one, so the car trims rolled to the right side down (left up,
/// roll > 0) with the left-rear corner higher than the right-rear, and more so at higher speed;
/// the axle ride heights stay the mean of their corners.
#[test]
fn an_asymmetric_car_rolls_under_downforce_as_its_corners_give() {
    let mut car = FullGroundEffectCar::ground_effect();
    car.car.k_t[2] *= 1.3;
    let t = trims(&car, &[0.0, 40.0, 80.0]);
    assert!(t[0].roll.abs() < 1e-12, "no downforce, no roll: {}", t[0].roll);
    assert!(
        t[1].roll > 0.0 && t[2].roll > t[1].roll,
        "{} then {}",
        t[1].roll,
        t[2].roll
    );
    for tr in &t[1..] {
        assert!(tr.ride_height_corner[2] > tr.ride_height_corner[3]);
        for a in 0..2 {
            let mean = 0.5 * (tr.ride_height_corner[2 * a] + tr.ride_height_corner[2 * a + 1]);
            assert!((mean - tr.ride_height[a]).abs() < 1e-12);
        }
    }
}
