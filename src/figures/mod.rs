//! Figures of the paper and its ESM, rendered with plotters to PNG and SVG (issue 6).
//!
//! Layering (STYLE.md principle 10): each figure module has a **pure data-extraction function**
//! (inputs in, plain series out, tested) and a separate **renderer** that turns those series into
//! a drawing. Files are named after the paper's figure numbers (`figs4.rs` is ESM Fig. S4).
//!
//! * [`style`]: the shared look (sizes at print quality, the paper's colours, the embedded font,
//!   decade-ticked log axes, legends that avoid the data, multi-panel grids with (a)…(f) tags).
//! * [`output`]: [`FigureOutput`] renders one [`Figure`] to an in-memory RGB bitmap (PNG with
//!   provenance text chunks) and to SVG (with a `<metadata>` element), and writes both plus a
//!   `<name>.provenance.json` sidecar atomically. Provenance is *supplied by the caller* (the
//!   pipeline); nothing here computes it.
//! * [`figs4`], [`figs9`]: the two figures that need only the model library.
//! * [`html`]: the self-contained HTML page of a run (`index.html`) and the pieces the diff
//!   page shares.
//! * [`report`]: the reproduction report (`REPORT.md`, `report.json`), published beside the
//!   figures. It is a stage of the study, not a figure, but it reads the figures' data readers
//!   ([`empirical`]) and Fig. S4's series ([`figs4`]), and `figures` sits above `stages` in the
//!   folders' import graph (which has no cycle), so it lives here.
//!
//! Text is drawn with DejaVu Sans compiled into the binary ([`style::register_fonts`]): no
//! fontconfig, freetype or system font is used, so rendering works on a bare machine.
//!
//! `docs/figures.md` records the decisions (provenance keys, markup for subscripts, sizes,
//! legend policy) and what a new figure module has to follow.

pub mod diff;
pub mod empirical;
pub mod fig2;
pub mod fig3;
pub mod fig4;
pub mod fig5;
pub mod figs12;
pub mod figs4;
pub mod figs6;
pub mod figs8;
pub mod figs9;
pub mod figs_convergence;
pub mod figure;
pub mod html;
pub mod model_figures;
pub mod output;
pub mod readme;
pub mod report;
pub mod sidecar;
pub mod stage;
pub mod style;

pub use figure::{Figure, FigureError};
pub use output::{render_png, render_svg, FigureOutput, ProvenanceStamp, WrittenFigure};
