//! ESM Fig. S8: convergence of the Pareto front over the generations of the MO-CMA-ES runs of
//! one mass (`figures.figs8.mass`): (a) the non-dominated feasible members of the sampled
//! populations (`sweep`'s `samples`, generations `stages.sweep.sample_generations`; all seeds
//! pooled) in the (U, COT) plane, one line per generation; (b) the hypervolume of each seed's
//! sampled fronts and of the pooled ones against the generation, all with **one reference
//! point for the mass** ([`common_hypervolume`]), so that the curves can be compared. (The
//! sweep's logged hypervolume uses each run's own reference, fixed from its initial population,
//! so its levels differ between seeds for no reason of quality.)

use super::stage::FigureStage;
use super::stage::{fig_err, figure_spec, nice_linear, Caption};
use super::style::{self, LegendPos, LineStyle, Marker, MarkerShape, Panel};
use super::{Figure, FigureError};
use crate::config::schema::{ReferencePoint, ReferencePolicy};
use crate::config::{mass_label, ResolvedConfig};
use crate::optim::pareto;
use crate::pipeline::frame::{bools, f64s, u64s};
use crate::pipeline::stage::{Artefacts, Ctx, Inputs, InstanceSpec, StageError};
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend};
use std::collections::BTreeMap;

/// One sampled population member.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub generation: u64,
    pub u: f64,
    pub cot: f64,
    pub feasible: bool,
}

/// Series of Fig. S8.
#[derive(Debug, Clone, PartialEq)]
pub struct S8Data {
    pub m: f64,
    /// generation → its non-dominated feasible `(U, COT)` by ascending U.
    pub fronts: BTreeMap<u64, Vec<(f64, f64)>>,
    /// seed → `(generation, hypervolume)`.
    pub hypervolume: BTreeMap<u64, Vec<(f64, f64)>>,
    /// `(generation, hypervolume)` of the pooled fronts of panel (a) (empty if not computed).
    pub pooled_hypervolume: Vec<(f64, f64)>,
    /// The common reference point in (−Ũ, COT~), when the hypervolumes share one.
    pub reference: Option<[f64; 2]>,
}

/// One sampled member with its seed and normalised objectives (for the hypervolume).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormSample {
    pub seed: u64,
    pub generation: u64,
    pub u_norm: f64,
    pub cot_norm: f64,
    pub feasible: bool,
}

/// The hypervolumes of panel (b) with one reference point for the mass.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CommonHypervolume {
    /// seed → `(generation, hypervolume)` of that seed's sampled feasible non-dominated set.
    pub per_seed: BTreeMap<u64, Vec<(f64, f64)>>,
    /// `(generation, hypervolume)` of all seeds' samples together.
    pub pooled: Vec<(f64, f64)>,
    /// The reference point in minimised (−Ũ, COT~); `None` when nothing is feasible.
    pub reference: Option<[f64; 2]>,
}

/// A sampled set: (seed, or `None` for all seeds pooled; generation).
type SetKey = (Option<u64>, u64);

/// The hypervolume in minimised (−Ũ, COT~) of every seed's (and the pooled) feasible
/// non-dominated sampled members at each sampled generation, all against one reference point:
/// `fixed` → `optimiser.reference_point.point`; `nadir_margin` → the nadir of every one of those
/// sets together (all seeds, all sampled generations) plus `margin` times their joint extent
/// (the rule of `front[m]`, [`crate::stages::front::reference_point`]).
pub fn common_hypervolume(samples: &[NormSample], r: &ReferencePoint) -> CommonHypervolume {
    let mut sets: BTreeMap<SetKey, Vec<(f64, f64)>> = BTreeMap::new();
    for s in samples.iter().filter(|s| s.feasible) {
        for key in [(Some(s.seed), s.generation), (None, s.generation)] {
            sets.entry(key).or_default().push((s.u_norm, s.cot_norm));
        }
    }
    // Minimised points of each set's non-dominated members.
    let fronts: BTreeMap<SetKey, Vec<[f64; 2]>> = sets
        .into_iter()
        .map(|(k, pts)| {
            let nd = non_dominated(&pts).into_iter().map(|(u, c)| [-u, c]);
            (k, nd.collect())
        })
        .filter(|(_, f): &(_, Vec<[f64; 2]>)| !f.is_empty())
        .collect();
    let all: Vec<[f64; 2]> = fronts.values().flatten().copied().collect();
    if all.is_empty() {
        return CommonHypervolume::default();
    }
    let reference = crate::stages::front::reference_point(&all, r);
    let mut out = CommonHypervolume {
        reference: Some(reference),
        ..Default::default()
    };
    for ((seed, g), f) in &fronts {
        let hv = (*g as f64, pareto::hypervolume_2d(f, reference));
        match seed {
            Some(s) => out.per_seed.entry(*s).or_default().push(hv),
            None => out.pooled.push(hv),
        }
    }
    out
}

