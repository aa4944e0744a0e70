//! Helpers shared by the study's stages: the swimmer problem from the config and the population
//! table (variables + every C20 output) of a set of optimiser members. DataFrame building and
//! reading are the engine's ([`crate::pipeline::frame`], re-exported here).

use crate::config::schema::{Bounds, CovarianceUpdate, Optimiser, ReferencePolicy, SuccessRule};
use crate::model::{Model, ModelConstants, FLAG_NAMES, OUTPUT_NAMES, VARIABLE_NAMES};
use crate::optim::constraints::Member;
use crate::optim::mocmaes::{self, LogReference, MoCmaEsParams};
use crate::pipeline::stage::{Ctx, Inputs, StageError};
use crate::swimmer_problem::{SwimmerBounds, SwimmerObjective, SwimmerProblem};
use polars_core::prelude::*;

pub use crate::pipeline::frame::{bools, f64s, fail, strs, u64s, FrameBuilder};

/// Π(m), the `front` frame of the instance's `front[m]` input (`who` names the stage in the
/// error).
pub fn front_input<'i>(inputs: &'i Inputs, who: &str) -> Result<&'i DataFrame, StageError> {
    inputs
        .of_kind("front")
        .next()
        .ok_or_else(|| fail(format!("{who} has no front input")))?
        .frame("front")
}

pub use crate::config::schema::{variable_columns, LOG10_RE};

/// The config's box as the problem's bounds.
pub fn swimmer_bounds(b: &Bounds) -> SwimmerBounds {
    let r = [
        b.log10_re,
        b.ht_over_l,
        b.r0,
        b.r1,
        b.d_over_l,
        b.b_over_l,
        b.c0,
        b.c1,
        b.c2,
    ];
    SwimmerBounds {
        lower: r.map(|x| x[0]),
        upper: r.map(|x| x[1]),
    }
}

/// The swimmer problem of mass `m` from the declared `model` and `bounds` parameters.
pub fn problem(
    ctx: &Ctx,
    m: f64,
    objective: SwimmerObjective,
) -> Result<SwimmerProblem, StageError> {
    let constants: ModelConstants = ctx.param("model")?;
    let bounds: Bounds = ctx.param("bounds")?;
    let model = Model::new(constants).map_err(fail)?;
    Ok(SwimmerProblem::new(
        model,
        m,
        swimmer_bounds(&bounds),
        objective,
    ))
}

/// MO-CMA-ES strategy parameters from the `optimiser:` section (n = 9).
pub fn mocmaes_params(o: &Optimiser) -> MoCmaEsParams {
    let mut p = MoCmaEsParams::new(9, o.population);
    p.sigma0 = o.sigma0;
    p.success = match o.success_rule {
        SuccessRule::Population => mocmaes::SuccessRule::PopulationBased,
        SuccessRule::Individual => mocmaes::SuccessRule::IndividualBased,
    };
    p.covariance = match o.covariance_update {
        CovarianceUpdate::Paper => mocmaes::CovarianceVariant::Paper,
        CovarianceUpdate::DeapShark => mocmaes::CovarianceVariant::DeapShark,
    };
    p.log_reference = log_reference(o);
    p
}

/// The logged hypervolume's reference from `optimiser.reference_point`.
pub fn log_reference(o: &Optimiser) -> LogReference {
    match o.reference_point.policy {
        ReferencePolicy::Fixed => LogReference::Fixed(o.reference_point.point),
        ReferencePolicy::NadirMargin => LogReference::InitialNadir {
            margin_fraction: o.reference_point.margin,
        },
    }
}

/// Output names that are already columns as variables or keys (`m`, `Re`, `D_over_L`,
/// `B_over_L`): the model copies them from its input, so one column serves both.
fn is_variable_column(name: &str) -> bool {
    name == "m" || VARIABLE_NAMES.contains(&name)
}

