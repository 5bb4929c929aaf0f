//! The `lfo` command line: argument handling and printing only; the work is in the library.

mod cli;

use clap::Parser;

fn main() {
    let args = cli::Cli::parse();
    let code = match cli::run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("lfo: {}", e.message);
            e.code
        }
    };
    std::process::exit(code);
}