/// The non-dominated set of `points` (maximise U, minimise COT), by ascending U.
pub fn non_dominated(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    // By descending U (ties: ascending COT); keep a point when its COT beats every faster one.
    v.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.total_cmp(&b.1)));
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut best = f64::INFINITY;
    for p in v {
        if p.1 < best {
            out.push(p);
            best = p.1;
        }
    }
    out.reverse();
    out
}

/// The series of Fig. S8 (pure): per generation the non-dominated feasible samples of every
/// seed together; per seed its hypervolume log.
pub fn s8_data(m: f64, samples: &[Sample], hypervolume: BTreeMap<u64, Vec<(f64, f64)>>) -> S8Data {
    let mut by_gen: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
    for s in samples.iter().filter(|s| s.feasible) {
        by_gen.entry(s.generation).or_default().push((s.u, s.cot));
    }
    S8Data {
        m,
        fronts: by_gen
            .into_iter()
            .map(|(g, pts)| (g, non_dominated(&pts)))
            .filter(|(_, f)| !f.is_empty())
            .collect(),
        hypervolume,
        pooled_hypervolume: Vec::new(),
        reference: None,
    }
}

/// The renderer of Fig. S8: two panels side by side.
#[derive(Debug, Clone)]
pub struct FigS8 {
    pub data: S8Data,
}

impl Figure for FigS8 {
    fn name(&self) -> &str {
        "figs8"
    }
    fn size(&self) -> (u32, u32) {
        (2 * style::SINGLE_PANEL.0, style::SINGLE_PANEL.1)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let d = &self.data;
        let areas = style::panel_grid(root, 1, 2);
        let pts = || d.fronts.values().flatten();
        let x = nice_linear("U [m s^{-1}]", pts().map(|p| p.0), false)?;
        let y = nice_linear("COT [–]", pts().map(|p| p.1), false)?;
        let mut a = Panel::new(&areas[0], x, y)?;
        let n = d.fronts.len();
        for (i, (g, f)) in d.fronts.iter().enumerate() {
            // Later generations darker; the last in the U-optimal red.
            let colour = if i + 1 == n {
                style::U_OPT
            } else {
                style::SERIES[[0, 1, 3, 5, 4, 6][i % 6]]
            };
            a.line(f, LineStyle::thin(colour, style::Dash::Solid), None)?;
            a.markers(
                f,
                // Earlier generations larger, so a member that survives stays visible.
                Marker {
                    size: 8 + 4 * (n - 1 - i).min(4) as u32,
                    ..Marker::new(MarkerShape::FilledCircle, colour)
                },
                Some(&format!("generation {g}")),
            )?;
        }
        a.legend(LegendPos::Auto)?;
        style::panel_tag(&areas[0], 0)?;

        let hv = || {
            d.hypervolume
                .values()
                .flatten()
                .chain(&d.pooled_hypervolume)
        };
        let x = nice_linear("generation", hv().map(|p| p.0), false)?;
        let y = nice_linear("hypervolume in (−Ũ, COT~) [–]", hv().map(|p| p.1), false)?;
        let mut b = Panel::new(&areas[1], x, y)?;
        for (i, (seed, line)) in d.hypervolume.iter().enumerate() {
            let colour = style::SERIES[[0, 1, 3, 5, 4, 6][i % 6]];
            b.line(
                line,
                LineStyle::solid(colour),
                Some(&format!("seed {seed}")),
            )?;
            b.markers(line, Marker::new(MarkerShape::FilledCircle, colour), None)?;
        }
        if !d.pooled_hypervolume.is_empty() {
            let black = style::CETACEAN;
            b.line(
                &d.pooled_hypervolume,
                LineStyle::dashed(black),
                Some("all seeds pooled"),
            )?;
            b.markers(
                &d.pooled_hypervolume,
                Marker::new(MarkerShape::OpenCircle, black),
                None,
            )?;
        }
        b.legend(LegendPos::LowerRight)?;
        style::panel_tag(&areas[1], 1)
    }
}

