//! Parameterised scans, `scan islands(region, power, hatch = 100 um) = island(...)`: a call's
//! arguments matched to the parameters (unknown ones with did-you-mean, missing ones, a value
//! of another dimension or kind than the default), the body evaluated with them, and
//! recursion refused.

use super::namespaces::Qualified;
use super::{Frame, Lowerer, SlotState};
use crate::diagnostic::span::Span;
use crate::diagnostic::{did_you_mean_help, Code, Diagnostic};
use crate::lang::syntax::{Arg, Ident};
use crate::lang::value::{SpannedValue, Value};
use std::collections::HashMap;
use std::mem::discriminant;

/// Most calls of parameterised scans in one load. Each call evaluates its body afresh, so a
/// scan calling another twice, nested 20 deep, would be a million evaluations; a recipe calls
/// a library's scans a handful of times.
pub(super) const MAX_SCAN_CALLS: usize = 10_000;

impl<'w> Lowerer<'w> {
    /// A named scan written without a call: a plain one, or a parameterised one with every
    /// argument left at its default.
    pub(super) fn scan_value(&mut self, index: usize, span: Span) -> Option<SpannedValue> {
        let origin = self.scans[index].name.span;
        let mut v = if self.scans[index].params.is_some() {
            let name = Ident {
                name: self.scans[index].name.name.clone(),
                span,
            };
            self.call_scan(index, &name, &[], span)?
        } else {
            self.eval_scan(index)?
        };
        v.span = span;
        v.origin = Some(origin);
        Some(v)
    }

    /// The value of `library.name`.
    pub(super) fn qualified_value(&mut self, q: Qualified, span: Span) -> Option<SpannedValue> {
        match q {
            Qualified::Let(index) => {
                let origin = self.lets[index].name.span;
                let mut v = self.eval_let(index)?;
                v.span = span;
                v.origin = Some(origin);
                Some(v)
            }
            Qualified::Material(index) => Some(SpannedValue::new(
                Value::Material(self.material_key(index)),
                span,
            )),
            Qualified::Scan(index) => self.scan_value(index, span),
        }
    }

    /// A call of a named scan, `islands(region = rect(5 mm, 5 mm), power = 195 W)`: the
    /// arguments are evaluated where the call is written, the body where it is defined.
    pub(super) fn call_scan(
        &mut self,
        index: usize,
        function: &Ident,
        args: &[Arg],
        span: Span,
    ) -> Option<SpannedValue> {
        let caller = function.span.file;
        let def_name = self.scans[index].name.clone();
        let Some(params) = self.scans[index].params.clone() else {
            if args.is_empty() {
                return self.scan_value(index, span);
            }
            self.error(
                Diagnostic::error(
                    Code::UnknownArgument,
                    format!("scan `{}` takes no arguments", def_name.name),
                    args[0].value.span,
                    "not an argument",
                )
                .with_label(def_name.span, "defined without parameters here")
                .with_help(format!(
                    "write it without arguments: `scan = {}`",
                    function.name
                )),
            );
            return None;
        };
        // A parameterised scan found recursive is marked `Done(None)` (its state is not
        // used otherwise), so the recursion is reported once however often it is called.
        if matches!(self.scans[index].state, SlotState::Done(None)) {
            return None;
        }
        if let Some(position) = self.calling.iter().position(|&i| i == index) {
            let mut chain: Vec<String> = self.calling[position..]
                .iter()
                .map(|&i| self.scans[i].name.name.clone())
                .collect();
            chain.push(def_name.name.clone());
            for &i in &self.calling[position..] {
                self.scans[i].state = SlotState::Done(None);
            }
            self.error(
                Diagnostic::error(
                    Code::Cycle,
                    format!(
                        "scan `{}` calls itself: {}",
                        def_name.name,
                        chain.join(" -> ")
                    ),
                    function.span,
                    "called again here",
                )
                .with_label(def_name.span, "defined here")
                .with_help("a scan cannot use itself, directly or through other scans"),
            );
            return None;
        }
        self.scan_calls += 1;
        if self.scan_calls > MAX_SCAN_CALLS {
            if self.scan_calls == MAX_SCAN_CALLS + 1 {
                self.error(
                    Diagnostic::error(
                        Code::ScanExpansion,
                        format!(
                            "more than {MAX_SCAN_CALLS} calls of parameterised scans in one recipe"
                        ),
                        function.span,
                        "this call is over the limit",
                    )
                    .with_help(
                        "scans calling other scans several times multiply: define the repeated part once with `scan NAME = ...` and name it",
                    ),
                );
            }
            return None;
        }
        let names: Vec<&str> = params.iter().map(|p| p.name.name.as_str()).collect();
        let mut given: HashMap<String, (Span, Option<SpannedValue>)> = HashMap::new();
        let mut failed = false;
        for arg in args {
            let value = self.eval(caller, &arg.value);
            let Some(name) = &arg.name else {
                failed = true;
                self.error(
                    Diagnostic::error(
                        Code::UnknownArgument,
                        format!("unnamed argument for `{}`", function.name),
                        arg.value.span,
                        "unnamed",
                    )
                    .with_help(format!(
                        "name the argument: `{}(name = value)`; it takes: {}",
                        function.name,
                        names.join(", ")
                    )),
                );
                continue;
            };
            if !names.contains(&name.name.as_str()) {
                failed = true;
                let help = did_you_mean_help(&name.name, names.iter().copied())
                    .unwrap_or_else(|| format!("`{}` takes: {}", function.name, names.join(", ")));
                self.error(
                    Diagnostic::error(
                        Code::UnknownArgument,
                        format!("unknown argument `{}` of `{}`", name.name, function.name),
                        name.span,
                        "not a parameter",
                    )
                    .with_label(def_name.span, "parameters defined here")
                    .with_help(help),
                );
                continue;
            }
            if let Some((first, _)) = given.get(&name.name) {
                let first = *first;
                failed = true;
                self.error(
                    Diagnostic::error(
                        Code::DuplicateArgument,
                        format!("argument `{}` given twice", name.name),
                        name.span,
                        "given again here",
                    )
                    .with_label(first, "first given here"),
                );
                continue;
            }
            given.insert(name.name.clone(), (name.span, value));
        }
        let def_scope = self.scans[index].scope;
        let mut values = HashMap::new();
        for param in params.iter() {
            let default = match &param.default {
                Some(expr) => {
                    let frames = std::mem::take(&mut self.frames);
                    let v = self.eval(def_scope, expr);
                    self.frames = frames;
                    if v.is_none() {
                        failed = true;
                    }
                    v
                }
                None => None,
            };
            match given.remove(&param.name.name) {
                Some((_, Some(value))) => {
                    if let Some(default) = &default {
                        if !self.same_kind(function, &param.name, &value, default) {
                            failed = true;
                            continue;
                        }
                    }
                    values.insert(param.name.name.clone(), value);
                }
                Some((_, None)) => failed = true,
                None => match default {
                    Some(v) => {
                        values.insert(param.name.name.clone(), v);
                    }
                    None => {
                        if param.default.is_none() && !failed {
                            self.missing_parameter(function, &def_name, &param.name.name, &names);
                        }
                        failed = true;
                    }
                },
            }
        }
        if failed {
            return None;
        }
        self.frames.push(Frame {
            scope: def_scope,
            values,
        });
        self.calling.push(index);
        let expr = self.scans[index].expr.clone();
        let value = self.eval(def_scope, &expr);
        self.calling.pop();
        self.frames.pop();
        let mut v = self.expect_scan(value)?;
        v.span = span;
        v.origin = Some(def_name.span);
        Some(v)
    }

