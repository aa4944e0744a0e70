//! The study's artefacts as the checks read them ([`Study`]): what the report stage loads from
//! the stores' frames (`src/figures/report/load.rs`), and what the tests build by hand.

use std::collections::BTreeMap;

/// One organism: its nine model variables ξ (order of `model::VARIABLE_NAMES`: Re, hT_over_L,
/// R0, R1, D_over_L, B_over_L, C0, C1, C2) and the C20 outputs the checks read ([`QUANTITIES`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Organism {
    pub xi: [f64; 9],
    pub q: BTreeMap<String, f64>,
    /// C20 `feasible` and no violation.
    pub feasible: bool,
    /// The actual lateral motion amplitude |H(x)|/L after the boundary correction and with
    /// recoil, as `(x/L, |H|/L)` at the body's interior nodes (computed with the model for the
    /// two optima of each Π(m) only; empty otherwise).
    pub lateral: Vec<(f64, f64)>,
}

impl Organism {
    /// A C20 output (NaN when absent).
    pub fn get(&self, name: &str) -> f64 {
        self.q.get(name).copied().unwrap_or(f64::NAN)
    }
}

/// The C20 outputs an [`Organism`] carries.
pub const QUANTITIES: [&str; 23] = [
    "U",
    "COT",
    "Re",
    "T",
    "L",
    "U_over_L",
    "U_norm",
    "COT_norm",
    "stride_over_L",
    "hT_total_over_L",
    "hT_param_over_L",
    "mu_max",
    "vr_max",
    "eta_muscle",
    "eta_local_max",
    "eta_hydro_over_musc",
    "eta_thrust_over_musc",
    "D_over_L",
    "B_over_L",
    "C_P_M",
    "C_P_T",
    "viol_d",
    "viol_max",
];

/// One MO-CMA-ES run (a `sweep[m, seed]` instance).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SweepRun {
    pub seed: u64,
    /// The optimiser coordinates (log10 Re, then ξ without Re) of the feasible members of the
    /// final population.
    pub feasible_coordinates: Vec<[f64; 9]>,
    /// Size of the final population.
    pub population: usize,
    /// Generations of the run.
    pub generations: u64,
    /// The logged (generation, hypervolume) pairs.
    pub hypervolume: Vec<(u64, f64)>,
    /// The logged (generation, largest U [m/s] of the feasible members) pairs (interface 3;
    /// empty when the log has no `u_max`).
    pub u_max: Vec<(u64, f64)>,
    /// The logged (generation, smallest COT of the feasible members) pairs (`cot_min`).
    pub cot_min: Vec<(u64, f64)>,
    /// Per sampled generation (`samples`): (generation, members, feasible members).
    pub samples: Vec<(u64, usize, usize)>,
}

/// One row of an `alternatives[m]` `check` frame (interface 1).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CheckRow {
    /// Π(m)'s end: max U [m/s] or min COT.
    pub pi: f64,
    pub independent: f64,
    pub polish: f64,
    pub best: f64,
    /// Relative improvement over Π, positive = CMA-ES better.
    pub gain_independent: f64,
    pub gain_polish: f64,
    pub gain_best: f64,
    pub independent_evaluations: u64,
    pub polish_evaluations: u64,
    pub independent_feasible: bool,
    pub polish_feasible: bool,
}

/// The CMA-ES cross-check of one mass: the `U` and `COT` rows of `check`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CmaesCheck {
    pub u: Option<CheckRow>,
    pub cot: Option<CheckRow>,
}

/// The spread of one per-mass metric over the seeds' own fronts (interface 2).
pub use crate::stages::spread::Spread;

/// Everything about one mass.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MassData {
    /// Body mass \[kg\].
    pub m: f64,
    /// Π(m), ascending U (COT-optimal end first).
    pub front: Vec<Organism>,
    /// Row of the U-optimal organism in `front`.
    pub u_opt: Option<usize>,
    /// Row of the COT-optimal organism in `front`.
    pub cot_opt: Option<usize>,
    /// The single-objective CMA-ES optimum per objective (`C_P_M`, `C_P_T`, `U`, `COT`): the best
    /// over all its runs.
    pub alternatives: BTreeMap<String, Organism>,
    /// The `check` frame of `alternatives[m]`, when the run has one.
    pub check: Option<CmaesCheck>,
    /// Each seed's own U-optimal and COT-optimal organism (`seed_optima`), by (seed, optimum).
    pub seed_optima: Vec<(u64, Opt, Organism)>,
    /// `front[m]`'s `summary.json` `seed_spread`, by metric name (`U-optimal U`, …).
    pub seed_spread: BTreeMap<String, Spread>,
    /// The sweep runs of this mass.
    pub sweeps: Vec<SweepRun>,
}

