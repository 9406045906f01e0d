//! Continuous-time state-space systems `x' = A·x + B·u + E·w + E_rate·ẇ`, `y = C·x`, with
//! named signals.

use crate::Mat;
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
}

impl Signal {
    /// A signal from its parts.
    pub fn new(name: &str, unit: &str, description: &str) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
            description: description.into(),
        }
    }
}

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
    /// Number of states.
    pub fn n(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs.
    pub fn m(&self) -> usize {
        self.b.ncols()
    }

    /// Checks that the matrices and names agree in size (a programming error otherwise).
    pub fn assert_consistent(&self) {
        let n = self.n();
        assert_eq!(self.a.ncols(), n);
        assert_eq!(self.b.nrows(), n);
        assert_eq!(self.e.nrows(), n);
        assert_eq!(self.e_rate.shape(), self.e.shape());
        assert_eq!(self.c.ncols(), n);
        assert_eq!(self.states.len(), n);
        assert_eq!(self.inputs.len(), self.b.ncols());
        assert_eq!(self.disturbances.len(), self.e.ncols());
        assert_eq!(self.outputs.len(), self.c.nrows());
    }
}
