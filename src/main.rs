//! The `swimopt` command line. Thin: each subcommand lives in `src/cli/` and calls the library.

mod cli;

fn main() {
    // `swimopt diff | head` should end quietly, as other Unix tools do, not panic in println!
    // (Rust ignores SIGPIPE by default, so a closed pipe becomes a write error).
    #[cfg(unix)]
    // SAFETY: restoring a signal's default disposition before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::process::exit(cli::main());
}
