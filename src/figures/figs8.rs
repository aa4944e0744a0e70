//! ESM Fig. S8: convergence of the Pareto front over the generations of the MO-CMA-ES runs of
//! one mass (`figures.figs8.mass`): (a) the non-dominated feasible members of the sampled
//! populations (`sweep`'s `samples`, generations `stages.sweep.sample_generations`; all seeds
//! pooled) in the (U, COT) plane, one line per generation; (b) the logged hypervolume of each
//! seed's run against the generation.

use super::stage::FigureStage;
use super::stage::{fig_err, figure_spec, nice_linear, Caption};
use super::style::{self, LegendPos, LineStyle, Marker, MarkerShape, Panel};
use super::{Figure, FigureError};
use crate::config::{mass_label, ResolvedConfig};
use crate::pipeline::frame::{bools, f64s};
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

        let hv = || d.hypervolume.values().flatten();
        let x = nice_linear("generation", hv().map(|p| p.0), false)?;
        let y = nice_linear("hypervolume in (−Ũ, COT~) [–]", hv().map(|p| p.1), false)?;
        let mut b = Panel::new(&areas[1], x, y)?;
        for (i, (seed, line)) in d.hypervolume.iter().enumerate() {
            b.line(
                line,
                LineStyle::solid(style::SERIES[[0, 1, 3, 5, 4, 6][i % 6]]),
                Some(&format!("seed {seed}")),
            )?;
        }
        b.legend(LegendPos::LowerRight)?;
        style::panel_tag(&areas[1], 1)
    }
}

fn samples_of(a: &Artefacts) -> Result<Vec<Sample>, StageError> {
    let df = a.frame("samples")?;
    let g: Vec<u64> = df
        .column("generation")?
        .u64()?
        .into_no_null_iter()
        .collect();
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

fn hypervolume_of(a: &Artefacts) -> Result<Vec<(f64, f64)>, StageError> {
    let df = a.frame("generations")?;
    let g: Vec<u64> = df
        .column("generation")?
        .u64()?
        .into_no_null_iter()
        .collect();
    let hv = f64s(df, "hypervolume")?;
    Ok(g.iter().zip(hv).map(|(&g, h)| (g as f64, h)).collect())
}

/// The `figs8` stage.
pub struct FigS8Stage;

impl FigureStage for FigS8Stage {
    type Drawing = FigS8;
    fn kind(&self) -> &'static str {
        "figs8"
    }
    fn code_module(&self) -> &'static str {
        module_path!()
    }
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec {
        let m = cfg.figures.figs8.mass;
        let mut s = figure_spec(cfg, "figs8");
        for &seed in &cfg.seeds {
            s = s.input(
                InstanceSpec::new("sweep", &[("m", mass_label(m)), ("seed", seed.to_string())]).id,
            );
        }
        s
    }
    fn draw(&self, ctx: &Ctx, inputs: &Inputs) -> Result<(FigS8, Caption), StageError> {
        let m: f64 = ctx.param("figures.figs8.mass")?;
        let mut samples = Vec::new();
        let mut hv = BTreeMap::new();
        for a in inputs.of_kind("sweep") {
            samples.extend(samples_of(a)?);
            let seed = a.spec.seed.unwrap_or(0);
            hv.insert(seed, hypervolume_of(a)?);
        }
        let data = s8_data(m, &samples, hv);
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
                 (b) the hypervolume of each run's first front in the minimised normalised \
                 objectives (−Ũ, COT~), w.r.t. the run's logged reference point, per generation: \
                 each run has its own reference point (`optimiser.reference_point`), so the \
                 curves show convergence, and their levels are not comparable between seeds.",
                style::scientific(m),
                gens.join(", ")
            ),
            panels: vec![
                "(a) sampled fronts per generation".into(),
                "(b) hypervolume against generation, one line per seed".into(),
            ],
            differences: vec![
                "The generations sampled are `stages.sweep.sample_generations` of the profile \
                 (the paper's run has 500 generations)."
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
