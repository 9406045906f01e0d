//! The paper's study (Metz & Maddock 1986, section 4): the four weight ratios, the dense
//! sweep for the pole map, the road and initial-pitch responses, and the claims.

use crate::StudyError;
use crate::claims::{Claim, ClaimInputs, DesignNumbers, SweepNumbers, check_inputs};
pub use crate::claims::{RoadSummary, THETA0};
use crate::scenario::{Metrics, Response, Scenario, run};
use crate::sweep::{SweepPoint, logspace, sweep};
use rideheight_control::{Mat, Regulator, StateSpace, UnknownSignal, Weights, design_lqr_feedforward};
use rideheight_vehicle::halfcar::{CPDP_OUTPUT, FRONT_UNSPRUNG_STATE, PITCH_OUTPUT, REAR_UNSPRUNG_STATE};
use rideheight_vehicle::{HalfCarParams, MatrixSource, model_from, road_filter};

/// The paper's four QR ratios.
pub const PAPER_RHOS: [f64; 4] = [1e0, 1e3, 1e6, 1e9];
/// Road sine frequencies (Hz) for the road-input check, ±1 in amplitude.
pub const ROAD_FREQUENCIES: [f64; 6] = [0.5, 1.0, 2.0, 5.0, 10.0, 20.0];

/// Options of a study run.
#[derive(Clone, Debug)]
pub struct StudyOptions {
    /// Matrices from the parameters or as printed.
    pub source: MatrixSource,
    /// Time step (s) of every simulation.
    pub step: f64,
    /// Duration of the initial-pitch response (s).
    pub duration: f64,
    /// Number of ρ in the dense sweep.
    pub sweep_points: usize,
}

impl Default for StudyOptions {
    fn default() -> Self {
        Self {
            source: MatrixSource::Derived,
            step: 1e-3,
            duration: 10.0,
            sweep_points: 200,
        }
    }
}

impl RoadSummary {
    fn of(label: String, sys: &StateSpace, r: &Response) -> Result<Self, UnknownSignal> {
        let y = |name: &str| sys.output_index(name).map(|i| r.y.row(i).amax());
        let x = |name: &str| sys.state_index(name).map(|i| r.x.row(i).amax());
        Ok(Self {
            scenario: label,
            max_cpdp: y(CPDP_OUTPUT)?,
            max_pitch: y(PITCH_OUTPUT)?,
            max_force: r.u.amax(),
            max_unsprung: x(FRONT_UNSPRUNG_STATE)?.max(x(REAR_UNSPRUNG_STATE)?),
        })
    }
}

/// One of the four designs with its responses.
pub struct DesignRun {
    /// ρ.
    pub rho: f64,
    /// The regulator.
    pub reg: Regulator,
    /// The initial-pitch response.
    pub initial: Response,
    /// Its metrics.
    pub metrics: Metrics,
    /// Road-sine summaries (one per frequency).
    pub road: Vec<RoadSummary>,
    /// Responses kept for figures: 5 Hz sine, step, bump, white-noise road.
    pub road_examples: Vec<(Scenario, Response)>,
}

/// The whole study.
pub struct PaperStudy {
    /// The car.
    pub car: HalfCarParams,
    /// Which matrices.
    pub source: MatrixSource,
    /// The plant.
    pub sys: StateSpace,
    /// The road filter.
    pub a_d: Mat,
    /// The four designs.
    pub designs: Vec<DesignRun>,
    /// The dense sweep.
    pub sweep: Vec<SweepPoint>,
    /// The claims, checked.
    pub claims: Vec<Claim>,
    /// Options used.
    pub options: StudyOptions,
}

