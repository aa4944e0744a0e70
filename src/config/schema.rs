//! The serde mirror of `pipeline.yaml`: every section with `deny_unknown_fields`, defaults = the
//! paper's settings. Each section `X` has a partial twin `XOverride` (every field optional) that a
//! profile uses to override single fields of the base config.
//!
//! Units and meanings are documented on each field and in the README ("pipeline.yaml").

use crate::model::constants::{
    CorrectionConstants, ModelConstants, RootChoice, TailAmplitudeUnits,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The optimiser-coordinate name of variable 0 (the others are the model's own variables).
pub const LOG10_RE: &str = "log10_Re";

/// The variable columns of the population table, optimiser coordinates first (the names
/// `stages.sensitivity.subsets` takes).
pub fn variable_columns() -> Vec<&'static str> {
    let mut v = vec![LOG10_RE];
    v.extend(crate::model::swimmer::VARIABLE_NAMES.iter().skip(1));
    v
}

/// Defines a config section struct (all fields defaulted, unknown keys denied), its override
/// twin (all fields optional) and `apply`, which copies the override's set fields.
macro_rules! section {
    (
        $(#[$sm:meta])*
        $name:ident / $over:ident {
            $( $(#[$fm:meta])* $field:ident : $ty:ty = $default:expr, )*
        }
        $( nested { $( $(#[$nm:meta])* $nfield:ident : $nty:ident / $nover:ident, )* } )?
    ) => {
        $(#[$sm])*
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct $name {
            $( $(#[$fm])* pub $field: $ty, )*
            $( $( $(#[$nm])* pub $nfield: $nty, )* )?
        }

        impl Default for $name {
            fn default() -> Self {
                Self {
                    $( $field: $default, )*
                    $( $( $nfield: <$nty>::default(), )* )?
                }
            }
        }

        #[doc = concat!("Profile override of [`", stringify!($name), "`]: only the fields set are applied.")]
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $over {
            $( $(#[$fm])* #[serde(default, skip_serializing_if = "Option::is_none")] pub $field: Option<$ty>, )*
            $( $( $(#[$nm])* #[serde(default, skip_serializing_if = "Option::is_none")] pub $nfield: Option<$nover>, )* )?
        }

        impl $name {
            /// Apply a profile override in place.
            pub fn apply(&mut self, o: &$over) {
                $( if let Some(v) = &o.$field { self.$field = v.clone(); } )*
                $( $( if let Some(v) = &o.$nfield { self.$nfield.apply(v); } )* )?
            }
        }
    };
}

/// A closed interval `[lo, hi]`.
pub type Range = [f64; 2];

section! {
    /// `bounds:` the optimisation box (MODEL.md C19). Each entry is `[lower, upper]`.
    Bounds / BoundsOverride {
        /// log10 of the Reynolds number Re = U L/ν [-].
        #[serde(rename = "log10_Re")]
        log10_re: Range = [2.0, 8.5],
        /// Tail amplitude ĥ_T/L of the parametrised envelope [-] (C2).
        #[serde(rename = "hT_over_L")]
        ht_over_l: Range = [0.002, 0.4],
        /// Envelope coefficient R0 [-] (C3).
        #[serde(rename = "R0")]
        r0: Range = [-1.5, 1.5],
        /// Envelope coefficient R1 [-] (C3).
        #[serde(rename = "R1")]
        r1: Range = [-1.5, 1.5],
        /// Tail height D/L [-] (C4).
        #[serde(rename = "D_over_L")]
        d_over_l: Range = [0.01, 0.5],
        /// Maximum width B/L [-] (C4).
        #[serde(rename = "B_over_L")]
        b_over_l: Range = [0.01, 0.5],
        /// Shape coefficient C0 [-] (C4).
        #[serde(rename = "C0")]
        c0: Range = [-1.5, 1.5],
        /// Shape coefficient C1 [-] (C4).
        #[serde(rename = "C1")]
        c1: Range = [-1.5, 1.5],
        /// Shape coefficient C2 [-] (C4).
        #[serde(rename = "C2")]
        c2: Range = [-1.5, 1.5],
    }
}

section! {
    /// `masses:` the body masses m \[kg\]. Either the generator m = 10^(log10_a + b) for every
    /// `log10_a` and every integer b in `b_from ..= b_to` (the paper's 40), or an explicit `list`,
    /// which, when non-empty, replaces the generator.
    Masses / MassesOverride {
        /// The values of log10 a [-].
        log10_a: Vec<f64> = vec![0.0, 0.25, 0.5, 0.75],
        /// The first decade exponent b.
        b_from: i32 = -3,
        /// The last decade exponent b (inclusive).
        b_to: i32 = 6,
        /// Explicit masses \[kg\]; when non-empty, used instead of the generator.
        list: Vec<f64> = Vec::new(),
    }
}

/// The multi-objective optimiser.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Algorithm {
    /// MO-CMA-ES (Igel, Hansen & Roth 2007), the paper's optimiser.
    #[serde(rename = "mo-cma-es")]
    MoCmaEs,
}

/// Success definition of the MO-CMA-ES step-size rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SuccessRule {
    /// An offspring is successful if it is selected into the next population (Voß et al. 2010).
    Population,
    /// An offspring is successful if it dominates its parent (Igel et al. 2007).
    Individual,
}

/// Which factor multiplies C in the covariance update of the MO-CMA-ES when the smoothed
/// success rate is above p_thresh (`optim::mocmaes::CovarianceVariant`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CovarianceUpdate {
    /// Igel, Hansen & Roth 2007, Algorithm 2: `1 − c_cov + c_cov c_c (2 − c_c)` (the paper's).
    Paper,
    /// `1 − c_cov + c_c (2 − c_c)`, as in DEAP's and Shark's code.
    DeapShark,
}

/// How the hypervolume reference point is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferencePolicy {
    /// The nadir of the front, moved outwards by `margin` times the front's extent.
    NadirMargin,
    /// The fixed point `point` (normalised objectives: [-Ũ, COT~]).
    Fixed,
}

section! {
    /// Hypervolume reference point.
    ReferencePoint / ReferencePointOverride {
        /// The policy.
        policy: ReferencePolicy = ReferencePolicy::NadirMargin,
        /// Relative margin for `nadir_margin` [-].
        margin: f64 = 0.1,
        /// The point for `fixed`, in minimised normalised objectives [-Ũ, COT~].
        point: [f64; 2] = [0.0, 10.0],
    }
}

section! {
    /// `optimiser:` settings of the sweep's MO-CMA-ES (ESM 1.3).
    Optimiser / OptimiserOverride {
        /// The algorithm.
        algorithm: Algorithm = Algorithm::MoCmaEs,
        /// Population size μ = λ (parents = offspring per generation).
        population: usize = 500,
        /// Number of generations.
        generations: usize = 500,
        /// Initial step size σ0, in normalised coordinates (the box mapped to [0, 1]^9) [-].
        sigma0: f64 = 0.3,
        /// Success definition for the step-size rule.
        success_rule: SuccessRule = SuccessRule::Population,
        /// Covariance-update variant.
        covariance_update: CovarianceUpdate = CovarianceUpdate::Paper,
    }
    nested {
        /// Hypervolume reference point.
        reference_point: ReferencePoint / ReferencePointOverride,
    }
}

section! {
    /// `stages.sweep:` the MO-CMA-ES runs, one per (mass, seed).
    SweepStage / SweepStageOverride {
        /// Log every n-th generation in the per-generation log.
        log_every: usize = 1,
        /// Generations at which the whole population is sampled (Fig. S8).
        sample_generations: Vec<usize> = vec![1, 10, 50, 100, 250, 500],
    }
}

section! {
    /// `stages.merge:` the union of the sweep populations over seeds.
    MergeStage / MergeStageOverride {
        /// Drop exact duplicate individuals (same 9 variables).
        dedupe: bool = true,
    }
}

section! {
    /// `stages.front:` Π(m), the non-dominated feasible set.
    FrontStage / FrontStageOverride {
        /// Largest constraint violation still counted as feasible [-].
        feasibility_tolerance: f64 = 0.0,
    }
}

/// How the independent CMA-ES runs of `stages.alternatives` restart: `ipop` or `bipop`.
pub use crate::optim::restarts::RestartRule;

section! {
    /// `stages.alternatives:` single-objective CMA-ES runs per mass: per objective, a polish from
    /// Π(m)'s best member and independent runs from feasible random starts with restarts.
    AlternativesStage / AlternativesStageOverride {
        /// Objectives optimised separately (C20 column names: C_P_M, C_P_T, U, COT).
        objectives: Vec<String> = vec!["C_P_M".into(), "C_P_T".into(), "U".into(), "COT".into()],
        /// CMA-ES population λ of the polish and of the first independent run (0 = the default
        /// 4 + ⌊3 ln n⌋ = 10).
        population: usize = 0,
        /// Most generations of any one run (the polish runs this many unless CMA-ES's own
        /// stopping rules end it first).
        generations: usize = 500,
        /// Initial step size σ0 of the independent runs, normalised coordinates [-].
        sigma0: f64 = 0.3,
        /// Evaluations allowed for the feasible uniform random start of each independent run
        /// (one point). Below 1e-2 kg only ~1 % of the box is feasible, so the optimiser's
        /// default of 100 failed for some masses.
        start_attempts: usize = 10000,
        /// Restart rule of the independent runs: `ipop` or `bipop`.
        restart_rule: RestartRule = RestartRule::Ipop,
        /// Evaluations of the independent runs of one objective, every restart and feasible start
        /// included; restarts go on until it is spent (or `restarts` is reached).
        budget: usize = 35000,
        /// Most restarts after the first independent run.
        restarts: usize = 10,
        /// Initial step size of the polish started from Π(m)'s best member [-].
        warm_sigma0: f64 = 0.05,
        /// Weight α of the squared distance outside the box (normalised coordinates) added to
        /// the objective of a point outside the box, in every run of this stage [-].
        box_penalty: f64 = 1.0,
    }
}

section! {
    /// `stages.nsga2:` the NSGA-II cross-check for a few masses.
    Nsga2Stage / Nsga2StageOverride {
        /// Masses \[kg\] to run (each must be one of `masses`).
        masses: Vec<f64> = vec![0.01, 1.0, 100.0],
        /// Population size.
        population: usize = 500,
        /// Number of generations.
        generations: usize = 500,
        /// Crossover probability [-].
        crossover_prob: f64 = 0.9,
        /// SBX distribution index η_c [-].
        crossover_eta: f64 = 20.0,
        /// Polynomial-mutation distribution index η_m [-].
        mutation_eta: f64 = 20.0,
    }
}

section! {
    /// `stages.sensitivity:` the sensitivity analysis of ESM 1.3.1: per mass, subset and
    /// objective, single-objective CMA-ES over a subset of the nine variables with the others
    /// fixed at Π(m)'s optimum for that objective.
    SensitivityStage / SensitivityStageOverride {
        /// Masses \[kg\] to run (each must be one of `masses`).
        masses: Vec<f64> = vec![0.01, 1.0, 100.0],
        /// Named subsets of the variables optimised (names of the population table's variable
        /// columns: log10_Re, hT_over_L, R0, R1, D_over_L, B_over_L, C0, C1, C2).
        subsets: BTreeMap<String, Vec<String>> = default_sensitivity_subsets(),
        /// Objectives, each optimised alone: `U` (maximised) and/or `COT` (minimised).
        objectives: Vec<String> = vec!["U".into(), "COT".into()],
        /// CMA-ES population λ of the first run (0 = the default 4 + ⌊3 ln n⌋ of the subset).
        population: usize = 0,
        /// Generations per run.
        generations: usize = 300,
        /// Initial step size σ0 in normalised coordinates [-].
        sigma0: f64 = 0.3,
        /// Runs after the first, each from a new feasible random start with λ doubled (IPOP).
        restarts: usize = 3,
        /// Evaluations allowed to find the feasible random start of each run.
        start_attempts: usize = 10000,
    }
}

/// The paper's own groups of variables (ESM 1.1: the shape; ESM 1.2: the motion) and the
/// two kinematic ones alone.
pub fn default_sensitivity_subsets() -> BTreeMap<String, Vec<String>> {
    let group = |v: &[&str]| v.iter().map(|s| s.to_string()).collect();
    BTreeMap::from([
        ("kinematics".to_string(), group(&["log10_Re", "hT_over_L"])),
        (
            "motion".to_string(),
            group(&["log10_Re", "hT_over_L", "R0", "R1"]),
        ),
        (
            "shape".to_string(),
            group(&["D_over_L", "B_over_L", "C0", "C1", "C2"]),
        ),
    ])
}

/// Rule that detects the transition regions R_T.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RtRule {
    /// Masses whose optimal organism swims with Re in [(1 − margin) Re_cr, Re_cr].
    BelowReCr,
}

section! {
    /// `stages.allometry:` power-law fits over m, split at the transition regions.
    AllometryStage / AllometryStageOverride {
        /// Critical Reynolds number used to detect R_T [-] (S.11).
        #[serde(rename = "Re_cr")]
        re_cr: f64 = 5e5,
        /// The R_T detection rule.
        rt_rule: RtRule = RtRule::BelowReCr,
        /// Relative width of the band below Re_cr [-]: the optima of R_T are pinned at Re_cr
        /// (0.993–1.000 Re_cr in the paper profile), the next ones 5 % and more below it.
        rt_margin: f64 = 0.02,
        /// Confidence level of the exponent intervals [-].
        confidence: f64 = 0.95,
    }
}

section! {
    /// `stages.similarity:` shape similarity S (Appendix A(c)) against species outlines.
    SimilarityStage / SimilarityStageOverride {
        /// Species (file stems in `data/outlines/`); empty = every outline found.
        species: Vec<String> = Vec::new(),
        /// Weight of the kinematics in the best match, 0 = shape only [-].
        kinematics_weight: f64 = 0.0,
        /// Sample points along the body for S [-].
        samples: usize = 200,
    }
}

section! {
    /// `stages.convergence:` the convergence study (ESM 1.3.1): MO-CMA-ES runs of a few masses
    /// at several (n_pop, n_gen) and seed counts. Its kinds (`convergence_run`, `convergence`,
    /// `figs_convergence`) are not in the paper's `pipeline:`; the `convergence` profile runs them.
    ConvergenceStage / ConvergenceStageOverride {
        /// Masses \[kg\] studied (any positive masses; they need not be in `masses`).
        masses: Vec<f64> = vec![0.01, 1.0, 100.0],
        /// The optimiser settings run, each `[n_pop, n_gen]` (μ = λ = n_pop, n_gen generations);
        /// every other optimiser setting is `optimiser:`'s.
        settings: Vec<[usize; 2]> = vec![
            [125, 500], [250, 500], [500, 500], [1000, 500],
            [500, 125], [500, 250], [500, 1000], [1000, 1000],
        ],
        /// Seeds of the runs: every setting is run with each.
        seeds: Vec<u64> = vec![1, 2, 3, 4, 5, 6, 7, 8],
        /// Seed counts k: the fronts of the first k seeds are merged (as `merge` and `front` do).
        seed_counts: Vec<usize> = vec![1, 2, 4, 8],
        /// The setting `[n_pop, n_gen, seeds]` whose gap to the largest setting is reported
        /// (the paper's 500 × 500 with 4 seeds); must be among `settings` × `seed_counts`.
        paper_setting: [usize; 3] = [500, 500, 4],
    }
}

section! {
    /// `stages:` per-stage settings.
    Stages / StagesOverride {}
    nested {
        /// The sweep.
        sweep: SweepStage / SweepStageOverride,
        /// The merge.
        merge: MergeStage / MergeStageOverride,
        /// The front.
        front: FrontStage / FrontStageOverride,
        /// The alternative objectives.
        alternatives: AlternativesStage / AlternativesStageOverride,
        /// The NSGA-II cross-check.
        nsga2: Nsga2Stage / Nsga2StageOverride,
        /// The sensitivity analysis.
        sensitivity: SensitivityStage / SensitivityStageOverride,
        /// The allometry fits.
        allometry: AllometryStage / AllometryStageOverride,
        /// The similarity.
        similarity: SimilarityStage / SimilarityStageOverride,
        /// The convergence study.
        convergence: ConvergenceStage / ConvergenceStageOverride,
    }
}

section! {
    /// Settings of a figure plotted against mass.
    MassAxisFigure / MassAxisFigureOverride {
        /// The mass axis range \[kg\].
        m_range: Range = [1e-3, 1e6],
    }
}

section! {
    /// Settings of a figure drawn for a selection of masses.
    MassListFigure / MassListFigureOverride {
        /// The masses \[kg\] shown (each must be one of `masses`).
        masses: Vec<f64> = vec![0.01, 1.0, 100.0, 10000.0],
        /// Shapes drawn per mass (Fig. 4) [-].
        shapes_per_mass: usize = 5,
    }
}

section! {
    /// Settings of a figure drawn for one mass.
    OneMassFigure / OneMassFigureOverride {
        /// The mass \[kg\] (must be one of `masses`).
        mass: f64 = 1.0,
    }
}

section! {
    /// Fig. S4: convergence of the corrected motion with the Chebyshev order N.
    ConvergenceFigure / ConvergenceFigureOverride {
        /// The orders N plotted [-].
        orders: Vec<usize> = vec![5, 10, 20, 30, 40, 50, 60],
        /// The mass \[kg\] of the example organism.
        mass: f64 = 1.0,
    }
}

section! {
    /// Fig. S9: drag coefficients against Re.
    ReAxisFigure / ReAxisFigureOverride {
        /// The Re axis range [-].
        re_range: Range = [1e2, 1e9],
    }
}

section! {
    /// The test-only figure of the toy pipeline.
    ToyFigure / ToyFigureOverride {
        /// Title written into the toy figure.
        title: String = "toy".into(),
        /// Scale factor applied to the plotted values [-].
        scale: f64 = 1.0,
        /// A data file to overlay (path relative to the project root; empty = none).
        overlay: String = String::new(),
    }
}

section! {
    /// `figures:` output settings and per-figure settings.
    Figures / FiguresOverride {
        /// Directory the figure files are published to, relative to the project root.
        out_dir: String = "figures".into(),
        /// PNG width \[px\].
        width_px: u32 = 2400,
        /// PNG height \[px\].
        height_px: u32 = 1600,
    }
    nested {
        /// Fig. 2.
        fig2: MassAxisFigure / MassAxisFigureOverride,
        /// Fig. 3.
        fig3: MassListFigure / MassListFigureOverride,
        /// Fig. 4.
        fig4: MassListFigure / MassListFigureOverride,
        /// Fig. 5.
        fig5: SimilarityFigure / SimilarityFigureOverride,
        /// Fig. S12.
        figs12: MassAxisFigure / MassAxisFigureOverride,
        /// Fig. S4.
        figs4: ConvergenceFigure / ConvergenceFigureOverride,
        /// Fig. S6.
        figs6: OneMassFigure / OneMassFigureOverride,
        /// Fig. S8.
        figs8: OneMassFigure / OneMassFigureOverride,
        /// Fig. S9.
        figs9: ReAxisFigure / ReAxisFigureOverride,
        /// The toy pipeline's figure (tests only).
        toy_fig: ToyFigure / ToyFigureOverride,
    }
}

section! {
    /// Fig. 5: species comparisons.
    SimilarityFigure / SimilarityFigureOverride {
        /// Species shown; empty = those of `stages.similarity`.
        species: Vec<String> = Vec::new(),
    }
}

section! {
    /// `toy:` settings of the engine's demonstration stages (`toy_*`), used by the tests.
    Toy / ToyOverride {
        /// Rows produced by each `toy_sweep` instance.
        rows: usize = 16,
        /// Work steps per `toy_sweep` instance (each reports progress).
        steps: usize = 4,
        /// Sleep per step \[ms\]. Untracked: it does not change any artefact.
        sleep_ms: u64 = 0,
        /// `toy_merge` keeps rows with y > threshold [-].
        merge_threshold: f64 = -1.0,
        /// Masses \[kg\] whose `toy_sweep` fails (to test failures). Untracked.
        fail_masses: Vec<f64> = Vec::new(),
        /// Masses \[kg\] whose `toy_sweep` panics (to test that a panic fails one instance). Untracked.
        panic_masses: Vec<f64> = Vec::new(),
    }
}

/// Where `swimopt run` executes stage instances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExecutorKind {
    /// On this machine, `jobs` instances in parallel.
    Local,
    /// Submitted to Slurm: one job array of the missing source instances, then a dependent job
    /// for the rest (`pipeline::slurm`).
    Slurm,
}

section! {
    /// `executor:` where stage instances run: locally (the default) or on a Slurm cluster.
    Executor / ExecutorOverride {
        /// `local` or `slurm`.
        kind: ExecutorKind = ExecutorKind::Local,
        /// Parallel instances of a local run (also the downstream job's); 0 = the number of cores.
        jobs: usize = 0,
        /// Slurm partition (`sbatch --partition`); empty = the cluster's default.
        partition: String = String::new(),
        /// Most array tasks running at once (`--array=…%N`); 0 = no limit.
        array_limit: usize = 0,
        /// Wall-time limit of each Slurm job, `[D-]HH:MM:SS` (`sbatch --time`); empty = the
        /// partition's default.
        time: String = String::new(),
        /// CPUs of each Slurm job (`sbatch --cpus-per-task`: a sweep evaluates its population
        /// on them); 0 = the cluster's default (usually 1).
        cpus_per_task: usize = 0,
    }
}

/// The top-level mirror of `pipeline.yaml`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RawConfig {
    /// The stage kinds of the study, in any order (the DAG comes from their declared inputs).
    pub pipeline: Option<Vec<String>>,
    /// Model constants (MODEL.md preamble; keys are the paper's symbols).
    pub model: ModelConstants,
    /// The optimisation box.
    pub bounds: Bounds,
    /// The masses.
    pub masses: Masses,
    /// Seeds of the sweep: one MO-CMA-ES run per (mass, seed).
    pub seeds: Option<Vec<u64>>,
    /// Optimiser settings.
    pub optimiser: Optimiser,
    /// Per-stage settings.
    pub stages: Stages,
    /// Per-figure settings.
    pub figures: Figures,
    /// Toy stages (engine tests).
    pub toy: Toy,
    /// Execution settings.
    pub executor: Executor,
    /// Named profiles: partial overrides of everything above.
    pub profiles: BTreeMap<String, Profile>,
}

/// A profile: any subset of the top-level sections, each any subset of its fields.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pipeline: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelOverride>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounds: Option<BoundsOverride>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub masses: Option<MassesOverride>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<Vec<u64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimiser: Option<OptimiserOverride>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stages: Option<StagesOverride>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub figures: Option<FiguresOverride>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub toy: Option<ToyOverride>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub executor: Option<ExecutorOverride>,
}

/// Defines the override twin of a struct defined elsewhere (the model's constants).
macro_rules! overrides {
    ($target:ident / $over:ident { $( $key:literal $field:ident : $ty:ty, )* }) => {
        #[doc = concat!("Profile override of [`", stringify!($target), "`]: only the keys set are applied.")]
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $over {
            $( #[serde(rename = $key, default, skip_serializing_if = "Option::is_none")] pub $field: Option<$ty>, )*
        }
        impl $over {
            /// The YAML keys this override accepts.
            pub const KEYS: &'static [&'static str] = &[$($key),*];
            /// Apply in place.
            pub fn apply(&self, t: &mut $target) {
                $( if let Some(v) = &self.$field { t.$field = v.clone(); } )*
            }
        }
    };
}

overrides! {
    ModelConstants / ModelOverride {
        "rho" rho: f64,
        "nu" nu: f64,
        "F0" f0: f64,
        "v_max" v_max: f64,
        "E" young_modulus: f64,
        "nu_b" nu_b: f64,
        "mu0" mu0: f64,
        "G" hill_g: f64,
        "Ps_coeff" ps_coeff: f64,
        "Ps_exponent" ps_exponent: f64,
        "g" g: f64,
        "alpha" alpha: f64,
        "lambda_b_over_L" lambda_b_over_l: f64,
        "N" chebyshev_order: usize,
        "Re_cr" re_cr: f64,
        "Nt" time_samples: usize,
        "d0_fraction" d0_fraction: f64,
        "d0_decay" d0_decay: f64,
        "hT_units" tail_amplitude_units: TailAmplitudeUnits,
        "bc_correction" bc_correction: bool,
        "correction_constants" correction_constants: CorrectionConstants,
        "root_choice" root_choice: RootChoice,
    }
}

impl Profile {
    /// Apply this profile to a base config (the profile's own `profiles` are not allowed).
    pub fn apply(&self, base: &mut RawConfig) {
        if let Some(p) = &self.pipeline {
            base.pipeline = Some(p.clone());
        }
        if let Some(o) = &self.model {
            o.apply(&mut base.model);
        }
        if let Some(o) = &self.bounds {
            base.bounds.apply(o);
        }
        if let Some(o) = &self.masses {
            base.masses.apply(o);
        }
        if let Some(s) = &self.seeds {
            base.seeds = Some(s.clone());
        }
        if let Some(o) = &self.optimiser {
            base.optimiser.apply(o);
        }
        if let Some(o) = &self.stages {
            base.stages.apply(o);
        }
        if let Some(o) = &self.figures {
            base.figures.apply(o);
        }
        if let Some(o) = &self.toy {
            base.toy.apply(o);
        }
        if let Some(o) = &self.executor {
            base.executor.apply(o);
        }
    }
}

/// The outline files shipped in `data/outlines/` (file stems), in a fixed order.
///
/// They are the values `stages.similarity.species` may name, so the list lives with the schema.
pub const OUTLINES: [&str; 16] = [
    "krm_atlantic_cod_39cm",
    "krm_atlantic_mackerel_19.52cm",
    "krm_atlantic_mackerel_26.94cm",
    "krm_black_crappie_236",
    "krm_bocaccio_56cm",
    "krm_channel_catfish_1086",
    "krm_largemouth_bass_620",
    "krm_largemouth_bass_627",
    "krm_pacific_sardine_21cm",
    "krm_sandfish_175_male",
    "krm_sandfish_200_female",
    "krm_skipjack_tuna_41.18cm",
    "krm_skipjack_tuna_46.54cm",
    "krm_striped_bass_205",
    "krm_striped_bass_628",
    "right_whale_height_derived",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_override_keys_match_the_model_constants() {
        let mut a: Vec<&str> = ModelOverride::KEYS.to_vec();
        let mut b: Vec<&str> = crate::model::constants::CONSTANT_KEYS.to_vec();
        a.sort();
        b.sort();
        assert_eq!(a, b);
    }

    #[test]
    fn an_override_changes_only_the_fields_it_sets() {
        let mut o = Optimiser::default();
        o.apply(&OptimiserOverride {
            population: Some(8),
            ..Default::default()
        });
        assert_eq!(o.population, 8);
        assert_eq!(o.generations, Optimiser::default().generations);
    }
}
