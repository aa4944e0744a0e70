//! `similarity`: the shape similarity S of Appendix A(c) between each species outline of
//! `data/outlines/` and the organisms of Π(m),
//! `S = 1 − ∫₀¹ |d(x) − d_r(x)| / max d_r dx`, with d the organism's height d/L (eq. 9,
//! `ShapeParams::height(√(x/L))`) and d_r the outline's (linearly interpolated). The integral
//! is the trapezoidal rule on `stages.similarity.samples` + 1 equally spaced points.
//!
//! Mass range of a specimen: its mass from its length, m = 12.62 L^3.11 (the outlines give no
//! mass), and the study's masses within a factor 10^0.5 of it (half a decade each side,
//! inclusive); when none is, the nearest mass (in log m). An outline without a length is
//! compared with every mass. The best match is the organism of largest S over the fronts of
//! those masses: shape only (`stages.similarity.kinematics_weight` must be 0; kinematics are not
//! weighed in yet). Where two specimens of a species exist, `pairs` gives S between them (each
//! as the reference in turn) and the difference of their best-match S. `seed_spread`: per
//! outline, the spread over the seeds of the best S among the members of Π(m) each seed
//! contributed (the front's `seed` column), so that Π's best S is the largest of them.

use super::common::{f64s, fail, FrameBuilder};
use super::outlines::{outline_path, parse_outline, Outline, OUTLINES};
use crate::config::schema::SimilarityStage;
use crate::config::ResolvedConfig;
use crate::model::shape::ShapeParams;
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, Outputs, Stage, StageError};
use crate::stages::ids::{input_mass, per_mass_inputs};
use polars_core::prelude::DataFrame;

/// Half-width of a specimen's mass range, in decades.
pub const MASS_RANGE_DECADES: f64 = 0.5;

/// S between a height profile `d` and a reference `d_r`, both sampled at the same equally
/// spaced points on [0, 1] (trapezoidal rule).
pub fn similarity(d: &[f64], d_r: &[f64]) -> f64 {
    let max_r = d_r.iter().copied().fold(0.0, f64::max);
    let n = d.len() - 1;
    let diff: Vec<f64> = d.iter().zip(d_r).map(|(a, b)| (a - b).abs()).collect();
    let integral = (diff[0] + diff[n]) / 2.0 + diff[1..n].iter().sum::<f64>();
    1.0 - integral / n as f64 / max_r
}

/// The sample points x/L = k/n, k = 0..=n.
pub fn sample_points(n: usize) -> Vec<f64> {
    (0..=n).map(|k| k as f64 / n as f64).collect()
}

/// d/L of an organism at the points `x`.
pub fn organism_height(shape: &ShapeParams, x: &[f64]) -> Vec<f64> {
    x.iter().map(|&x| shape.height(x.sqrt())).collect()
}

/// The mass of a specimen of length `l` \[m\]: 12.62 l^3.11 \[kg\].
pub fn mass_from_length(l: f64) -> f64 {
    12.62 * l.powf(3.11)
}

/// The similarity stage.
pub struct Similarity;

fn selected(cfg_species: &[String]) -> Vec<&'static str> {
    OUTLINES
        .iter()
        .copied()
        .filter(|s| cfg_species.is_empty() || cfg_species.iter().any(|c| c == s))
        .collect()
}

/// The species name of a stem without the specimen tag (for pairing specimens).
fn species_key(o: &Outline) -> String {
    o.species.clone()
}

