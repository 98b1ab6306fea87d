//! Calls of built-in functions: a call's arguments matched to the built-in's parameters
//! (unknown, surplus unnamed and duplicate arguments reported), then the built-in's lowering
//! function run on them; unknown functions and outputs used as values are reported here.
//! A name that is no built-in is tried as a named scan (`scan_definitions.rs`).

use super::builtins::{builtin, value_function_names, Builtin, Lowering};
use super::Lowerer;
use crate::diagnostic::span::{FileId, Span};
use crate::diagnostic::{did_you_mean_help, Code, Diagnostic};
use crate::lang::syntax::{Arg, Ident};
use crate::lang::value::SpannedValue;
use std::collections::HashMap;

/// One call of a built-in, its arguments evaluated and matched to parameters.
pub(super) struct Call {
    pub(super) builtin: &'static Builtin,
    /// The file the call is written in (names resolve there).
    pub(super) scope: FileId,
    /// The function's name as written ("missing argument" reports point here).
    pub(super) function: Ident,
    /// The whole call.
    pub(super) span: Span,
    /// By parameter name: where the argument was given, and its value unless it failed.
    values: HashMap<&'static str, (Span, Option<SpannedValue>)>,
    /// An argument was unknown or surplus: "missing argument" reports would repeat it.
    had_errors: bool,
}

impl Call {
    /// The argument was given (whether or not it evaluated).
    pub(super) fn has(&self, name: &str) -> bool {
        self.values.contains_key(name)
    }

    /// Take the argument: None when absent or when it failed to evaluate.
    pub(super) fn take(&mut self, name: &str) -> Option<SpannedValue> {
        self.values.remove(name).and_then(|(_, v)| v)
    }

    /// The parameter is required by the table (an unknown name counts as required, so a
    /// lowering function that reads a name the table lacks reports it missing).
    pub(super) fn is_required(&self, name: &str) -> bool {
        self.builtin.param(name).is_none_or(|p| p.required)
    }

    /// The argument as messages name it (`the box size`, or its name in backticks).
    pub(super) fn noun(&self, name: &str) -> String {
        match self.builtin.param(name) {
            Some(p) => p.noun(),
            None => format!("`{name}`"),
        }
    }
}

impl<'w> Lowerer<'w> {
    /// Lower a call in an expression: a built-in that makes a value.
    #[inline(never)]
    pub(super) fn call(
        &mut self,
        scope: FileId,
        name: &Ident,
        args: &[Arg],
        span: Span,
    ) -> Option<SpannedValue> {
        let builtin = builtin(&name.name).filter(|_| !name.name.contains('.'));
        if builtin.is_none() {
            if let Some(value) = self.user_call(name, args, span) {
                return value;
            }
        }
        let Some(builtin) = builtin else {
            let mut candidates: Vec<String> = self
                .scans
                .iter()
                .filter(|s| s.params.is_some())
                .map(|s| s.name.name.clone())
                .collect();
            candidates.extend(value_function_names().map(str::to_string));
            let help = did_you_mean_help(&name.name, candidates.iter().map(String::as_str))
                .unwrap_or_else(|| {
                    let names: Vec<&str> = value_function_names().collect();
                    format!("the functions are: {}", names.join(", "))
                });
            self.error(
                Diagnostic::error(
                    Code::UnknownFunction,
                    format!("unknown function `{}`", name.name),
                    name.span,
                    "not a function",
                )
                .with_help(help),
            );
            // Evaluate the arguments anyway so their own errors are reported.
            for arg in args {
                self.eval(scope, &arg.value);
            }
            return None;
        };
        let Lowering::Value(lower) = builtin.lowering else {
            self.error(
                Diagnostic::error(
                    Code::UnknownFunction,
                    format!("`{}` is an output", name.name),
                    name.span,
                    "not a value",
                )
                .with_help(format!(
                    "put it in the scene's `output {{ {}(...) }}` block",
                    name.name
                )),
            );
            return None;
        };
        let mut call = self.match_arguments(builtin, scope, name, args, span);
        let value = lower(self, &mut call)?;
        Some(SpannedValue::new(value, span))
    }

    /// Evaluate a call's arguments and match them to the built-in's parameters.
    pub(super) fn match_arguments(
        &mut self,
        builtin: &'static Builtin,
        scope: FileId,
        function: &Ident,
        args: &[Arg],
        span: Span,
    ) -> Call {
        let params = builtin.params;
        let positional = builtin.positional;
        let mut values: HashMap<&'static str, (Span, Option<SpannedValue>)> = HashMap::new();
        let mut next_positional = 0;
        let mut had_errors = false;
        let mut reported_surplus = false;
        for arg in args {
            let value = self.eval(scope, &arg.value);
            let (param, name_span) = match &arg.name {
                Some(name) => match params.iter().find(|p| p.name == name.name) {
                    Some(p) => (p.name, name.span),
                    None => {
                        let help = did_you_mean_help(&name.name, params.iter().map(|p| p.name))
                            .unwrap_or_else(|| {
                                if params.is_empty() {
                                    format!(
                                        "`{}` takes no arguments: `{}()`",
                                        function.name, function.name
                                    )
                                } else {
                                    format!(
                                        "`{}` takes: {}",
                                        function.name,
                                        builtin.param_names().join(", ")
                                    )
                                }
                            });
                        self.error(
                            Diagnostic::error(
                                Code::UnknownArgument,
                                format!("unknown argument `{}` of `{}`", name.name, function.name),
                                name.span,
                                "not an argument",
                            )
                            .with_help(help),
                        );
                        had_errors = true;
                        continue;
                    }
                },
                None => {
                    if next_positional >= positional {
                        had_errors = true;
                        if reported_surplus {
                            continue;
                        }
                        reported_surplus = true;
                        let help = if positional == 0 {
                            format!(
                                "name the argument: `{}(name = value)`; it takes: {}",
                                function.name,
                                builtin.param_names().join(", ")
                            )
                        } else {
                            format!(
                                "`{}` takes {} unnamed argument(s): {}",
                                function.name,
                                positional,
                                builtin.param_names()[..positional].join(", ")
                            )
                        };
                        self.error(
                            Diagnostic::error(
                                Code::UnknownArgument,
                                format!("too many unnamed arguments for `{}`", function.name),
                                arg.value.span,
                                "unexpected argument",
                            )
                            .with_help(help),
                        );
                        continue;
                    }
                    next_positional += 1;
                    (params[next_positional - 1].name, arg.value.span)
                }
            };
            if let Some((first, _)) = values.get(param) {
                let first = *first;
                self.error(
                    Diagnostic::error(
                        Code::DuplicateArgument,
                        format!("argument `{param}` given twice"),
                        name_span,
                        "given again here",
                    )
                    .with_label(first, "first given here"),
                );
                continue;
            }
            values.insert(param, (name_span, value));
        }
        Call {
            builtin,
            scope,
            function: function.clone(),
            span,
            values,
            had_errors,
        }
    }

    /// Report the argument `name` missing unless it was given (or another argument was wrong).
    pub(super) fn report_if_missing(&mut self, call: &Call, name: &str) {
        if call.has(name) || call.had_errors {
            return;
        }
        self.error(
            Diagnostic::error(
                Code::MissingArgument,
                format!("missing argument `{name}` of `{}`", call.function.name),
                call.function.span,
                format!("needs `{name}`"),
            )
            .with_help(format!("add `{name} = ...`")),
        );
    }
}
