//! The `forage` command: the imperative shell around the library. It owns files, threads,
//! the progress bar, the printed table and the exit code.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    restore_sigpipe();
    let args = cli::Args::parse_or_exit();
    match cli::execute(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            let code = cli::exit_code(&error);
            if code == cli::interrupt::EXIT_CODE {
                // Not an error: the message says what was kept and how to go on.
                eprintln!("{}", cli::describe(&error));
            } else {
                eprintln!("error: {}", cli::describe(&error));
            }
            ExitCode::from(code)
        }
    }
}

/// Rust ignores SIGPIPE, so printing into a closed pipe (`forage run | head`) would panic;
/// like other command-line tools, forage ends quietly instead when its reader goes away.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to its default at start-up, before any thread
    // exists, has no precondition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
