//! The `hotm` program: parses the command line and hands it to its command in `cli`; the exit
//! code comes from the outcome (`cli::report`). Exit codes: the table in README.md.

mod cli;

use clap::Parser;
use cli::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let outcome = cli::report::command_line_error(&e);
            return ExitCode::from(cli::report::outcome_exit_code(&outcome));
        }
    };
    let color = cli::color();
    if let Err(problem) = cli::set_lib_path(&cli.lib) {
        let outcome: cli::report::Outcome = Err(problem.report());
        return ExitCode::from(cli::report::outcome_exit_code(&outcome));
    }
    let outcome = match &cli.command {
        Command::Check(args) => cli::check::check(args, color),
        Command::Plan(args) => cli::plan::plan(args, color),
        Command::Scan(args) => cli::scan::scan(args, color),
        Command::Run(args) => cli::run::run(args, color),
        Command::Sweep(args) => cli::sweep::sweep(args, color),
        Command::Study(args) => cli::study::study(args, color),
        Command::Lib(args) => cli::library::lib(args),
        Command::Fmt(args) => cli::fmt::fmt(args, color),
    };
    ExitCode::from(cli::report::outcome_exit_code(&outcome))
}
