//! The convergence study's figure (ESM 1.3.1; not a figure of the paper): for each mass of
//! `stages.convergence.masses` (columns), the U-optimal U, the COT-optimal COT and the
//! hypervolume (rows) of the merged fronts against the evaluations per run n_pop · n_gen (log
//! axis), one colour per seed count, the marker telling the shape of the setting (square:
//! n_pop > n_gen, circle: n_pop = n_gen, star: n_pop < n_gen). The paper's setting is ringed;
//! a dashed grey line marks the largest setting's value. Data: `convergence`'s `settings`.

use super::stage::{fig_err, nice_linear, Caption, FigureStage};
use super::style::{
    self, legend_strip, legend_strip_height, panel_grid, panel_tag, Axis, Dash, LegendSymbol,
    LineStyle, Marker, MarkerShape, Panel,
};
use super::{Figure, FigureError};
use crate::config::ResolvedConfig;
use crate::pipeline::frame::{bools, f64s};
use crate::pipeline::stage::{Ctx, Inputs, InstanceSpec, StageError};
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend};
use polars_core::prelude::DataFrame;

/// One row of `convergence`'s `settings`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettingPoint {
    pub m: f64,
    pub population: u64,
    pub generations: u64,
    pub seeds: u64,
    /// U-optimal U \[m/s\], COT-optimal COT, hypervolume.
    pub values: [f64; 3],
    pub paper: bool,
    pub largest: bool,
}

/// The quantities of the rows: (label, caption words).
pub const ROWS: [(&str, &str); 3] = [
    ("U_{max} [m s^{-1}]", "the U-optimal organism's U"),
    ("COT_{min} [–]", "the COT-optimal organism's COT"),
    ("hypervolume [–]", "the hypervolume of the merged front"),
];

/// The series of the figure.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergenceData {
    /// The masses, ascending.
    pub masses: Vec<f64>,
    pub points: Vec<SettingPoint>,
}

/// Read the `settings` frame (pure).
pub fn convergence_data(df: &DataFrame) -> Result<ConvergenceData, StageError> {
    let u64s = |c: &str| -> Result<Vec<u64>, StageError> {
        Ok(df.column(c)?.u64()?.into_no_null_iter().collect())
    };
    let (m, pop, gen, k) = (
        f64s(df, "m")?,
        u64s("population")?,
        u64s("generations")?,
        u64s("seeds")?,
    );
    let (u, cot, hv) = (
        f64s(df, "U_max")?,
        f64s(df, "COT_min")?,
        f64s(df, "hypervolume")?,
    );
    let (paper, largest) = (bools(df, "paper")?, bools(df, "largest")?);
    let points: Vec<SettingPoint> = (0..df.height())
        .map(|i| SettingPoint {
            m: m[i],
            population: pop[i],
            generations: gen[i],
            seeds: k[i],
            values: [u[i], cot[i], hv[i]],
            paper: paper[i],
            largest: largest[i],
        })
        .collect();
    let mut masses: Vec<f64> = points.iter().map(|p| p.m).collect();
    masses.sort_by(f64::total_cmp);
    masses.dedup();
    Ok(ConvergenceData { masses, points })
}

/// The renderer.
#[derive(Debug, Clone)]
pub struct FigConvergence {
    pub data: ConvergenceData,
}

fn shape_of(p: &SettingPoint) -> MarkerShape {
    match p.population.cmp(&p.generations) {
        std::cmp::Ordering::Greater => MarkerShape::FilledSquare,
        std::cmp::Ordering::Equal => MarkerShape::FilledCircle,
        std::cmp::Ordering::Less => MarkerShape::Star,
    }
}

