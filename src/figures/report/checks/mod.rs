//! The paper's claims (§4, §5, Appendix A, ESM), each a small pure function of the study's
//! artefacts ([`Study`]) returning a [`Claim`]: the statement quoted with its section, the rule
//! that decides the verdict, what was measured, the verdict and, for a *partly* or *not
//! reproduced* verdict, why it differs ([`WhyDiffers`]). Verdicts are computed here from the
//! numbers, never typed. One file per part of the paper: [`section4`] (§4's optima),
//! [`section4_shape`] (§4's motion and shape), [`section4_fits`] (§4's allometric fits),
//! [`section5`], [`appendix_a`], [`esm1`] (ESM 1.1–1.3 and S.4, S.6, S.10), [`esm131`] (the
//! cross-checks of ESM 1.3.1), [`esm3`] and [`esm6`].
//!
//! Conventions shared by the rules ([`rules`]):
//! * "at every m": over the masses whose Π(m) is not empty; *reproduced* when the condition
//!   holds at every one, *partly* at ≥ 75 % of them ([`rules::PARTLY_FRACTION`]), else *not
//!   reproduced*; *not testable* without such masses.
//! * "O(x)": within half a decade of x, i.e. log10 q ∈ [log10 x − 0.5, log10 x + 0.5].
//! * A claim about the ends of the paper's mass range 1e-3 … 1e6 kg is *not testable* on a run
//!   whose masses do not reach both ends ([`rules::covers_paper_range`]).
//! * A claim with several parts combines them with [`rules::combine`].
//! * Where a claim compares the optima at a mass and the run stored the seeds' own optima
//!   (`seed_optima`, `seed_spread`), a failure within the seeds' spread is attributed to the
//!   optimiser's convergence ([`rules::noise_or`]).

pub mod appendix_a;
pub mod esm1;
pub mod esm131;
pub mod esm3;
pub mod esm6;
pub mod rules;
pub mod section4;
pub mod section4_fits;
pub mod section4_shape;
pub mod section5;
pub mod study;

#[cfg(test)]
mod tests;

pub use rules::{combine, every_mass, sig, PAPER_MASS_RANGE, PARTLY_FRACTION};
pub use study::*;

use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// The verdict of one claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Reproduced,
    Partly,
    NotReproduced,
    NotTestable,
}

impl Verdict {
    /// The verdict as written in REPORT.md.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::Partly => "partly",
            Verdict::NotReproduced => "not reproduced",
            Verdict::NotTestable => "not testable",
        }
    }

    /// The verdict as written in report.json (its serde name).
    pub fn key(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::Partly => "partly",
            Verdict::NotReproduced => "not_reproduced",
            Verdict::NotTestable => "not_testable",
        }
    }

    /// Every verdict, in report order.
    pub const ALL: [Verdict; 4] = [
        Verdict::Reproduced,
        Verdict::Partly,
        Verdict::NotReproduced,
        Verdict::NotTestable,
    ];
}

/// Why a claim is only partly or not reproduced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Cause {
    /// A property of the model as specified (the evidence shows it).
    Model,
    /// The optimiser's convergence (the evidence gives the measured gap).
    Convergence,
    /// A different mass range or species than the paper's.
    Range,
    /// Not identified.
    Unknown,
}

impl Cause {
    /// As written in report.json (its serde name).
    pub fn key(self) -> &'static str {
        match self {
            Cause::Model => "model",
            Cause::Convergence => "convergence",
            Cause::Range => "range",
            Cause::Unknown => "unknown",
        }
    }

    /// As written in REPORT.md.
    pub fn label(self) -> &'static str {
        match self {
            Cause::Model => "a property of the model as specified",
            Cause::Convergence => "the optimiser's convergence",
            Cause::Range => "a difference of mass range or species",
            Cause::Unknown => "unknown",
        }
    }
}

/// The cause of a difference and its evidence (`why_differs` in report.json).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WhyDiffers {
    pub cause: Cause,
    pub evidence: String,
}

/// One checked claim.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// A short stable id (`re_span`, `mu_max` …).
    pub id: &'static str,
    /// Where the paper says it (`§4`, `ESM 3.3` …).
    pub section: &'static str,
    /// The paper's statement, quoted briefly.
    pub statement: &'static str,
    /// The rule that decides the verdict.
    pub rule: String,
    /// What our run gives, in words and numbers.
    pub measured: String,
    /// The numbers behind `measured` (NaN is written as null).
    pub numbers: BTreeMap<String, Value>,
    /// The computed verdict.
    pub verdict: Verdict,
    /// Why it differs (only for *partly* and *not reproduced*).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub why_differs: Option<WhyDiffers>,
}

/// Every claim, in report order.
pub fn all(s: &Study) -> Vec<Claim> {
    CHECKS.iter().map(|f| f(s)).collect()
}

/// The check functions, in the paper's order.
pub const CHECKS: &[fn(&Study) -> Claim] = &[
    section4::re_span,
    section4::transition_regions,
    section4::speed_range,
    section4::re_order,
    section4::u_decrease_in_rt,
    section4::cot_underprediction,
    section4::period_vs_measured,
    section4::period,
    section4::period_vs_contraction,
    section4::tail_amplitude,
    section4::mu_max,
    section4::rt_muscle_reserve,
    section4::power_coefficients,
    section4_shape::aft_envelope,
    section4_shape::rt_small_amplitude,
    section4_shape::head_motion,
    section4_shape::caudal_peduncle,
    section4_shape::rt_below_allometry,
    section4_shape::lateral_dimensions,
    section4_fits::u_slope_decrease,
    section4_fits::slope_change_common,
    section4_fits::loglog_linear,
    section4_fits::empirical_laws,
    section5::tuna_cot_optimal,
    appendix_a::bounds_inactive,
    appendix_a::convergence,
    esm1::shape_basis_convergence,
    esm1::motion_basis_convergence,
    esm1::feasible_after_start,
    esm1::d0_active_at_peduncle,
    esm1::nonconvex_front,
    esm1::smooth_transition,
    esm131::cmaes_extremes,
    esm131::nsga2_comparison,
    esm131::sensitivity,
    esm3::max_local_efficiency,
    esm3::muscle_efficiency,
    esm6::mackerel_cot_optimal,
    esm6::u_over_l_nature,
];
