//! Progress on stderr: a bar when stderr is a terminal, else a plain line every few seconds
//! (`--progress-every`), so a long run piped to a file says how far it is while it runs.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// A progress bar, or plain lines off a terminal.
pub struct Progress {
    bar: ProgressBar,
    length: u64,
    plain: Option<PlainLines>,
}

/// The plain lines: `LABEL: P % MESSAGE, T s elapsed`, at most one per interval.
struct PlainLines {
    label: String,
    every: Duration,
    start: Instant,
    last: Instant,
}

impl Progress {
    /// A bar of `length` steps drawn with the indicatif `template`; off a terminal, plain lines
    /// named `label` every `every`.
    pub fn new(length: u64, template: &str, label: &str, every: Duration) -> Progress {
        let bar = ProgressBar::new(length);
        if let Ok(style) = ProgressStyle::with_template(template) {
            bar.set_style(style);
        }
        let now = Instant::now();
        let plain = (!std::io::stderr().is_terminal()).then(|| PlainLines {
            label: label.to_string(),
            every,
            start: now,
            last: now,
        });
        Progress { bar, length, plain }
    }

    /// Move to `position` of the length with `message` (made only when it is shown).
    pub fn update(&mut self, position: u64, message: impl FnOnce() -> String) {
        match &mut self.plain {
            None => {
                self.bar.set_position(position);
                self.bar.set_message(message());
            }
            Some(plain) => {
                let now = Instant::now();
                if now.duration_since(plain.last) >= plain.every {
                    plain.last = now;
                    let percent = 100.0 * position as f64 / self.length.max(1) as f64;
                    eprintln!(
                        "{}: {percent:.0} % {}, {:.1} s elapsed",
                        plain.label,
                        message(),
                        now.duration_since(plain.start).as_secs_f64()
                    );
                }
            }
        }
    }

    /// Clear the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