/// The population table of `members` (docs/stages.md, "population"): `seed`, `m`, `index`,
/// `log10_Re`, the nine model variables, every other C20 output, the C20 flags, `ok` and
/// `error`. Each member is re-evaluated with the problem's full outputs (in parallel,
/// order-preserving); an unevaluable one has NaN outputs, `ok` false and the error message.
pub fn population_frame(
    problem: &SwimmerProblem,
    members: &[Member],
    seed: u64,
) -> Result<DataFrame, StageError> {
    use rayon::prelude::*;
    let evals: Vec<_> = members
        .par_iter()
        .map(|mem| problem.outputs(&mem.x))
        .collect();
    let n = members.len();
    let mut fb = FrameBuilder::new()
        .u64("seed", vec![seed; n])
        .f64("m", vec![problem.mass; n])
        .u32("index", (0..n as u32).collect())
        .f64(LOG10_RE, members.iter().map(|m| m.x[0]).collect());
    for (k, name) in VARIABLE_NAMES.iter().enumerate() {
        fb = fb.column_of(name, members, |m| SwimmerProblem::variables(&m.x)[k]);
    }
    let values: Vec<Option<Vec<f64>>> = evals
        .iter()
        .map(|e| e.as_ref().ok().map(|o| o.values()))
        .collect();
    for (k, name) in OUTPUT_NAMES.iter().enumerate() {
        if is_variable_column(name) {
            continue;
        }
        fb = fb.column_of(name, &values, |v| v.as_ref().map_or(f64::NAN, |v| v[k]));
    }
    let flag = |f: fn(&crate::model::Outputs) -> u32| -> Vec<u32> {
        evals.iter().map(|e| e.as_ref().map_or(0, f)).collect()
    };
    debug_assert_eq!(FLAG_NAMES.len(), 4);
    fb = fb
        .u32(FLAG_NAMES[0], flag(|o| o.n_roots))
        .u32(FLAG_NAMES[1], flag(|o| o.n_admissible_roots))
        .bool(
            FLAG_NAMES[2],
            evals
                .iter()
                .map(|e| e.as_ref().is_ok_and(|o| o.stable))
                .collect(),
        )
        .bool(
            FLAG_NAMES[3],
            evals
                .iter()
                .map(|e| e.as_ref().is_ok_and(|o| o.feasible && o.viol_max <= 0.0))
                .collect(),
        )
        .column_of("ok", &evals, |e| e.is_ok())
        .column_of("error", &evals, |e| {
            e.as_ref().err().map_or(String::new(), |e| e.to_string())
        });
    fb.build()
}

/// The optimiser's per-generation log as a frame (sweep and nsga2 artefact `generations`).
pub(crate) fn generations_frame(
    log: &[crate::optim::driver::GenerationRecord],
) -> Result<polars_core::prelude::DataFrame, StageError> {
    FrameBuilder::new()
        .column_of("generation", log, |r| r.generation as u64)
        .column_of("evaluations", log, |r| r.evaluations as u64)
        .column_of("hypervolume", log, |r| r.hypervolume)
        .column_of("front_size", log, |r| r.front_size as u64)
        .column_of("mean_sigma", log, |r| r.mean_sigma)
        .column_of("min_sigma", log, |r| r.min_sigma)
        .column_of("max_sigma", log, |r| r.max_sigma)
        .build()
}

/// What an optimiser observer reports to the engine after each generation: the new evaluations
/// (for the manifest and the evals/s display), progress, and cancellation.
pub(crate) struct GenerationReporter<'a, 'c> {
    ctx: &'a Ctx<'c>,
    counted: usize,
    /// Set when the run was stopped because the engine asked to cancel.
    pub cancelled: bool,
}

impl<'a, 'c> GenerationReporter<'a, 'c> {
    pub(crate) fn new(ctx: &'a Ctx<'c>) -> Self {
        Self {
            ctx,
            counted: 0,
            cancelled: false,
        }
    }

    /// Report one generation record as progress `step` of `total` generations.
    pub(crate) fn report(
        &mut self,
        r: &crate::optim::driver::GenerationRecord,
        step: u64,
        total: u64,
    ) -> crate::optim::driver::Control {
        self.report_in(r, step, total, "generation")
    }

    /// Report one generation record as progress `step` of `total`, counted in `unit`.
    pub(crate) fn report_in(
        &mut self,
        r: &crate::optim::driver::GenerationRecord,
        step: u64,
        total: u64,
        unit: &'static str,
    ) -> crate::optim::driver::Control {
        if r.evaluations > self.counted {
            self.ctx
                .add_evaluations((r.evaluations - self.counted) as u64);
            self.counted = r.evaluations;
        }
        self.ctx.progress(step, total, unit);
        if self.ctx.is_cancelled() {
            self.cancelled = true;
            crate::optim::driver::Control::Stop
        } else {
            crate::optim::driver::Control::Continue
        }
    }
}
