//! The `lfo` command line: argument handling and printing only; the work is in the library.

#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod cli;

use clap::Parser;

fn main() {
    // Die quietly like other command-line tools when the reader of stdout goes away
    // (`lfo split ... | head`), instead of panicking on the failed write.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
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
