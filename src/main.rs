//! The `forage` command: the imperative shell around the library. It owns files, threads,
//! the progress bar, the printed table and the exit code.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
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