impl MassData {
    /// The U-optimal (`Opt::U`) or COT-optimal organism.
    pub fn opt(&self, o: Opt) -> Option<&Organism> {
        let i = match o {
            Opt::U => self.u_opt,
            Opt::Cot => self.cot_opt,
        }?;
        self.front.get(i)
    }

    /// A quantity of an optimum (NaN without it).
    pub fn opt_value(&self, o: Opt, q: &str) -> f64 {
        self.opt(o).map_or(f64::NAN, |x| x.get(q))
    }

    /// The spread of quantity `q` of optimum `o` over the seeds: from the seeds' own optima when
    /// the run stored them, else from `seed_spread`; `None` with fewer than two seeds.
    pub fn spread(&self, o: Opt, q: &str) -> Option<Spread> {
        let own = Spread::of(
            self.seed_optima
                .iter()
                .filter(|(_, oo, _)| *oo == o)
                .map(|(_, _, x)| x.get(q)),
        );
        let s = if own.n_seeds == 0 {
            *self.seed_spread.get(&format!("{} {q}", o.label()))?
        } else {
            own
        };
        (s.n_seeds >= 2 && s.min.is_finite() && s.max.is_finite()).then_some(s)
    }
}

/// Which extreme of Π(m).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Opt {
    U,
    Cot,
}

impl Opt {
    /// Both, U-optimal first.
    pub const BOTH: [Opt; 2] = [Opt::U, Opt::Cot];

    /// The allometry artefacts' name of the optimum.
    pub fn name(self) -> &'static str {
        match self {
            Opt::U => "u_opt",
            Opt::Cot => "cot_opt",
        }
    }

    /// The metric prefix of `swimopt diff` (`U-optimal`, `COT-optimal`).
    pub fn label(self) -> &'static str {
        match self {
            Opt::U => "U-optimal",
            Opt::Cot => "COT-optimal",
        }
    }
}

/// One row of the allometry `fits` artefact.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    pub optimum: String,
    pub quantity: String,
    pub segment: String,
    pub n: u64,
    pub exponent: f64,
    pub exponent_lo: f64,
    pub exponent_hi: f64,
    pub prefactor: f64,
    pub r2: f64,
}

impl Fit {
    /// The fitted law a m^b at `m`.
    pub fn at(&self, m: f64) -> f64 {
        self.prefactor * m.powf(self.exponent)
    }
}

/// One row of the allometry `empirical` artefact.
#[derive(Debug, Clone, PartialEq)]
pub struct EmpiricalFit {
    pub optimum: String,
    pub segment: String,
    pub quantity: String,
    pub law: String,
    pub law_exponent: f64,
    pub exponent: f64,
    pub exponent_lo: f64,
    pub exponent_hi: f64,
    pub mean_log10_ratio: f64,
}

/// One row of the similarity `matches` artefact, with the size of the matched front.
#[derive(Debug, Clone, PartialEq)]
pub struct Match {
    pub outline: String,
    pub species: String,
    pub s: f64,
    pub m: f64,
    pub front_row: u64,
    pub front_size: u64,
}

/// One NSGA-II comparison (an `nsga2[m]` instance).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Nsga2Comparison {
    pub m: f64,
    pub mocmaes_evaluations: u64,
    pub mocmaes_hypervolume: f64,
    /// NSGA-II at the end of its run.
    pub nsga2_evaluations: u64,
    pub nsga2_hypervolume: f64,
    /// NSGA-II when it had used as many evaluations as MO-CMA-ES (the `nsga2_equal` row; the
    /// end of the run when it never got that far).
    pub equal_evaluations: u64,
    pub equal_hypervolume: f64,
    /// NSGA-II's population and generations.
    pub population: u64,
    pub generations: u64,
    /// The ends of NSGA-II's final front: max U [m/s], min COT.
    pub nsga2_u_max: f64,
    pub nsga2_cot_min: f64,
}

