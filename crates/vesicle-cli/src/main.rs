//! The `vesicle` command line. The only place that prints or exits.
//!
//! Exit codes: 0 success, 2 invalid input, 1 numerical failure (message on stderr).

mod cli;
mod figures;

fn main() {
    std::process::exit(cli::main());
}