impl Figure for FigConvergence {
    fn name(&self) -> &str {
        "figs_convergence"
    }
    fn size(&self) -> (u32, u32) {
        let (w, h) = style::grid_size(3, self.data.masses.len().max(1) as u32);
        (w.max(2 * style::GRID_PANEL.0), h + legend_strip_height(2))
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        let d = &self.data;
        let cols = d.masses.len().max(1);
        let (strip, grid) = root.split_vertically(legend_strip_height(2));
        let areas = panel_grid(&grid, 3, cols);
        let mut counts: Vec<u64> = d.points.iter().map(|p| p.seeds).collect();
        counts.sort_unstable();
        counts.dedup();
        let mut entries: Vec<(LegendSymbol, String)> = Vec::new();
        for (row, (label, _)) in ROWS.iter().enumerate() {
            for (col, &m) in d.masses.iter().enumerate() {
                let i = row * cols + col;
                let area = &areas[i];
                let pts: Vec<&SettingPoint> = d.points.iter().filter(|p| p.m == m).collect();
                let evals = |p: &SettingPoint| (p.population * p.generations) as f64;
                let x = Axis::log_covering("n_{pop} n_{gen}", pts.iter().map(|p| evals(p)))?;
                let y = nice_linear(label, pts.iter().map(|p| p.values[row]), false)?;
                let mut panel = Panel::new(area, x, y)?;
                if let Some(l) = pts.iter().find(|p| p.largest) {
                    let v = l.values[row];
                    let (x0, x1) = panel.axes().0.plot_range();
                    panel.line(
                        &[(10f64.powf(x0), v), (10f64.powf(x1), v)],
                        LineStyle::thin(style::REFERENCE, Dash::Dashed),
                        Some("largest setting"),
                    )?;
                }
                // The paper's ring first: the setting's own marker stays visible inside it.
                let paper: Vec<(f64, f64)> = pts
                    .iter()
                    .filter(|p| p.paper)
                    .map(|p| (evals(p), p.values[row]))
                    .collect();
                panel.markers(
                    &paper,
                    Marker {
                        size: 2 * style::MARKER_SIZE,
                        ..Marker::new(MarkerShape::OpenCircle, style::CETACEAN)
                    },
                    None,
                )?;
                for (j, &k) in counts.iter().enumerate() {
                    let colour = style::SERIES[[0, 1, 3, 5, 4, 6][j % 6]];
                    let mut series: Vec<&&SettingPoint> =
                        pts.iter().filter(|p| p.seeds == k).collect();
                    series.sort_by_key(|p| (p.population * p.generations, p.population));
                    let line: Vec<(f64, f64)> =
                        series.iter().map(|p| (evals(p), p.values[row])).collect();
                    let seeds = format!("{k} seed{}", if k == 1 { "" } else { "s" });
                    panel.line(&line, LineStyle::thin(colour, Dash::Solid), Some(&seeds))?;
                    for p in &series {
                        panel.markers(
                            &[(evals(p), p.values[row])],
                            Marker::new(shape_of(p), colour),
                            None,
                        )?;
                    }
                }
                if row == 0 {
                    style::title(area, &format!("m = {} kg", style::scientific(m)))?;
                }
                for e in panel.legend_entries() {
                    if !entries.iter().any(|(_, l)| *l == e.1) {
                        entries.push(e.clone());
                    }
                }
                panel_tag(area, i)?;
            }
        }
        let black = style::CETACEAN;
        for (shape, label) in [
            (MarkerShape::FilledSquare, "n_{pop} > n_{gen}"),
            (MarkerShape::FilledCircle, "n_{pop} = n_{gen}"),
            (MarkerShape::Star, "n_{pop} < n_{gen}"),
        ] {
            entries.push((
                LegendSymbol::Marker(Marker::new(shape, black)),
                label.into(),
            ));
        }
        entries.push((
            LegendSymbol::Marker(Marker {
                size: 2 * style::MARKER_SIZE,
                ..Marker::new(MarkerShape::OpenCircle, black)
            }),
            "paper setting".into(),
        ));
        legend_strip(&strip, &entries)
    }
}

/// The `figs_convergence` stage.
pub struct FigConvergenceStage;

impl FigureStage for FigConvergenceStage {
    type Drawing = FigConvergence;
    crate::stage_kind!("figs_convergence");
    fn declare(&self, cfg: &ResolvedConfig) -> InstanceSpec {
        InstanceSpec::new("figs_convergence", &[])
            .param(cfg, "figures.out_dir")
            .input("convergence")
    }
    fn draw(&self, _ctx: &Ctx, inputs: &Inputs) -> Result<(FigConvergence, Caption), StageError> {
        let a = inputs.get("convergence")?;
        let data = convergence_data(a.frame("settings")?)?;
        if data.points.is_empty() {
            return Err(fig_err(FigureError::InvalidInput(
                "the convergence study has no setting".into(),
            )));
        }
        let summary = a.json("summary")?;
        let setting = |k: &str| {
            let s = &summary[k];
            format!(
                "{} × {} with {} seeds",
                s["population"], s["generations"], s["seeds"]
            )
        };
        let mut settings: Vec<(u64, u64)> = data
            .points
            .iter()
            .map(|p| (p.population, p.generations))
            .collect();
        settings.sort_unstable();
        settings.dedup();
        let listed: Vec<String> = settings.iter().map(|(p, g)| format!("{p} × {g}")).collect();
        let caption = Caption {
            name: "figs_convergence".into(),
            title: "Convergence study: the optima and the hypervolume against n_pop, n_gen and \
                    the number of seeds"
                .into(),
            text: format!(
                "For each mass (columns; `stages.convergence.masses`), {}, {} and {} \
                 (rows) of the front of the first k seeds' MO-CMA-ES runs merged, against the \
                 evaluations per run n_pop · n_gen (log axis), for the settings n_pop × n_gen \
                 {} (`stages.convergence.settings`); one colour per seed count k, the marker \
                 tells the setting's shape (square n_pop > n_gen, circle n_pop = n_gen, star \
                 n_pop < n_gen). The hypervolume is in the minimised normalised objectives \
                 (−Ũ, COT~) with one reference point per mass (all of its fronts' nadir plus \
                 `optimiser.reference_point.margin` times their extent, or the fixed point), so \
                 the values of one mass are comparable. Ringed: the paper's setting, {}; dashed \
                 grey: the value of the largest setting, {}. The gaps are in the `convergence` \
                 stage's `summary`.",
                ROWS[0].1,
                ROWS[1].1,
                ROWS[2].1,
                listed.join(", "),
                setting("paper_setting"),
                setting("largest_setting"),
            ),
            panels: (0..3)
                .flat_map(|r| {
                    data.masses
                        .iter()
                        .map(move |&m| format!("{} at m = {} kg", ROWS[r].1, style::scientific(m)))
                })
                .enumerate()
                .map(|(i, t)| format!("{} {t}", style::tag(i)))
                .collect(),
            differences: vec![
                "Not a figure of the paper: ESM 1.3.1 states that convergence tests were done \
                 with respect to n_pop and n_gen for several masses, without showing them."
                    .into(),
            ],
        };
        Ok((FigConvergence { data }, caption))
    }
}