fn samples_of(a: &Artefacts) -> Result<Vec<Sample>, StageError> {
    let df = a.frame("samples")?;
    let g = u64s(df, "generation")?;
    let (u, c, f) = (f64s(df, "U")?, f64s(df, "COT")?, bools(df, "feasible")?);
    Ok((0..g.len())
        .map(|i| Sample {
            generation: g[i],
            u: u[i],
            cot: c[i],
            feasible: f[i],
        })
        .collect())
}

fn norm_samples_of(a: &Artefacts, seed: u64) -> Result<Vec<NormSample>, StageError> {
    let df = a.frame("samples")?;
    let g = u64s(df, "generation")?;
    let (u, c, f) = (
        f64s(df, "U_norm")?,
        f64s(df, "COT_norm")?,
        bools(df, "feasible")?,
    );
    Ok((0..g.len())
        .map(|i| NormSample {
            seed,
            generation: g[i],
            u_norm: u[i],
            cot_norm: c[i],
            feasible: f[i],
        })
        .collect())
}

/// The `figs8` stage.
pub struct FigS8Stage;

impl FigureStage for FigS8Stage {
    type Drawing = FigS8;
    crate::stage_kind!("figs8");
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec {
        let m = cfg.figures.figs8.mass;
        let mut s = figure_spec(cfg, "figs8").param(cfg, "optimiser.reference_point");
        for &seed in &cfg.seeds {
            s = s.input(
                InstanceSpec::new("sweep", &[("m", mass_label(m)), ("seed", seed.to_string())]).id,
            );
        }
        s
    }
    fn draw(&self, ctx: &Ctx, inputs: &Inputs) -> Result<(FigS8, Caption), StageError> {
        let m: f64 = ctx.param("figures.figs8.mass")?;
        let reference: ReferencePoint = ctx.param("optimiser.reference_point")?;
        let mut samples = Vec::new();
        let mut norm = Vec::new();
        for a in inputs.of_kind("sweep") {
            samples.extend(samples_of(a)?);
            norm.extend(norm_samples_of(a, a.spec.seed.unwrap_or(0))?);
        }
        let hv = common_hypervolume(&norm, &reference);
        let mut data = s8_data(m, &samples, hv.per_seed);
        data.pooled_hypervolume = hv.pooled;
        data.reference = hv.reference;
        if data.fronts.is_empty() {
            return Err(fig_err(FigureError::InvalidInput(format!(
                "Fig. S8: no feasible sampled member at m = {m}"
            ))));
        }
        let gens: Vec<String> = data.fronts.keys().map(|g| g.to_string()).collect();
        let caption = Caption {
            name: "figs8".into(),
            title: "Fig. S8: convergence of the Pareto front over the generations".into(),
            text: format!(
                "m = {} kg (`figures.figs8.mass`). (a) The non-dominated feasible members of the \
                 sampled populations of generations {} (all seeds pooled), COT against U; \
                 (b) the hypervolume of each seed's feasible non-dominated sampled members \
                 (coloured, filled circles) and of all seeds' together (black dashed, open \
                 circles: the fronts of (a)) at the sampled generations, in the minimised \
                 normalised objectives (−Ũ, COT~), all against one reference point for the mass, \
                 {}, so the curves are comparable between seeds.",
                style::scientific(m),
                gens.join(", "),
                match data.reference {
                    Some(r) => format!(
                        "({:.4}, {:.4}) (`optimiser.reference_point`: {})",
                        r[0],
                        r[1],
                        match reference.policy {
                            ReferencePolicy::Fixed => "the fixed point".to_string(),
                            ReferencePolicy::NadirMargin => format!(
                                "the nadir of every sampled front of every seed plus {} times \
                                 their extent",
                                reference.margin
                            ),
                        }
                    ),
                    None => "none (nothing feasible)".to_string(),
                }
            ),
            panels: vec![
                "(a) sampled fronts per generation".into(),
                "(b) hypervolume against generation with one reference point, one line per \
                 seed and the pooled fronts"
                    .into(),
            ],
            differences: vec![
                "The generations sampled are `stages.sweep.sample_generations` of the profile \
                 (the paper's run has 500 generations)."
                    .into(),
                "(b) has points at the sampled generations only: the hypervolume is recomputed \
                 from the sampled populations with one reference point, whereas the sweep's \
                 per-generation log uses each run's own reference."
                    .into(),
            ],
        };
        Ok((FigS8 { data }, caption))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_seed_is_measured_against_one_reference_point() {
        let s = |seed, generation, u_norm, cot_norm, feasible| NormSample {
            seed,
            generation,
            u_norm,
            cot_norm,
            feasible,
        };
        let samples = [
            s(1, 1, 1.0, 2.0, true),
            s(1, 1, 9.0, 0.0, false), // infeasible: ignored
            s(1, 5, 2.0, 1.0, true),
            s(2, 1, 0.5, 3.0, true),
            s(2, 1, 0.4, 3.5, true), // dominated
            s(2, 5, 2.0, 2.0, true),
        ];
        let fixed = ReferencePoint {
            policy: ReferencePolicy::Fixed,
            point: [0.0, 4.0],
            ..ReferencePoint::default()
        };
        let hv = common_hypervolume(&samples, &fixed);
        assert_eq!(hv.reference, Some([0.0, 4.0]));
        // Seed 1: (−1, 2) → 1·2; (−2, 1) → 2·3. Seed 2: (−0.5, 3) → 0.5; (−2, 2) → 4.
        assert_eq!(hv.per_seed[&1], vec![(1.0, 2.0), (5.0, 6.0)]);
        assert_eq!(hv.per_seed[&2], vec![(1.0, 0.5), (5.0, 4.0)]);
        // Pooled at 1: (−1, 2) dominates (−0.5, 3): 2; at 5: (−2, 1): 6.
        assert_eq!(hv.pooled, vec![(1.0, 2.0), (5.0, 6.0)]);
        // nadir_margin: the nadir of every set together, (−0.5, 3), plus 10 % of the extent
        // (1.5, 2): one point for both seeds.
        let hv = common_hypervolume(&samples, &ReferencePoint::default());
        let r = hv.reference.unwrap();
        assert!(
            (r[0] + 0.35).abs() < 1e-12 && (r[1] - 3.2).abs() < 1e-12,
            "{r:?}"
        );
        assert!((hv.per_seed[&2][0].1 - 0.15 * 0.2).abs() < 1e-12);
        assert!(common_hypervolume(&samples[1..2], &fixed)
            .reference
            .is_none());
    }

    #[test]
    fn non_dominated_keeps_the_trade_off() {
        let pts = [
            (1.0, 1.0),
            (2.0, 2.0),
            (1.5, 3.0),
            (0.5, 0.5),
            (2.0, 1.5),
            (f64::NAN, 0.0),
        ];
        assert_eq!(
            non_dominated(&pts),
            vec![(0.5, 0.5), (1.0, 1.0), (2.0, 1.5)]
        );
    }
}
