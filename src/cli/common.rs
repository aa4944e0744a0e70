//! What the pipeline subcommands share: opening the session.

use super::GlobalArgs;
use swimopt::config::ResolvedConfig;
use swimopt::pipeline::code::CodeFingerprints;
use swimopt::pipeline::session::Session;
use swimopt::study::{self, OpenError, SessionOptions};

/// Test hook: see [`CodeFingerprints::with_salt`].
const SALT_ENV: &str = "SWIMOPT_TEST_CODE_SALT";

/// Load the config and the DAG, open the store.
pub fn open(g: &GlobalArgs, profile: Option<&str>) -> Result<Session<ResolvedConfig>, OpenError> {
    let mut code = CodeFingerprints::builtin();
    if let Ok(spec) = std::env::var(SALT_ENV) {
        code = code.with_salt(&spec);
    }
    study::open(SessionOptions {
        config: &g.config,
        store: g.store.as_deref(),
        profile,
        code,
    })
}
