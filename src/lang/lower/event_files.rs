//! `ornl("FILE", unit = m | mm)`: a scan path read from an ORNL event file (the AdditiveFOAM
//! format), the file found next to the recipe (or in the stdlib folder of a stdlib file).

use super::calls::Call;
use super::{FileDir, Lowerer};
use crate::diagnostic::span::{FileId, Span};
use crate::diagnostic::{Code, Diagnostic};
use crate::lang::recipe::ScanValue;
use crate::lang::value::Value;
use crate::lang::world::join_stdlib;
use crate::scan::LengthUnit;

/// The length units an event file may be written in.
pub(super) const UNITS: &[&str] = &["m", "mm"];

/// `ornl(file, unit)`.
pub(super) fn ornl(l: &mut Lowerer, call: &mut Call) -> Option<Value> {
    let file = l.text_argument(call, "file").value()?;
    let unit = l.word_argument(call, "unit").value()?;
    let unit = if unit.value == "mm" {
        LengthUnit::Millimetre
    } else {
        LengthUnit::Metre
    };
    l.read_event_file(call.scope, &file.value, file.span, unit, call.span)
}

impl<'w> Lowerer<'w> {
    /// Read an ORNL event file (`mode x y z power parameter` per line, after a header) into a
    /// path. Mode 0 moves the beam in a straight line to (x, y, z) at speed `parameter` (in
    /// the file's length unit per second) with `power`; mode 1 places the beam at (x, y, z) at
    /// once and holds it there for `parameter` seconds with `power` (0 W: a pause).
    #[inline(never)]
    fn read_event_file(
        &mut self,
        scope: FileId,
        file: &str,
        file_span: Span,
        unit: LengthUnit,
        span: Span,
    ) -> Option<Value> {
        let dir = self
            .files
            .get(scope.0 as usize)
            .map(|f| f.dir.clone())
            .unwrap_or(FileDir::None);
        let text = match &dir {
            FileDir::Disk(d) => self.world.read(&d.join(file)).ok(),
            FileDir::Stdlib(d) => self.world.stdlib(&join_stdlib(d, file)),
            FileDir::None => None,
        };
        let Some(text) = text else {
            self.error(
                Diagnostic::error(
                    Code::ScanFile,
                    format!("cannot read event file `{file}`"),
                    file_span,
                    "not found",
                )
                .with_help("the path is relative to the recipe's folder"),
            );
            return None;
        };
        match crate::scan::read_ornl(&text, unit) {
            Ok(segments) if !segments.is_empty() => {
                Some(Value::Scan(ScanValue::Segments(segments, span)))
            }
            Ok(_) => {
                self.error(Diagnostic::error(
                    Code::ScanFile,
                    format!("event file `{file}` has no events"),
                    file_span,
                    "empty",
                ));
                None
            }
            Err(e) => {
                self.error(
                    Diagnostic::error(
                        Code::ScanFile,
                        format!("event file `{file}`, line {}: {}", e.line, e.message),
                        file_span,
                        "in this file",
                    )
                    .with_help(
                        "each event is `mode x y z power parameter` (mode 0: a line at a speed in the file's length unit per second, mode 1: a spot for a time in s)",
                    ),
                );
                None
            }
        }
    }
}
