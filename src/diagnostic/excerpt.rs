//! Source excerpts with long lines shortened, for rendering: a recipe line of a megabyte was
//! echoed whole (five megabytes of stderr, with its underline). A line longer than
//! [`MAX_LINE_BYTES`] keeps [`WINDOW_BYTES`] either side of every label end on it, and its
//! start, with `...` for what is left out; every other byte of the file, newlines included,
//! stays, so line numbers are the file's. The excerpt maps offsets both ways, and as a miette
//! `SourceCode` reports lines and columns of the original file.

use miette::{MietteError, MietteSpanContents, SourceCode, SourceSpan, SpanContents};

/// Lines longer than this (bytes) are shortened.
pub const MAX_LINE_BYTES: usize = 240;
/// Bytes kept either side of a label's start and end on a shortened line.
pub const WINDOW_BYTES: usize = 60;

const ELLIPSIS: &str = "...";

/// A copy of a source text with its long lines shortened around the given offsets.
pub struct Excerpt {
    name: String,
    text: String,
    /// Kept pieces in order: (offset in the excerpt, offset in the original, length).
    pieces: Vec<(usize, usize, usize)>,
}

impl Excerpt {
    /// None when no line is longer than [`MAX_LINE_BYTES`] (render the text as it is).
    pub fn new(name: &str, original: &str, offsets: &[usize]) -> Option<Excerpt> {
        let long = original.split('\n').any(|line| line.len() > MAX_LINE_BYTES);
        if !long {
            return None;
        }
        let mut text = String::with_capacity(original.len().min(1 << 20));
        let mut pieces = Vec::new();
        let mut keep = |text: &mut String, from: usize, to: usize| {
            if to > from {
                pieces.push((text.len(), from, to - from));
                text.push_str(&original[from..to]);
            }
        };
        let mut line_start = 0;
        for line in original.split_inclusive('\n') {
            let line_end = line_start + line.len();
            let content_end = line_end - usize::from(line.ends_with('\n'));
            if line.len() <= MAX_LINE_BYTES {
                keep(&mut text, line_start, line_end);
            } else {
                // Windows around the label ends on this line, and the line's start.
                let mut windows = vec![(line_start, line_start + WINDOW_BYTES)];
                for &o in offsets
                    .iter()
                    .filter(|&&o| o >= line_start && o <= line_end)
                {
                    windows.push((o.saturating_sub(WINDOW_BYTES), o + WINDOW_BYTES));
                }
                windows.sort();
                let mut merged: Vec<(usize, usize)> = Vec::new();
                for (a, b) in windows {
                    let a = floor_boundary(original, a.max(line_start).min(content_end));
                    let b = ceil_boundary(original, b.min(content_end));
                    match merged.last_mut() {
                        Some(last) if a <= last.1 => last.1 = last.1.max(b),
                        _ => merged.push((a, b)),
                    }
                }
                let mut at = line_start;
                for (a, b) in merged {
                    if a > at {
                        text.push_str(ELLIPSIS);
                    }
                    keep(&mut text, a, b);
                    at = b;
                }
                if at < content_end {
                    text.push_str(ELLIPSIS);
                }
                keep(&mut text, content_end, line_end);
            }
            line_start = line_end;
        }
        Some(Excerpt {
            name: name.to_string(),
            text,
            pieces,
        })
    }

    /// The excerpt's text.
    #[cfg(test)]
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Where an original offset lies in the excerpt (a left-out byte: at the `...` for it).
    pub fn to_excerpt(&self, original: usize) -> usize {
        let i = self.pieces.partition_point(|&(_, o, _)| o <= original);
        match i.checked_sub(1).map(|k| self.pieces[k]) {
            Some((e, o, len)) if original <= o + len => e + (original - o),
            Some((e, _, len)) => e + len,
            None => 0,
        }
    }

    /// Where an excerpt offset came from in the original (inside a `...`: the first byte it
    /// stands for).
    fn to_original(&self, excerpt: usize) -> usize {
        let i = self.pieces.partition_point(|&(e, _, _)| e <= excerpt);
        match i.checked_sub(1).map(|k| self.pieces[k]) {
            Some((e, o, len)) => o + (excerpt - e).min(len),
            None => 0,
        }
    }
}

/// The largest char boundary at or below `i`.
fn floor_boundary(text: &str, mut i: usize) -> usize {
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The smallest char boundary at or above `i`.
fn ceil_boundary(text: &str, mut i: usize) -> usize {
    while !text.is_char_boundary(i) {
        i += 1;
    }
    i
}

impl SourceCode for Excerpt {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let inner = self
            .text
            .read_span(span, context_lines_before, context_lines_after)?;
        // Lines are the original's (every newline is kept); the column is the original's
        // byte column of the same place.
        let start = inner.span().offset();
        let line_start = self.text[..start].rfind('\n').map_or(0, |i| i + 1);
        let column = self.to_original(start) - self.to_original(line_start);
        Ok(Box::new(MietteSpanContents::new_named(
            self.name.clone(),
            inner.data(),
            *inner.span(),
            inner.line(),
            column,
            inner.line_count(),
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_texts_are_left_alone() {
        assert!(Excerpt::new("f", "let a = 1 mm\nlet b = 2 mm\n", &[4]).is_none());
    }

    #[test]
    fn a_long_line_keeps_its_start_and_the_labels() {
        let long = format!(
            "let a = {}1 mm + x\nlet b = 2 mm\n",
            "1 mm + ".repeat(100_000)
        );
        let label = long.find("+ x").unwrap() + 2;
        let e = Excerpt::new("f", &long, &[label, label + 1]).unwrap();
        assert!(e.text().len() < 1000, "{} bytes", e.text().len());
        assert!(e.text().starts_with("let a = 1 mm"));
        assert!(e.text().contains("+ x\nlet b = 2 mm\n"));
        let at = e.to_excerpt(label);
        assert_eq!(&e.text()[at..at + 1], "x");
        assert_eq!(e.to_original(at), label);
        // The second line keeps its place.
        let b = long.find("let b").unwrap();
        assert_eq!(&e.text()[e.to_excerpt(b)..e.to_excerpt(b) + 5], "let b");
    }
}
