//! Continuous-time state-space systems `x' = A·x + B·u + E·w + E_rate·ẇ`, `y = C·x`, with
//! named signals.

use crate::Mat;
use rideheight_equations::Mode;
use serde::Serialize;

/// A named signal (state, input, disturbance or output).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Signal {
    /// Short name, e.g. `x7` or `F_f`.
    pub name: String,
    /// SI unit, e.g. `rad`.
    pub unit: String,
    /// What it is, e.g. `chassis pitch angle (nose up positive)`.
    pub description: String,
    /// For a state: whether it is a motion of the chassis (sprung mass), so that a mode
    /// living mostly in it is a chassis mode ([`StateSpace::is_chassis_mode`]). Not written
    /// out; false for inputs, disturbances and outputs.
    #[serde(skip)]
    pub chassis: bool,
}

impl Signal {
    /// A signal from its parts.
    pub fn new(name: &str, unit: &str, description: &str) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
            description: description.into(),
            chassis: false,
        }
    }

    /// The same signal marked as a chassis state.
    pub fn on_chassis(mut self) -> Self {
        self.chassis = true;
        self
    }
}

/// Which list of a [`StateSpace`] a signal belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignalKind {
    /// A state.
    State,
    /// An input.
    Input,
    /// A disturbance.
    Disturbance,
    /// An output.
    Output,
}

impl std::fmt::Display for SignalKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SignalKind::State => "state",
            SignalKind::Input => "input",
            SignalKind::Disturbance => "disturbance",
            SignalKind::Output => "output",
        })
    }
}

/// A signal looked up by a name the model does not have.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the model has no {kind} named \"{name}\"; its {kind}s are {}", known.join(", "))]
pub struct UnknownSignal {
    /// Which list was searched.
    pub kind: SignalKind,
    /// The name asked for.
    pub name: String,
    /// The names the model has, in order.
    pub known: Vec<String>,
}

/// The index of the signal named `name` in `signals` (a list of `kind`), for signal lists
/// kept apart from a [`StateSpace`].
pub fn signal_index(signals: &[Signal], kind: SignalKind, name: &str) -> Result<usize, UnknownSignal> {
    signals
        .iter()
        .position(|s| s.name == name)
        .ok_or_else(|| UnknownSignal {
            kind,
            name: name.into(),
            known: signals.iter().map(|s| s.name.clone()).collect(),
        })
}

/// A model whose matrices and signal lists do not fit together.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ModelError {
    /// A matrix or list has the wrong size.
    #[error("{what} is {found}, but the model needs {expected}")]
    Shape {
        /// Which matrix or list.
        what: &'static str,
        /// The size it needs.
        expected: String,
        /// The size it has.
        found: String,
    },
    /// Two signals of one list share a name (lookup by name would be ambiguous).
    #[error("two {kind}s are named \"{name}\" (at {first} and {second}); names must be unique")]
    DuplicateName {
        /// Which list.
        kind: SignalKind,
        /// The name.
        name: String,
        /// Index of the first.
        first: usize,
        /// Index of the second.
        second: usize,
    },
    /// A signal has no name.
    #[error("{kind} {index} has no name")]
    EmptyName {
        /// Which list.
        kind: SignalKind,
        /// Its index.
        index: usize,
    },
}

fn check_names(signals: &[Signal], kind: SignalKind) -> Result<(), ModelError> {
    for (i, s) in signals.iter().enumerate() {
        if s.name.trim().is_empty() {
            return Err(ModelError::EmptyName { kind, index: i });
        }
        if let Some(j) = signals[..i].iter().position(|t| t.name == s.name) {
            return Err(ModelError::DuplicateName {
                kind,
                name: s.name.clone(),
                first: j,
                second: i,
            });
        }
    }
    Ok(())
}

/// Relative distance under which eigenvalues share one invariant subspace in
/// [`StateSpace::modes_of`] (repeated modes, such as two identical tyres).
const MODE_CLUSTER_TOL: f64 = 1e-8;