/// One sensitivity run (`sensitivity[m]`'s `runs`): a CMA-ES optimisation of one objective over
/// a subset of the variables, the others fixed at Π(m)'s optimum for that objective.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityRun {
    pub m: f64,
    pub subset: String,
    pub variables: String,
    /// `U` or `COT`.
    pub objective: String,
    /// Π(m)'s end: max U or min COT.
    pub pi: f64,
    /// The best value found over the subset.
    pub value: f64,
    /// Relative shortfall against Π, positive = sub-optimal: (pi − x)/pi for U, (x − pi)/pi
    /// for COT.
    pub shortfall: f64,
    pub feasible: bool,
    /// Largest |Δ| of the optimised variables from Π's optimum, normalised by the box.
    pub variable_shift: f64,
}

/// A species outline of `data/outlines/`, sampled at `samples + 1` equally spaced x/L.
#[derive(Debug, Clone, PartialEq)]
pub struct OutlineData {
    pub stem: String,
    pub species: String,
    /// A fish (not the whale): the bodies ESM 1.1 calls fish-like.
    pub fish: bool,
    /// Height d_r/L at x/L = k/n, k = 0..=n.
    pub height: Vec<f64>,
    /// Specimen length \[m\] when the file gives one.
    pub length_m: Option<f64>,
}

/// A measured value of an animal (from `data/`, the figures' overlay loader).
#[derive(Debug, Clone, PartialEq)]
pub struct DataPoint {
    /// The data set (e.g. `catshark`, `rainbow trout`).
    pub set: String,
    pub fish: bool,
    /// Body mass \[kg\] (measured or from m = 12.62 L^3.11).
    pub m: f64,
    /// C20 name of the quantity (`T`, `U_over_L`).
    pub quantity: String,
    pub value: f64,
    pub source: String,
}

/// ESM Fig. S4's series: the relative differences Δ_χ(N) of the corrected motion and its first
/// four derivatives between orders N − 1 and N.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MotionConvergence {
    pub orders: Vec<usize>,
    pub delta: Vec<Vec<f64>>,
}

/// The study's artefacts as the checks read them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Study {
    /// Per mass, ascending m.
    pub masses: Vec<MassData>,
    /// (R_T)_U-opt and (R_T)_COT-opt \[kg\], from the allometry `transitions`.
    pub rt_u: Option<[f64; 2]>,
    pub rt_cot: Option<[f64; 2]>,
    /// The allometry's R_T band: Re ∈ [(1 − rt_margin) Re_cr, Re_cr].
    pub rt_margin: f64,
    /// The model's critical Reynolds number (S.11).
    pub re_cr: f64,
    pub fits: Vec<Fit>,
    pub empirical: Vec<EmpiricalFit>,
    /// The optimisation box in optimiser coordinates (log10 Re first), [lower, upper].
    pub bounds: [[f64; 2]; 9],
    /// The model's maximum local muscle efficiency (`muscle::maximum_local_efficiency`).
    pub eta_local_bound: f64,
    /// The minimum height of S.10, d0 = d0_fraction D (1 − e^(−d0_decay x/L)).
    pub d0_fraction: f64,
    pub d0_decay: f64,
    pub matches: Vec<Match>,
    pub nsga2: Vec<Nsga2Comparison>,
    pub sensitivity: Vec<SensitivityRun>,
    pub outlines: Vec<OutlineData>,
    pub data: Vec<DataPoint>,
    pub motion_convergence: Option<MotionConvergence>,
}

impl Study {
    /// The masses with a non-empty Π.
    pub fn nonempty(&self) -> impl Iterator<Item = &MassData> {
        self.masses
            .iter()
            .filter(|d| d.u_opt.is_some() && d.cot_opt.is_some())
    }

    /// The fit of (optimum, quantity, segment).
    pub fn fit(&self, optimum: &str, quantity: &str, segment: &str) -> Option<&Fit> {
        self.fits
            .iter()
            .find(|f| f.optimum == optimum && f.quantity == quantity && f.segment == segment)
    }

    /// R_T of an optimum.
    pub fn rt(&self, o: Opt) -> Option<[f64; 2]> {
        match o {
            Opt::U => self.rt_u,
            Opt::Cot => self.rt_cot,
        }
    }
}