impl Stage<ResolvedConfig> for Similarity {
    crate::stage_kind!("similarity");
    fn instances(&self, cfg: &ResolvedConfig) -> Vec<InstanceSpec> {
        let mut s = InstanceSpec::new("similarity", &[])
            .param(cfg, "stages.similarity")
            .value("mass_range_decades", MASS_RANGE_DECADES);
        for stem in selected(&cfg.stages.similarity.species) {
            s = s.data_file(&outline_path(stem));
        }
        s = per_mass_inputs(s, "front", &cfg.masses);
        vec![s]
    }
    fn run(&self, ctx: &Ctx, inputs: &Inputs) -> Result<Outputs, StageError> {
        let settings: SimilarityStage = ctx.param("stages.similarity")?;
        if settings.kinematics_weight != 0.0 {
            return Err(fail(
                "stages.similarity.kinematics_weight: only 0 (shape only) is implemented",
            ));
        }
        let x = sample_points(settings.samples.max(2));
        let fronts = front_heights(inputs, &x)?;
        let masses: Vec<f64> = fronts.iter().map(|f| f.0).collect();

        let mut outlines = Vec::new();
        for stem in selected(&settings.species) {
            let rel = outline_path(stem);
            let o = parse_outline(&rel, stem, ctx.data_file(&rel)?).map_err(fail)?;
            outlines.push(o);
        }
        let mut rows = MatchRows::default();
        let mut profiles = ProfileRows::default();
        let mut best_s: Vec<f64> = Vec::new();
        let mut seed_rows: (Vec<String>, Vec<f64>, Vec<f64>, Vec<u64>) = Default::default();
        for o in &outlines {
            ctx.check_cancelled()?;
            let d_r: Vec<f64> = x.iter().map(|&v| o.height_at(v)).collect();
            let m_spec = o.length_m.map(mass_from_length);
            let in_range = masses_near(&masses, m_spec);
            let mut best: Option<(f64, usize, usize)> = None;
            let mut by_seed: std::collections::BTreeMap<u64, f64> = Default::default();
            let mut n_org = 0;
            for &k in &in_range {
                for (i, h) in fronts[k].2.iter().enumerate() {
                    n_org += 1;
                    let s = similarity(h, &d_r);
                    if best.is_none_or(|(bs, _, _)| s > bs) {
                        best = Some((s, k, i));
                    }
                    let e = by_seed.entry(fronts[k].3[i]).or_insert(f64::NEG_INFINITY);
                    *e = e.max(s);
                }
            }
            let sp = crate::stages::spread::Spread::of(by_seed.into_values());
            seed_rows.0.push(o.stem.clone());
            seed_rows.1.push(sp.min);
            seed_rows.2.push(sp.max);
            seed_rows.3.push(sp.n_seeds as u64);
            rows.stem.push(o.stem.clone());
            rows.species.push(o.species.clone());
            rows.scientific.push(o.scientific_name.clone());
            rows.length.push(o.length_m.unwrap_or(f64::NAN));
            rows.m_specimen.push(m_spec.unwrap_or(f64::NAN));
            rows.m_lo
                .push(in_range.first().map_or(f64::NAN, |&k| masses[k]));
            rows.m_hi
                .push(in_range.last().map_or(f64::NAN, |&k| masses[k]));
            rows.n_masses.push(in_range.len() as u64);
            rows.n_organisms.push(n_org as u64);
            best_s.push(best.map_or(f64::NAN, |b| b.0));
            rows.best_s.push(best.map_or(f64::NAN, |b| b.0));
            rows.best_m.push(best.map_or(f64::NAN, |b| masses[b.1]));
            rows.best_row.push(best.map_or(u64::MAX, |b| b.2 as u64));
            for (c, name) in MATCH_VALUES.iter().enumerate() {
                let v = match best {
                    Some((_, k, i)) => f64s(fronts[k].1, name)?[i],
                    None => f64::NAN,
                };
                rows.values[c].push(v);
            }
            if let Some((_, k, i)) = best {
                for (j, &xv) in x.iter().enumerate() {
                    profiles.stem.push(o.stem.clone());
                    profiles.x.push(xv);
                    profiles.outline.push(d_r[j]);
                    profiles.organism.push(fronts[k].2[i][j]);
                }
            }
        }
        let pairs = same_species_pairs(&outlines, &x, &best_s).frame()?;
        let mut fb = FrameBuilder::new()
            .str("outline", rows.stem)
            .str("species", rows.species)
            .str("scientific_name", rows.scientific)
            .f64("specimen_length_m", rows.length)
            .f64("m_specimen", rows.m_specimen)
            .f64("m_lo", rows.m_lo)
            .f64("m_hi", rows.m_hi)
            .u64("n_masses", rows.n_masses)
            .u64("n_organisms", rows.n_organisms)
            .f64("S", rows.best_s)
            .f64("m", rows.best_m)
            .u64("front_row", rows.best_row);
        for (c, name) in MATCH_VALUES.iter().enumerate() {
            fb = fb.f64(name, std::mem::take(&mut rows.values[c]));
        }
        let matches = fb.build()?;
        let profiles = FrameBuilder::new()
            .str("outline", profiles.stem)
            .f64("x_over_L", profiles.x)
            .f64("outline_height_over_L", profiles.outline)
            .f64("organism_height_over_L", profiles.organism)
            .build()?;
        let seed_spread = FrameBuilder::new()
            .str("outline", seed_rows.0)
            .f64("S_min", seed_rows.1)
            .f64("S_max", seed_rows.2)
            .u64("n_seeds", seed_rows.3)
            .build()?;
        Ok(Outputs::default()
            .frame("matches", matches)
            .frame("profiles", profiles)
            .frame("pairs", pairs)
            .frame("seed_spread", seed_spread))
    }
}