/// `x' = A·x + B·u + E·w + E_rate·ẇ`, `y = C·x`.
#[derive(Clone, Debug)]
pub struct StateSpace {
    /// State matrix (n×n).
    pub a: Mat,
    /// Input matrix (n×m).
    pub b: Mat,
    /// Disturbance matrix (n×q).
    pub e: Mat,
    /// Disturbance-rate matrix (n×q): how `ẇ` enters (tyre dampers see the road velocity);
    /// zero for most models.
    pub e_rate: Mat,
    /// Output matrix (p×n).
    pub c: Mat,
    /// The n states.
    pub states: Vec<Signal>,
    /// The m inputs.
    pub inputs: Vec<Signal>,
    /// The q disturbances.
    pub disturbances: Vec<Signal>,
    /// The p outputs.
    pub outputs: Vec<Signal>,
}

impl StateSpace {
    /// The model `x' = A·x + B·u + E·w + E_rate·ẇ`, `y = C·x` with its named signals, checked
    /// ([`Self::validate`]): `A` n×n, `B` n×m, `E` and `E_rate` n×q, `C` p×n, one signal per
    /// state, input, disturbance and output, names non-empty and unique within each list.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        a: Mat,
        b: Mat,
        e: Mat,
        e_rate: Mat,
        c: Mat,
        states: Vec<Signal>,
        inputs: Vec<Signal>,
        disturbances: Vec<Signal>,
        outputs: Vec<Signal>,
    ) -> Result<Self, ModelError> {
        let s = Self {
            a,
            b,
            e,
            e_rate,
            c,
            states,
            inputs,
            disturbances,
            outputs,
        };
        s.validate()?;
        Ok(s)
    }

    /// Checks that the matrices and the signal lists agree in size and that the names are
    /// non-empty and unique within each list.
    pub fn validate(&self) -> Result<(), ModelError> {
        let n = self.a.nrows();
        let shape = |m: &Mat| format!("{}×{}", m.nrows(), m.ncols());
        let need = |what: &'static str, ok: bool, expected: String, found: String| {
            if ok {
                Ok(())
            } else {
                Err(ModelError::Shape { what, expected, found })
            }
        };
        need("A", self.a.ncols() == n, format!("{n}×{n}"), shape(&self.a))?;
        need("B", self.b.nrows() == n, format!("{n} rows"), shape(&self.b))?;
        need("E", self.e.nrows() == n, format!("{n} rows"), shape(&self.e))?;
        need(
            "E_rate",
            self.e_rate.shape() == self.e.shape(),
            format!("the shape of E, {}", shape(&self.e)),
            shape(&self.e_rate),
        )?;
        need("C", self.c.ncols() == n, format!("{n} columns"), shape(&self.c))?;
        let count = |what: &'static str, list: &[Signal], k: usize| {
            need(
                what,
                list.len() == k,
                format!("{k} names"),
                format!("{} names", list.len()),
            )
        };
        count("the state list", &self.states, n)?;
        count("the input list", &self.inputs, self.b.ncols())?;
        count("the disturbance list", &self.disturbances, self.e.ncols())?;
        count("the output list", &self.outputs, self.c.nrows())?;
        check_names(&self.states, SignalKind::State)?;
        check_names(&self.inputs, SignalKind::Input)?;
        check_names(&self.disturbances, SignalKind::Disturbance)?;
        check_names(&self.outputs, SignalKind::Output)
    }

    /// Number of states.
    pub fn n(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs.
    pub fn m(&self) -> usize {
        self.b.ncols()
    }

    /// The index of the state named `name` (e.g. `x7`).
    pub fn state_index(&self, name: &str) -> Result<usize, UnknownSignal> {
        signal_index(&self.states, SignalKind::State, name)
    }
    /// The index of the input named `name` (e.g. `F_f`).
    pub fn input_index(&self, name: &str) -> Result<usize, UnknownSignal> {
        signal_index(&self.inputs, SignalKind::Input, name)
    }
    /// The index of the disturbance named `name` (e.g. `w_f`).
    pub fn disturbance_index(&self, name: &str) -> Result<usize, UnknownSignal> {
        signal_index(&self.disturbances, SignalKind::Disturbance, name)
    }
    /// The index of the output named `name` (e.g. `pitch`), i.e. its row of `C`.
    pub fn output_index(&self, name: &str) -> Result<usize, UnknownSignal> {
        signal_index(&self.outputs, SignalKind::Output, name)
    }

    /// The indices of the states marked as chassis states ([`Signal::chassis`]).
    pub fn chassis_states(&self) -> Vec<usize> {
        (0..self.states.len()).filter(|&i| self.states[i].chassis).collect()
    }

    /// Whether `mode` (of a matrix over this model's states, such as the closed loop
    /// `A − B·F1`) is a chassis mode: the state it lives in most ([`Mode::states`], largest
    /// first) is a chassis state. A mode with no state information is not. (The largest
    /// eigenvector entry depends on the states' units; [`Self::chassis_flags`] uses
    /// participation factors, which do not.)
    pub fn is_chassis_mode(&self, mode: &Mode) -> bool {
        mode.states
            .first()
            .is_some_and(|&(i, _)| self.states.get(i).is_some_and(|s| s.chassis))
    }

    /// The modes of `a`, a matrix over this model's states (the open loop `A`, or a closed
    /// loop `A − B·F1`), each with the states it lives in.
    pub fn modes_of(&self, a: &Mat) -> Vec<Mode> {
        let n = a.nrows();
        rideheight_equations::mode::describe(a, &Mat::identity(n, n), MODE_CLUSTER_TOL, None)
    }

    /// For each eigenvalue `(re, im)` in `eigenvalues` of `a` (a matrix over this model's
    /// states), whether it is an eigenvalue of a chassis mode: the chassis states carry at
    /// least half of its participation factors `p_k = |w_k·v_k|` (right and left eigenvectors
    /// `v`, `w` by inverse iteration; Pérez-Arriaga, Verghese & Schweppe, "Selective modal
    /// analysis", IEEE Trans. PAS 101 (1982)), which do not depend on the states' units (a
    /// force state in newtons does not outweigh a pitch in radians). Where the iteration
    /// cannot separate an eigenvalue (a repeated one), the nearest mode of
    /// [`Self::modes_of`] decides ([`Self::is_chassis_mode`]).
    pub fn chassis_flags(&self, a: &Mat, eigenvalues: &[(f64, f64)]) -> Vec<bool> {
        let modes = self.modes_of(a);
        let chassis = self.chassis_states();
        eigenvalues
            .iter()
            .map(|&(re, im)| match participation(a, re, im) {
                Some(p) => {
                    let total: f64 = p.iter().sum();
                    let on: f64 = chassis.iter().map(|&k| p[k]).sum();
                    total > 0.0 && on >= 0.5 * total
                }
                None => modes
                    .iter()
                    .min_by(|p, q| {
                        let dp = (p.re - re).hypot(p.im - im);
                        let dq = (q.re - re).hypot(q.im - im);
                        dp.total_cmp(&dq)
                    })
                    .is_some_and(|m| self.is_chassis_mode(m)),
            })
            .collect()
    }

    /// [`Self::validate`], as a panic: for models built in code, where a mismatch is a
    /// programming error. Prefer [`Self::new`].
    pub fn assert_consistent(&self) {
        if let Err(e) = self.validate() {
            panic!("inconsistent state-space model: {e}");
        }
    }
}

