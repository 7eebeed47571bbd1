//! The `vesicle` command line as a library: the binary (`src/main.rs`) calls [`main`]; the
//! fuzz target of the argument layer (`fuzz/fuzz_targets/cli_args.rs`) calls [`parse_args`],
//! which parses without running anything.

mod cli;
mod figures;

pub use cli::{main, parse_args, ArgsError};
