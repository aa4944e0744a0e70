//! The paper's optimisation problem for one body mass (ESM 1.3; MODEL.md C19): the swimmer
//! model seen through the optimiser's [`Problem`] contract.
//!
//! * Variables, in the optimiser's coordinates: `[log10 Re, ĥ_T/L, R0, R1, D/L, B/L, C0, C1, C2]`
//!   (the ESM bounds log Re, not Re), inside the box of `pipeline.yaml` (C19's by default).
//! * Objectives (all minimised): the Pareto pair `(−Ũ, COT~)` with `Ũ = U/(0.50 m^0.27)` and
//!   `COT~ = COT/(0.33 m^−0.24)`, or a single objective for the alternative runs (Fig. 2's C_P^M
//!   and C_P^T lines, and the CMA-ES cross-checks of ESM 1.3.1).
//! * Constraint violation: `viol_max` of C18; a swimmer that cannot be evaluated is reported as
//!   unevaluable (ranked last by the optimisers).
//! * Integrity (S.10, `r > 0` and `d ≥ d0`) is the cheap admissibility test used to resample
//!   offspring.

use crate::model::{Model, Outputs};
use crate::optim::problem::{Evaluation, Problem};

/// Box bounds of the nine variables in optimiser coordinates (C19).
#[derive(Debug, Clone, PartialEq)]
pub struct SwimmerBounds {
    pub lower: [f64; 9],
    pub upper: [f64; 9],
}

impl Default for SwimmerBounds {
    /// C19: `log10 Re ∈ [2, 8.5]`, `ĥ_T/L ∈ [0.002, 0.4]`, `R0, R1 ∈ [−1.5, 1.5]`,
    /// `D/L, B/L ∈ [0.01, 0.5]`, `C_n ∈ [−1.5, 1.5]`.
    fn default() -> Self {
        Self {
            lower: [2.0, 0.002, -1.5, -1.5, 0.01, 0.01, -1.5, -1.5, -1.5],
            upper: [8.5, 0.4, 1.5, 1.5, 0.5, 0.5, 1.5, 1.5, 1.5],
        }
    }
}

impl SwimmerBounds {
    /// A point drawn uniformly from the box (log10 Re uniform), returned as the model's
    /// variables ξ (Re itself, C2): for tests, benchmarks and examples.
    pub fn sample_variables(&self, rng: &mut impl rand::Rng) -> [f64; 9] {
        let mut x = [0.0; 9];
        for (i, v) in x.iter_mut().enumerate() {
            *v = rng.random_range(self.lower[i]..self.upper[i]);
        }
        SwimmerProblem::variables(&x)
    }
}

/// What is optimised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SwimmerObjective {
    /// Maximise Ũ and minimise COT~ (the paper's study).
    SpeedAndCost,
    /// Maximise Ũ alone.
    Speed,
    /// Minimise COT~ alone.
    Cost,
    /// Minimise C_P^M = P_mech/P0 (Fig. 2, cyan).
    PowerCoefficientMech,
    /// Minimise C_P^T = P_musc/P0 (Fig. 2, green).
    PowerCoefficientMusc,
}

impl SwimmerObjective {
    /// Number of objectives.
    pub fn count(self) -> usize {
        match self {
            Self::SpeedAndCost => 2,
            _ => 1,
        }
    }

    /// The minimised objective values from an evaluation's outputs.
    pub fn values(self, o: &Outputs) -> Vec<f64> {
        match self {
            Self::SpeedAndCost => vec![-o.speed_norm, o.cost_of_transport_norm],
            Self::Speed => vec![-o.speed_norm],
            Self::Cost => vec![o.cost_of_transport_norm],
            Self::PowerCoefficientMech => vec![o.power_coefficient_mech],
            Self::PowerCoefficientMusc => vec![o.power_coefficient_musc],
        }
    }
}

/// The optimisation problem for a swimmer of mass `mass` \[kg\].
#[derive(Debug, Clone)]
pub struct SwimmerProblem {
    pub model: Model,
    pub mass: f64,
    pub objective: SwimmerObjective,
    bounds: SwimmerBounds,
}

impl SwimmerProblem {
    pub fn new(
        model: Model,
        mass: f64,
        bounds: SwimmerBounds,
        objective: SwimmerObjective,
    ) -> Self {
        Self {
            model,
            mass,
            objective,
            bounds,
        }
    }

    /// The paper's problem (paper constants, C19 box, U and COT) for mass `m`.
    pub fn paper(mass: f64) -> Self {
        Self::new(
            Model::paper(),
            mass,
            SwimmerBounds::default(),
            SwimmerObjective::SpeedAndCost,
        )
    }

    /// The model's variables ξ from optimiser coordinates (Re = 10^x0).
    pub fn variables(x: &[f64]) -> [f64; 9] {
        let mut xi = [0.0; 9];
        xi.copy_from_slice(&x[..9]);
        xi[0] = 10f64.powf(x[0]);
        xi
    }

    /// Full evaluation of a point in optimiser coordinates.
    pub fn outputs(&self, x: &[f64]) -> Result<Outputs, crate::model::EvalError> {
        self.model.evaluate(self.mass, &Self::variables(x))
    }
}

impl Problem for SwimmerProblem {
    fn dim(&self) -> usize {
        9
    }

    fn n_objectives(&self) -> usize {
        self.objective.count()
    }

    fn lower(&self) -> &[f64] {
        &self.bounds.lower
    }

    fn upper(&self) -> &[f64] {
        &self.bounds.upper
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        match self.outputs(x) {
            Ok(o) => Evaluation {
                objectives: self.objective.values(&o),
                violation: o.viol_max,
                evaluable: true,
            },
            Err(_) => Evaluation::unevaluable(self.n_objectives()),
        }
    }

    fn is_admissible(&self, x: &[f64]) -> bool {
        let xi = Self::variables(x);
        let (viol_r, viol_d) = self.model.integrity_violations(&xi);
        viol_r < 0.0 && viol_d <= 0.0
    }
}