/// The participation factors `|w_k·v_k| / |w·v|` of the eigenvalue `re + i·im` of `a` (right
/// eigenvector `v`, left `w`, by two steps of inverse iteration at a shift just off the
/// eigenvalue), or `None` where they are not defined to working accuracy (a repeated or
/// defective eigenvalue: `|w·v|` vanishes against `‖w‖·‖v‖`).
fn participation(a: &Mat, re: f64, im: f64) -> Option<Vec<f64>> {
    use rideheight_equations::nalgebra::{Complex, DMatrix, DVector};
    let n = a.nrows();
    let ac: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    let lam = Complex::new(re, im);
    let shift = lam + Complex::new(1.0, 1.0) * (1e-9 * lam.norm().max(1e-6));
    let m = &ac - DMatrix::<Complex<f64>>::identity(n, n) * shift;
    let lu = m.clone().lu();
    let lut = m.adjoint().lu();
    let start = DVector::<Complex<f64>>::from_fn(n, |i, _| Complex::new(1.0 + 0.37 * i as f64, 0.11 * i as f64));
    type Vc = DVector<Complex<f64>>;
    let iterate = |f: &dyn Fn(&Vc) -> Option<Vc>| {
        let mut v = start.clone();
        for _ in 0..2 {
            v = f(&v)?;
            let nv = v.norm();
            if !(nv.is_finite() && nv > 0.0) {
                return None;
            }
            v /= Complex::new(nv, 0.0);
        }
        Some(v)
    };
    let v = iterate(&|x| lu.solve(x))?;
    let w = iterate(&|x| lut.solve(x))?;
    // w holds the left eigenvector's conjugate (a solve with the adjoint).
    let p: Vec<f64> = (0..n).map(|k| (w[k].conj() * v[k]).norm()).collect();
    let dot = (0..n).map(|k| w[k].conj() * v[k]).sum::<Complex<f64>>().norm();
    (dot > 1e-8).then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> StateSpace {
        StateSpace {
            a: Mat::zeros(2, 2),
            b: Mat::zeros(2, 1),
            e: Mat::zeros(2, 1),
            e_rate: Mat::zeros(2, 1),
            c: Mat::zeros(1, 2),
            states: vec![Signal::new("x1", "m", "position"), Signal::new("x2", "m/s", "velocity")],
            inputs: vec![Signal::new("F", "N", "force")],
            disturbances: vec![Signal::new("w", "m", "road")],
            outputs: vec![Signal::new("pos", "m", "position")],
        }
    }

    #[test]
    fn new_checks_sizes_and_names() {
        let s = small();
        let parts = |s: StateSpace| {
            StateSpace::new(
                s.a,
                s.b,
                s.e,
                s.e_rate,
                s.c,
                s.states,
                s.inputs,
                s.disturbances,
                s.outputs,
            )
        };
        assert!(parts(small()).is_ok());
        let mut bad = s.clone();
        bad.c = Mat::zeros(1, 3);
        assert_eq!(
            parts(bad).unwrap_err().to_string(),
            "C is 1×3, but the model needs 2 columns"
        );
        let mut bad = s.clone();
        bad.outputs.push(Signal::new("vel", "m/s", "velocity"));
        assert_eq!(
            parts(bad).unwrap_err().to_string(),
            "the output list is 2 names, but the model needs 1 names"
        );
        let mut bad = s.clone();
        bad.states[1].name = "x1".into();
        assert_eq!(
            parts(bad).unwrap_err(),
            ModelError::DuplicateName {
                kind: SignalKind::State,
                name: "x1".into(),
                first: 0,
                second: 1
            }
        );
        let mut bad = s.clone();
        bad.inputs[0].name = " ".into();
        assert_eq!(parts(bad).unwrap_err().to_string(), "input 0 has no name");
        let mut bad = s;
        bad.e_rate = Mat::zeros(2, 2);
        assert!(matches!(parts(bad), Err(ModelError::Shape { what: "E_rate", .. })));
    }

    #[test]
    #[should_panic(expected = "inconsistent state-space model: A is 2×3")]
    fn assert_consistent_panics_with_the_reason() {
        let mut s = small();
        s.a = Mat::zeros(2, 3);
        s.assert_consistent();
    }

    #[test]
    fn lookup_by_name() {
        let s = small();
        assert_eq!(s.state_index("x2"), Ok(1));
        assert_eq!(s.input_index("F"), Ok(0));
        assert_eq!(s.disturbance_index("w"), Ok(0));
        assert_eq!(s.output_index("pos"), Ok(0));
    }

    #[test]
    fn unknown_name_lists_the_known_ones() {
        let e = small().state_index("x7").unwrap_err();
        assert_eq!(e.kind, SignalKind::State);
        assert_eq!(e.name, "x7");
        assert_eq!(e.known, ["x1", "x2"]);
        assert_eq!(
            e.to_string(),
            "the model has no state named \"x7\"; its states are x1, x2"
        );
        let e = small().output_index("pitch").unwrap_err();
        assert!(
            e.to_string().contains("no output named \"pitch\"; its outputs are pos"),
            "{e}"
        );
    }
}
