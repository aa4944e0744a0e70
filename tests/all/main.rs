//! The integration tests, in one test binary (one link of the crate and its dependencies, as
//! ripgrep does): the model's physics, the optimisers, the `eval` contract, the pipeline engine
//! end to end, the study's stages, the figures, the audit commands, the reproduction report and
//! the Slurm executor (against a fake sbatch/squeue). Shared helpers are in [`harness`].

mod harness;

mod audit;
mod cli_eval;
mod figures;
mod hardening;
mod layering;
mod model;
mod optim;
mod pipeline;
mod report;
mod results;
mod slurm;
mod spread;
mod stages;
