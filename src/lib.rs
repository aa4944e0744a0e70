//! swimopt: the optimal shape and motion of undulatory swimmers (Tokić & Yue 2012,
//! Proc. R. Soc. B 279:3065), reproduced from first principles.
//!
//! Layering (see `ARCHITECTURE.md`): [`model`] and [`optim`] are pure libraries (no I/O, no
//! clocks, no globals; randomness arrives as a seeded generator). [`config`] reads and validates
//! `pipeline.yaml`; [`pipeline`] is the engine that runs stages over a content-addressed
//! artefact store, knowing no study; [`stages`] and [`figures`] are the study's stages, and
//! [`study`] registers them into the engine (the composition root). [`audit`] reads the store.
//! The CLI in `src/cli/` sits on top and only parses arguments, reads and writes files, and
//! calls one library function.

pub mod audit;
pub mod config;
pub mod figures;
pub mod model;
pub mod optim;
pub mod pipeline;
pub mod stages;
pub mod study;
pub mod swimmer_problem;