/// A front with each organism's sampled height and seed: (m, front, heights, seeds).
type FrontHeights<'a> = (f64, &'a DataFrame, Vec<Vec<f64>>, Vec<u64>);

/// The `front[m]` inputs, mass ascending, with each organism's height sampled at `x`.
fn front_heights<'a>(inputs: &'a Inputs, x: &[f64]) -> Result<Vec<FrontHeights<'a>>, StageError> {
    let mut fronts: Vec<FrontHeights> = Vec::new();
    for a in inputs.of_kind("front") {
        let m = input_mass(a)?;
        let df = a.frame("front")?;
        let cols: Vec<Vec<f64>> = ["D_over_L", "B_over_L", "C0", "C1", "C2"]
            .iter()
            .map(|c| f64s(df, c))
            .collect::<Result<_, _>>()?;
        let heights = (0..df.height())
            .map(|i| {
                let shape = ShapeParams {
                    tail_height: cols[0][i],
                    width: cols[1][i],
                    coefficients: [cols[2][i], cols[3][i], cols[4][i]],
                };
                organism_height(&shape, x)
            })
            .collect();
        let seeds: Vec<u64> = match df.column("seed") {
            Ok(c) => c
                .cast(&polars_core::prelude::DataType::UInt64)?
                .u64()?
                .into_no_null_iter()
                .collect(),
            Err(_) => vec![0; df.height()],
        };
        fronts.push((m, df, heights, seeds));
    }
    fronts.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(fronts)
}

/// Indices of the masses within [`MASS_RANGE_DECADES`] of the specimen's mass `m_spec` (the
/// closest one if none is; every mass without a specimen mass).
fn masses_near(masses: &[f64], m_spec: Option<f64>) -> Vec<usize> {
    let Some(ms) = m_spec else {
        return (0..masses.len()).collect();
    };
    let lo = ms / 10f64.powf(MASS_RANGE_DECADES);
    let hi = ms * 10f64.powf(MASS_RANGE_DECADES);
    let v: Vec<usize> = (0..masses.len())
        .filter(|&k| masses[k] >= lo && masses[k] <= hi)
        .collect();
    if !v.is_empty() {
        return v;
    }
    (0..masses.len())
        .min_by(|&a, &b| {
            (masses[a] / ms)
                .log10()
                .abs()
                .total_cmp(&(masses[b] / ms).log10().abs())
        })
        .into_iter()
        .collect()
}

