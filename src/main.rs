//! The `swimopt` command line. Thin: each subcommand lives in `src/cli/` and calls the library.

mod cli;

fn main() {
    std::process::exit(cli::main());
}