impl ClaimInputs {
    /// Gathers the inputs from a study's results on the model `sys` (which tells the chassis
    /// modes: [`StateSpace::is_chassis_mode`]).
    pub fn from_results(sys: &StateSpace, designs: &[DesignRun], sweep: &[SweepPoint]) -> Self {
        Self {
            designs: designs
                .iter()
                .map(|d| DesignNumbers {
                    rho: d.rho,
                    metrics: d.metrics.clone(),
                    road: d.road.clone(),
                    f1_norm: d.reg.f1.norm(),
                    f2_max: d.reg.f2.amax(),
                })
                .collect(),
            sweep: sweep
                .iter()
                .map(|p| {
                    let f1 = Mat::from_fn(sys.m(), sys.n(), |i, j| p.f1[i][j]);
                    let poles: Vec<(f64, f64)> = p.poles.iter().map(|e| (e[0], e[1])).collect();
                    SweepNumbers {
                        rho: p.rho,
                        f1: p.f1.iter().flatten().copied().collect(),
                        f2_max: p.f2.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs())),
                        poles: p.poles.clone(),
                        chassis: sys.chassis_flags(&(&sys.a - &sys.b * f1), &poles),
                    }
                })
                .collect(),
        }
    }
}

/// Checks every claim.
pub fn check_all(sys: &StateSpace, designs: &[DesignRun], sweep: &[SweepPoint]) -> Vec<Claim> {
    check_inputs(&ClaimInputs::from_results(sys, designs, sweep))
}

/// Runs the study; `progress(done, total)` reports the sweep.
pub fn run_study(
    car: &HalfCarParams,
    opts: &StudyOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<PaperStudy, StudyError> {
    run_study_on(car, model_from(car, opts.source), opts, progress)
}

/// [`run_study`] on a given model of the car (the paper's states and inputs; e.g. the car on
/// the paper's linear aero map, [`rideheight_vehicle::aero::linearise`]): `car` gives the
/// road filter, the wheelbase and the speed.
pub fn run_study_on(
    car: &HalfCarParams,
    sys: StateSpace,
    opts: &StudyOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<PaperStudy, StudyError> {
    let a_d = road_filter(car);
    let delay = car.wheelbase() / car.speed;
    let mut designs = Vec::new();
    for &rho in &PAPER_RHOS {
        let reg = design_lqr_feedforward(&sys, &a_d, &Weights::rho(rho, 2, 2))?;
        let initial = run(
            &sys,
            &a_d,
            &reg,
            &Scenario::InitialPitch { theta0: THETA0 },
            opts.duration,
            opts.step,
        )?;
        let metrics = Metrics::of(&initial, THETA0);
        let mut road = Vec::new();
        let mut road_examples = Vec::new();
        for &f in &ROAD_FREQUENCIES {
            let sc = Scenario::RoadSine {
                amplitude: 0.0254,
                frequency: f,
                delay,
            };
            let r = run(&sys, &a_d, &reg, &sc, 2.0, opts.step)?;
            road.push(RoadSummary::of(sc.label(), &sys, &r)?);
            if f == 5.0 {
                road_examples.push((sc, r));
            }
        }
        for sc in [
            Scenario::RoadStep { height: 0.0254, delay },
            Scenario::RoadBump {
                height: 0.0254,
                duration: 0.05,
                delay,
            },
            Scenario::WhiteNoiseRoad { rms: 0.01, seed: 1983 },
        ] {
            let r = run(&sys, &a_d, &reg, &sc, 2.0, opts.step)?;
            road.push(RoadSummary::of(sc.label(), &sys, &r)?);
            road_examples.push((sc, r));
        }
        designs.push(DesignRun {
            rho,
            reg,
            initial,
            metrics,
            road,
            road_examples,
        });
    }
    let rhos = logspace(1e0, 1e9, opts.sweep_points);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let total = rhos.len();
    let points = sweep(&sys, &a_d, &rhos, None, &|| {
        let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress(d, total);
    })?;
    let sweep: Vec<SweepPoint> = points.into_iter().map(|(p, _)| p).collect();
    let claims = check_all(&sys, &designs, &sweep);
    Ok(PaperStudy {
        car: car.clone(),
        source: opts.source,
        sys,
        a_d,
        designs,
        sweep,
        claims,
        options: opts.clone(),
    })
}
