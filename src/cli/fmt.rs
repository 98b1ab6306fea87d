//! `hotm fmt FILE...`: rewrite recipes in the canonical layout (atomically), or with `--check`
//! only name the files that are not formatted.

use super::report::{self, cannot_read, cannot_write, Failed, Outcome};
use clap::Args;
use hotm::output::atomic::write_atomic;
use hotm::Code;
use std::path::PathBuf;

/// Arguments of `hotm fmt`.
#[derive(Args)]
pub struct FmtArgs {
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Only report files that are not formatted (exit 1), do not write.
    #[arg(long)]
    pub check: bool,
}

/// Format every file; a file that does not parse is reported and left alone.
pub fn fmt(args: &FmtArgs, color: bool) -> Outcome {
    let mut outcome = Ok(());
    for file in &args.files {
        let text = std::fs::read_to_string(file).map_err(|e| cannot_read(file, e).report())?;
        match hotm::lang::format::format(&text) {
            Ok(formatted) => {
                if formatted != text {
                    if args.check {
                        eprintln!("{}: not formatted", file.display());
                        outcome = Err(Failed(Code::Unformatted));
                    } else {
                        write_atomic(file, formatted.as_bytes())
                            .map_err(|e| cannot_write(file, e).report())?;
                    }
                }
            }
            Err(d) => {
                let mut sources = hotm::Sources::default();
                sources.add(
                    file.display().to_string(),
                    hotm::diagnostic::Origin::Text,
                    text,
                );
                let found = [d];
                report::print_diagnostics(&found, &sources, color);
                outcome = Err(report::refused(&found));
            }
        }
    }
    outcome
}
