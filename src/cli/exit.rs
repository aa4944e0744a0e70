//! Exit statuses, decided here and nowhere else (ripgrep's convention):
//!
//! | status | meaning |
//! |---|---|
//! | 0 | ok (for `diff`: nothing changed) |
//! | 1 | the work failed: a stage, a bad input line, a mismatch, a change found by `diff`, an I/O failure while working |
//! | 2 | usage or configuration: a bad option or config value, an unknown name, a file that cannot be the input |
//! | 128 + signal | interrupted: 130 Ctrl-C (SIGINT), 143 SIGTERM, 129 SIGHUP |
//!
//! A subcommand returns `anyhow::Result<Outcome>`: what it found, or the error that stopped it.
//! An error is a usage error when any cause in its chain is one of the library's usage or
//! configuration errors (or a [`Usage`] raised by the CLI itself); every other error is a failure
//! of the work.

use swimopt::audit::AuditError;
use swimopt::config::ConfigError;
use swimopt::pipeline::graph::GraphError;
use swimopt::pipeline::ops::PipelineError;
use swimopt::pipeline::slurm::SlurmError;
use swimopt::study::OpenError;

/// Success.
pub const OK: i32 = 0;
/// The work failed.
pub const FAILURE: i32 = 1;
/// A usage or configuration error.
pub const USAGE: i32 = 2;
/// The exit status of a run stopped by `signal`: 128 + its number, as a shell reports a process
/// the signal killed (130 for Ctrl-C).
pub fn interrupted(signal: i32) -> i32 {
    128 + signal
}

/// How a subcommand that ran to its end came out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Everything asked was done (and, for `diff`, nothing changed).
    Success,
    /// The work was done but something failed or differs (a stage, a bad line, a mismatch, a
    /// change); what it was has been reported.
    Failure,
    /// A signal (SIGINT, SIGTERM, SIGHUP) stopped it.
    Interrupted { signal: i32 },
}

impl Outcome {
    /// [`Outcome::Failure`] when `failed`, else [`Outcome::Success`].
    pub fn failed_if(failed: bool) -> Outcome {
        if failed {
            Outcome::Failure
        } else {
            Outcome::Success
        }
    }
}

/// A usage error found by the CLI itself (an option value that is not allowed).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Usage(pub String);

/// The exit status of a subcommand's result.
pub fn code(result: &anyhow::Result<Outcome>) -> i32 {
    match result {
        Ok(Outcome::Success) => OK,
        Ok(Outcome::Failure) => FAILURE,
        Ok(Outcome::Interrupted { signal }) => interrupted(*signal),
        Err(e) => error_code(e),
    }
}

/// The exit status of an error: [`USAGE`] when a cause is a usage or configuration error, else
/// [`FAILURE`].
pub fn error_code(e: &anyhow::Error) -> i32 {
    if e.chain().any(is_usage) {
        USAGE
    } else {
        FAILURE
    }
}

fn is_usage(cause: &(dyn std::error::Error + 'static)) -> bool {
    if cause.is::<Usage>() || cause.is::<ConfigError>() || cause.is::<GraphError>() {
        return true;
    }
    if let Some(e) = cause.downcast_ref::<PipelineError>() {
        return e.is_usage();
    }
    if let Some(e) = cause.downcast_ref::<OpenError>() {
        return match e {
            OpenError::Config(_) => true,
            OpenError::Pipeline(p) => p.is_usage(),
        };
    }
    if let Some(e) = cause.downcast_ref::<SlurmError>() {
        return match e {
            SlurmError::Pipeline(p) => p.is_usage(),
            SlurmError::Active { .. } => true,
            _ => false,
        };
    }
    if let Some(e) = cause.downcast_ref::<AuditError>() {
        return matches!(
            e,
            AuditError::NoRuns(_)
                | AuditError::UnknownRun { .. }
                | AuditError::Figure { .. }
                | AuditError::UnknownFigure { .. }
                | AuditError::Unknown(_)
        );
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    #[test]
    fn usage_errors_anywhere_in_the_chain_give_2_and_other_errors_1() {
        let usage: anyhow::Result<Outcome> =
            Err(anyhow::Error::new(Usage("--tolerance -1".into())).context("diff"));
        assert_eq!(code(&usage), USAGE);
        let io: anyhow::Result<Outcome> =
            Err(std::io::Error::other("disk full")).context("writing the store");
        assert_eq!(code(&io), FAILURE);
        let unknown = AuditError::UnknownRun {
            name: "x".into(),
            hint: String::new(),
        };
        assert_eq!(code(&Err(unknown.into())), USAGE);
        assert_eq!(
            code(&Err(AuditError::Lineage("gone".into()).into())),
            FAILURE
        );
        assert_eq!(code(&Ok(Outcome::Interrupted { signal: 2 })), 130);
        assert_eq!(code(&Ok(Outcome::Interrupted { signal: 15 })), 143);
        assert_eq!(code(&Ok(Outcome::failed_if(true))), FAILURE);
        assert_eq!(code(&Ok(Outcome::failed_if(false))), OK);
    }
}