/// Every pair of outlines of one species: S of each against the other, and how far their best
/// matches' S differ (how much S varies between specimens).
fn same_species_pairs(outlines: &[Outline], x: &[f64], best_s: &[f64]) -> PairRows {
    let mut pairs = PairRows::default();
    for a in 0..outlines.len() {
        for b in a + 1..outlines.len() {
            if species_key(&outlines[a]) != species_key(&outlines[b]) {
                continue;
            }
            let da: Vec<f64> = x.iter().map(|&v| outlines[a].height_at(v)).collect();
            let db: Vec<f64> = x.iter().map(|&v| outlines[b].height_at(v)).collect();
            pairs.species.push(outlines[a].species.clone());
            pairs.a.push(outlines[a].stem.clone());
            pairs.b.push(outlines[b].stem.clone());
            pairs.s_ab.push(similarity(&da, &db));
            pairs.s_ba.push(similarity(&db, &da));
            pairs.best_a.push(best_s[a]);
            pairs.best_b.push(best_s[b]);
            pairs.best_diff.push((best_s[a] - best_s[b]).abs());
        }
    }
    pairs
}

/// Columns of the best-matching organism copied into `matches`.
pub const MATCH_VALUES: [&str; 8] = ["D_over_L", "B_over_L", "C0", "C1", "C2", "U", "COT", "Re"];

#[derive(Default)]
struct MatchRows {
    stem: Vec<String>,
    species: Vec<String>,
    scientific: Vec<String>,
    length: Vec<f64>,
    m_specimen: Vec<f64>,
    m_lo: Vec<f64>,
    m_hi: Vec<f64>,
    n_masses: Vec<u64>,
    n_organisms: Vec<u64>,
    best_s: Vec<f64>,
    best_m: Vec<f64>,
    best_row: Vec<u64>,
    values: [Vec<f64>; 8],
}

#[derive(Default)]
struct ProfileRows {
    stem: Vec<String>,
    x: Vec<f64>,
    outline: Vec<f64>,
    organism: Vec<f64>,
}

#[derive(Default)]
struct PairRows {
    species: Vec<String>,
    a: Vec<String>,
    b: Vec<String>,
    s_ab: Vec<f64>,
    s_ba: Vec<f64>,
    best_a: Vec<f64>,
    best_b: Vec<f64>,
    best_diff: Vec<f64>,
}

impl PairRows {
    /// The `pairs` artefact.
    fn frame(self) -> Result<DataFrame, StageError> {
        FrameBuilder::new()
            .str("species", self.species)
            .str("outline_a", self.a)
            .str("outline_b", self.b)
            .f64("S_a_ref_b", self.s_ab)
            .f64("S_b_ref_a", self.s_ba)
            .f64("best_S_a", self.best_a)
            .f64("best_S_b", self.best_b)
            .f64("best_S_spread", self.best_diff)
            .build()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_outline_with_itself_is_one_and_a_scaled_copy_is_exact() {
        // d_r(x) = 4 x (1 − x) on 101 points: ∫ d_r = 2/3 exactly for the trapezoidal rule up
        // to O(h²); use the discrete sum for the exact expectation.
        let x = sample_points(100);
        let d_r: Vec<f64> = x.iter().map(|x| 4.0 * x * (1.0 - x)).collect();
        assert_eq!(similarity(&d_r, &d_r), 1.0);
        let n = 100.0;
        let trap = (d_r[0] + d_r[100]) / 2.0 + d_r[1..100].iter().sum::<f64>();
        for k in [0.5, 0.9, 1.25] {
            let d: Vec<f64> = d_r.iter().map(|v| k * v).collect();
            let expected = 1.0 - (k - 1.0f64).abs() * trap / n / 1.0;
            assert!((similarity(&d, &d_r) - expected).abs() < 1e-14, "{k}");
        }
        // And against the exact integral: S = 1 − |k − 1|·(2/3)/1, to O(h²).
        let d: Vec<f64> = d_r.iter().map(|v| 0.5 * v).collect();
        assert!((similarity(&d, &d_r) - (1.0 - 0.5 * 2.0 / 3.0)).abs() < 1e-4);
    }

    #[test]
    fn mass_from_length_is_the_papers_relation() {
        assert!((mass_from_length(1.0) - 12.62).abs() < 1e-12);
        assert!((mass_from_length(0.39) - 12.62 * 0.39f64.powf(3.11)).abs() < 1e-15);
    }
}