    fn missing_parameter(&mut self, function: &Ident, def_name: &Ident, name: &str, all: &[&str]) {
        self.error(
            Diagnostic::error(
                Code::MissingArgument,
                format!("missing argument `{name}` of `{}`", function.name),
                function.span,
                format!("needs `{name}`"),
            )
            .with_label(def_name.span, "parameters defined here")
            .with_help(format!(
                "add `{name} = ...`; `{}` takes: {}",
                function.name,
                all.join(", ")
            )),
        );
    }

    /// An argument of a parameter with a default must be of the default's kind (and, for a
    /// number, its dimension); false: reported.
    fn same_kind(
        &mut self,
        function: &Ident,
        param: &Ident,
        value: &SpannedValue,
        default: &SpannedValue,
    ) -> bool {
        match (&value.value, &default.value) {
            (Value::Quantity(v), Value::Quantity(d)) if v.dim != d.dim => {
                self.error(
                    Diagnostic::error(
                        Code::UnitMismatch,
                        format!(
                            "argument `{}` of `{}`: expected {} (as its default), found {}",
                            param.name,
                            function.name,
                            d.dim.describe(),
                            v.dim.describe()
                        ),
                        value.span,
                        format!("this is {}", v.dim.describe()),
                    )
                    .with_label(default.span, "the default")
                    .with_help(format!(
                        "give `{}` in units of {}",
                        param.name,
                        d.dim.describe()
                    )),
                );
                false
            }
            (v, d) if discriminant(v) != discriminant(d) => {
                self.error(
                    Diagnostic::error(
                        Code::TypeMismatch,
                        format!(
                            "argument `{}` of `{}`: expected {} (as its default), found {}",
                            param.name,
                            function.name,
                            d.kind(),
                            v.kind()
                        ),
                        value.span,
                        "of another kind",
                    )
                    .with_label(default.span, "the default"),
                );
                false
            }
            _ => true,
        }
    }

    /// A call of a user-defined scan by name, bare (`islands(...)`) or with its library
    /// (`lab.islands(...)`); None when `name` is neither.
    pub(super) fn user_call(
        &mut self,
        name: &Ident,
        args: &[Arg],
        span: Span,
    ) -> Option<Option<SpannedValue>> {
        if let Some((library, bare)) = name.name.split_once('.') {
            let q = match self.qualified(library, bare, name.span) {
                Some(q) => q,
                None => return Some(None),
            };
            let Qualified::Scan(index) = q else {
                self.error(Diagnostic::error(
                    Code::UnknownFunction,
                    format!("`{}` is not a scan", name.name),
                    name.span,
                    "cannot be called",
                ));
                return Some(None);
            };
            return Some(self.call_scan(index, name, args, span));
        }
        let &index = self.scan_index.get(&name.name)?;
        if self.refuse_ambiguous(&name.name, name.span) {
            return Some(None);
        }
        Some(self.call_scan(index, name, args, span))
    }
}
