//! Expressions to values: `let`s and named scans evaluated once each (with cycle reports),
//! names resolved with did-you-mean, unit-checked arithmetic, material members.

use super::builtins::{names_making, Makes};
use super::{FileDir, Lowerer, SlotState, MAX_DEPTH};
use crate::diagnostic::span::{FileId, Span};
use crate::diagnostic::{did_you_mean_help, Code, Diagnostic};
use crate::lang::syntax::{Entry, Expr, ExprKind, Ident};
use crate::lang::units::{Dim, Quantity};
use crate::lang::value::{binary, quantity_of, SpannedValue, Value};

impl<'w> Lowerer<'w> {
    pub(super) fn eval_let(&mut self, index: usize) -> Option<SpannedValue> {
        match &self.lets[index].state {
            SlotState::Done(v) => return v.clone(),
            SlotState::Busy => {
                let name = self.lets[index].name.clone();
                self.error(
                    Diagnostic::error(
                        Code::Cycle,
                        format!("`{}` is defined in terms of itself", name.name),
                        name.span,
                        "defined here",
                    )
                    .with_help("a `let` cannot refer to itself, directly or through other lets"),
                );
                self.lets[index].state = SlotState::Done(None);
                return None;
            }
            SlotState::Pending => {}
        }
        self.lets[index].state = SlotState::Busy;
        let (scope, expr) = (self.lets[index].scope, self.lets[index].expr.clone());
        // `--set` values live in their own source but are evaluated in the main file's scope.
        // A let never sees the parameters of a scan that uses it.
        let frames = std::mem::take(&mut self.frames);
        let value = self.eval(scope, &expr);
        self.frames = frames;
        if let SlotState::Done(_) = self.lets[index].state {
            return None;
        }
        self.lets[index].state = SlotState::Done(value.clone());
        value
    }

    pub(super) fn eval_scan(&mut self, index: usize) -> Option<SpannedValue> {
        match &self.scans[index].state {
            SlotState::Done(v) => return v.clone(),
            SlotState::Busy => {
                let name = self.scans[index].name.clone();
                self.error(Diagnostic::error(
                    Code::Cycle,
                    format!("scan `{}` is defined in terms of itself", name.name),
                    name.span,
                    "defined here",
                ));
                self.scans[index].state = SlotState::Done(None);
                return None;
            }
            SlotState::Pending => {}
        }
        self.scans[index].state = SlotState::Busy;
        let (scope, expr) = (self.scans[index].scope, self.scans[index].expr.clone());
        let frames = std::mem::take(&mut self.frames);
        let value = self.eval(scope, &expr);
        self.frames = frames;
        let value = self.expect_scan(value);
        if let SlotState::Done(_) = self.scans[index].state {
            return None;
        }
        self.scans[index].state = SlotState::Done(value.clone());
        value
    }

    /// The value if it is a scan; otherwise reported.
    pub(super) fn expect_scan(&mut self, value: Option<SpannedValue>) -> Option<SpannedValue> {
        let sv = value?;
        if let Value::Scan(_) = sv.value {
            return Some(sv);
        }
        let kind = sv.value.kind();
        self.error(
            Diagnostic::error(
                Code::TypeMismatch,
                format!("expected a scan, found {kind}"),
                sv.span,
                "not a scan",
            )
            .with_help(format!("a scan is made by {}", scan_function_list())),
        );
        None
    }

    pub(super) fn eval(&mut self, scope: FileId, expr: &Expr) -> Option<SpannedValue> {
        // An expression is evaluated in the file it is written in: a derived material's body
        // holds entries of its base's file beside its own. (`--set` sources, which have no
        // folder, are evaluated in the scope they are given.)
        let scope = if expr.span.file != scope
            && self
                .files
                .get(expr.span.file.0 as usize)
                .is_some_and(|f| !matches!(f.dir, FileDir::None))
        {
            expr.span.file
        } else {
            scope
        };
        if self.depth > MAX_DEPTH {
            self.error(Diagnostic::error(
                Code::Cycle,
                "expression or chain of names nests too deeply",
                expr.span,
                "here",
            ));
            return None;
        }
        self.depth += 1;
        let out = self.eval_inner(scope, expr);
        self.depth -= 1;
        out
    }

    // Kept out of line (with `call` and friends) so each level of a nested expression costs
    // a small stack frame.
    #[inline(never)]
    pub(super) fn eval_inner(&mut self, scope: FileId, expr: &Expr) -> Option<SpannedValue> {
        let span = expr.span;
        let value = match &expr.kind {
            ExprKind::Number { value, unit, .. } => {
                match quantity_of(*value, unit.as_ref(), span) {
                    Ok(q) => Value::Quantity(q),
                    Err(d) => {
                        self.error(d);
                        return None;
                    }
                }
            }
            ExprKind::Str(s) => Value::Str(s.clone()),
            ExprKind::Name(name) => return self.resolve_name(scope, name, span),
            ExprKind::Member { base, member } => return self.member(scope, base, member, span),
            ExprKind::Neg(inner) => {
                let v = self.eval(scope, inner)?;
                match v.value {
                    Value::Quantity(q) => Value::Quantity(Quantity::new(-q.value, q.dim)),
                    Value::Word(w) => {
                        self.unknown_word(scope, &w, v.span, v.origin);
                        return None;
                    }
                    other => {
                        self.error(Diagnostic::error(
                            Code::TypeMismatch,
                            format!("cannot negate {}", other.kind()),
                            v.span,
                            "not a number",
                        ));
                        return None;
                    }
                }
            }
            ExprKind::Binary { .. } => return self.eval_chain(scope, expr),
            ExprKind::Tuple(items) => Value::Tuple(self.eval_all(scope, items)?),
            ExprKind::List(items) => Value::List(self.eval_all(scope, items)?),
            ExprKind::Table(rows) => {
                let mut out = Vec::new();
                let mut ok = true;
                for (k, v) in rows {
                    let k = self.eval(scope, k);
                    let v = self.eval(scope, v);
                    match (k, v) {
                        (Some(k), Some(v)) => out.push((k, v)),
                        _ => ok = false,
                    }
                }
                if !ok {
                    return None;
                }
                Value::Table(out)
            }
            ExprKind::Call { name, args } => return self.call(scope, name, args, span),
        };
        Some(SpannedValue::new(value, span))
    }

    /// A chain of binary operators, evaluated along its left spine in a loop: `a + b + c ...`
    /// parses left-deep, and a loop keeps long chains from costing one stack frame per term.
    #[inline(never)]
    pub(super) fn eval_chain(&mut self, scope: FileId, expr: &Expr) -> Option<SpannedValue> {
        let mut spine = Vec::new();
        let mut node = expr;
        while let ExprKind::Binary { op, left, right } = &node.kind {
            spine.push((*op, right.as_ref(), node.span));
            node = left;
        }
        let mut acc = self.eval(scope, node);
        for (op, right, span) in spine.into_iter().rev() {
            // The right side is evaluated even after an error, so its own errors are reported.
            let r = self.eval(scope, right);
            let (l, r) = match (acc.take(), r) {
                (Some(l), Some(r)) => (l, r),
                _ => continue,
            };
            // Unknown words get the did-you-mean treatment of names.
            if let Some(side) = [&l, &r]
                .into_iter()
                .find(|s| matches!(s.value, Value::Word(_)))
            {
                if let Value::Word(w) = &side.value {
                    let (w, at, origin) = (w.clone(), side.span, side.origin);
                    self.unknown_word(scope, &w, at, origin);
                }
                continue;
            }
            match binary(op, &l, &r, span) {
                Ok(v) => acc = Some(SpannedValue::new(v, span)),
                Err(d) => self.error(d),
            }
        }
        acc
    }

    pub(super) fn eval_all(&mut self, scope: FileId, items: &[Expr]) -> Option<Vec<SpannedValue>> {
        let mut out = Vec::new();
        let mut ok = true;
        for item in items {
            match self.eval(scope, item) {
                Some(v) => out.push(v),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    #[inline(never)]
    pub(super) fn resolve_name(
        &mut self,
        scope: FileId,
        name: &str,
        span: Span,
    ) -> Option<SpannedValue> {
        if name == "scan_end" {
            if let Some(t) = self.scan_end {
                return Some(SpannedValue::new(
                    Value::Quantity(Quantity::new(t, Dim::TIME)),
                    span,
                ));
            }
        }
        // `--set` sources are evaluated in the main file's scope.
        let scope = if self
            .files
            .get(scope.0 as usize)
            .is_some_and(|f| matches!(f.dir, FileDir::None))
        {
            self.main
        } else {
            scope
        };
        if let Some(frame) = self.frames.last() {
            if frame.scope == scope {
                if let Some(v) = frame.values.get(name) {
                    return Some(v.clone());
                }
            }
        }
        if let Some(&index) = self.let_index.get(&(scope, name.to_string())) {
            let origin = self.lets[index]
                .overridden
                .unwrap_or(self.lets[index].name.span);
            let mut v = self.eval_let(index)?;
            v.span = span;
            v.origin = Some(origin);
            return Some(v);
        }
        if let Some(&index) = self.material_index.get(name) {
            if self.refuse_ambiguous(name, span) {
                return None;
            }
            return Some(SpannedValue::new(
                Value::Material(self.material_key(index)),
                span,
            ));
        }
        if let Some(&index) = self.scan_index.get(name) {
            if self.refuse_ambiguous(name, span) {
                return None;
            }
            return self.scan_value(index, span);
        }
        Some(SpannedValue::new(Value::Word(name.to_string()), span))
    }

    /// Add a note to a help text when some `use` failed (the name may live in that file).
    pub(super) fn note_failed_import(&self, help: String) -> String {
        if self.import_failed {
            format!("{help}\n(a `use` above could not be resolved; it may define this)")
        } else {
            help
        }
    }

    /// Report a bare word used as a value: an unknown name, or, when it came from a `--set`
    /// value (`origin` in an override's text), a `--set` that is not a value.
    pub(super) fn unknown_word(
        &mut self,
        scope: FileId,
        name: &str,
        span: Span,
        origin: Option<Span>,
    ) {
        let from_set = origin.and_then(|o| {
            self.lets
                .iter()
                .find(|l| l.overridden.is_some_and(|s| s.file == o.file))
                .map(|l| (o, l.name.name.clone()))
        });
        let Some((at, let_name)) = from_set else {
            return self.unknown_name(scope, name, span);
        };
        self.error(
            Diagnostic::error(
                Code::UnknownName,
                format!("`--set {let_name}={name}`: `{name}` is not a value"),
                at,
                "the --set value",
            )
            .with_label(span, format!("`{let_name}` is used here"))
            .with_help(format!(
                "a `--set` value is written as in the recipe, a number with its unit (`--set {let_name}=200W`) or a name the recipe defines"
            )),
        );
    }

    /// Report an unknown name with the closest defined one.
    #[inline(never)]
    pub(super) fn unknown_name(&mut self, scope: FileId, name: &str, span: Span) {
        if crate::lang::syntax::is_not_finite_word(name) {
            self.error(
                Diagnostic::error(
                    Code::InvalidNumber,
                    "a number must be finite",
                    span,
                    format!("`{name}` is not a finite number"),
                )
                .with_help("write a finite number, e.g. `150 W`: hotm reads no NaN or infinity"),
            );
            return;
        }
        let mut candidates: Vec<String> = self
            .lets
            .iter()
            .filter(|l| l.scope == scope || l.scope == self.main)
            .map(|l| l.name.name.clone())
            .collect();
        candidates.extend(self.material_index.keys().cloned());
        candidates.extend(self.scan_index.keys().cloned());
        let help = if crate::lang::units::lookup(name).is_some() {
            Some(format!(
                "`{name}` is a unit: a unit follows its number on the same line (e.g. `9.81 m/s^2`)"
            ))
        } else if name == "scan_end" {
            Some("`scan_end` (the end time of the scan) is known only in `until`".to_string())
        } else if let Some(elsewhere) = self
            .lets
            .iter()
            .find(|l| l.name.name == name && l.scope != scope && l.scope != self.main)
        {
            // A let of a used file: reached under the library's name.
            let file = self.sources.get(elsewhere.scope).name.clone();
            let library = self
                .namespaces
                .iter()
                .find(|(_, f)| **f == elsewhere.scope)
                .map(|(n, _)| n.clone())
                .unwrap_or_default();
            Some(format!(
                "`{name}` is a `let` of {file}: a library's lets are reached under its name, `{library}.{name}`"
            ))
        } else {
            did_you_mean_help(name, candidates.iter().map(String::as_str))
                .or_else(|| Some(format!("define it first: `let {name} = ...`")))
        };
        self.error(
            Diagnostic::error(
                Code::UnknownName,
                format!("unknown name `{name}`"),
                span,
                "not defined",
            )
            .with_maybe_help(help),
        );
    }

    /// `W/m.K`: a dot between unit names, which no unit spelling has.
    fn unit_with_a_dot(&mut self, member: &Ident, span: Span) {
        self.error(
            Diagnostic::error(
                Code::UnknownUnit,
                format!("`.{}` cannot join units", member.name),
                span,
                "a dot in a unit",
            )
            .with_help(
                "write a compound unit with spaces, `/` or `*` in parentheses: `W/(m K)`, `W/m/K`, `W/(m*K)` or `W m^-1 K^-1`",
            ),
        );
    }

    #[inline(never)]
    pub(super) fn member(
        &mut self,
        scope: FileId,
        base: &Expr,
        member: &Ident,
        span: Span,
    ) -> Option<SpannedValue> {
        // `library.name` (a library's let, material or scan), and `library.material.value`.
        let mut library_material = None;
        match &base.kind {
            ExprKind::Name(library)
                if self.is_library(library)
                    && !self.let_index.contains_key(&(scope, library.clone())) =>
            {
                let defined = self.namespaces.get(library).is_some_and(|&f| {
                    let key = (f, member.name.clone());
                    self.let_index.contains_key(&key)
                        || self.material_by_file.contains_key(&key)
                        || self.scan_by_file.contains_key(&key)
                });
                if defined || !self.material_index.contains_key(library) {
                    let q = self.qualified(library, &member.name, span)?;
                    return self.qualified_value(q, span);
                }
            }
            ExprKind::Member {
                base: inner,
                member: name,
            } => {
                if let ExprKind::Name(library) = &inner.kind {
                    if self.is_library(library) {
                        match self.qualified(library, &name.name, base.span)? {
                            super::namespaces::Qualified::Material(i) => library_material = Some(i),
                            _ => {
                                self.error(Diagnostic::error(
                                    Code::TypeMismatch,
                                    "only a material's properties can be read with `.`",
                                    base.span,
                                    "not a material",
                                ));
                                return None;
                            }
                        }
                    }
                }
            }
            _ => {}
        }
        let bare_name;
        let base_name = match (&base.kind, library_material) {
            (_, Some(i)) => {
                bare_name = self.materials[i].name.name.clone();
                &bare_name
            }
            (ExprKind::Name(n), None) => n,
            _ => {
                if let ExprKind::Number { unit: Some(_), .. } = &base.kind {
                    self.unit_with_a_dot(member, span);
                    return None;
                }
                self.error(Diagnostic::error(
                    Code::TypeMismatch,
                    "only a material's properties can be read with `.`",
                    base.span,
                    "not a material",
                ));
                return None;
            }
        };
        if library_material.is_none()
            && self.material_index.contains_key(base_name)
            && self.refuse_ambiguous(base_name, base.span)
        {
            return None;
        }
        let Some(index) = library_material.or_else(|| self.material_index.get(base_name).copied())
        else {
            let is_let = self.let_index.contains_key(&(scope, base_name.clone()));
            let is_unit = crate::lang::units::lookup(base_name).is_some()
                && crate::lang::units::lookup(&member.name).is_some();
            if is_unit && !is_let {
                // `20 W/m.K`: the grammar ends the unit before the dot.
                self.unit_with_a_dot(member, span);
            } else if is_let {
                self.error(Diagnostic::error(
                    Code::TypeMismatch,
                    format!("`{base_name}` is a `let`, not a material"),
                    base.span,
                    "has no members",
                ));
            } else {
                let names: Vec<String> = self.material_index.keys().cloned().collect();
                let help = did_you_mean_help(base_name, names.iter().map(String::as_str));
                self.error(
                    Diagnostic::error(
                        Code::UnknownName,
                        format!("unknown material `{base_name}`"),
                        base.span,
                        "not defined",
                    )
                    .with_help(self.note_failed_import(help.unwrap_or_else(
                        || "define it with `material NAME { ... }` or `use` a library file".into(),
                    ))),
                );
            }
            return None;
        };
        const MEMBERS: &[&str] = &[
            "solidus",
            "liquidus",
            "boiling",
            "latent_heat",
            "latent_heat_vaporization",
            "molar_mass",
            "recondensation",
        ];
        if !MEMBERS.contains(&member.name.as_str()) {
            let help =
                did_you_mean_help(&member.name, MEMBERS.iter().copied()).unwrap_or_else(|| {
                    format!("a material's readable values are: {}", MEMBERS.join(", "))
                });
            self.error(
                Diagnostic::error(
                    Code::UnknownKey,
                    format!("unknown material value `{}`", member.name),
                    member.span,
                    "not readable",
                )
                .with_help(help),
            );
            return None;
        }
        let (mscope, body, mname) = {
            let m = &self.materials[index];
            let body = m.merged.clone().unwrap_or_else(|| m.body.clone());
            (m.scope, body, m.name.clone())
        };
        let entry = body.entries.iter().find_map(|e| match e {
            Entry::Assign { key, value, .. } if key.name == member.name => Some(value.clone()),
            _ => None,
        });
        let Some(expr) = entry else {
            self.error(
                Diagnostic::error(
                    Code::MissingKey,
                    format!("material `{}` has no `{}`", mname.name, member.name),
                    member.span,
                    "not set in the material",
                )
                .with_label(mname.span, "material defined here"),
            );
            return None;
        };
        let frames = std::mem::take(&mut self.frames);
        let v = self.eval(mscope, &expr);
        self.frames = frames;
        let mut v = v?;
        v.origin = Some(v.span);
        v.span = span;
        Some(v)
    }
}

/// The functions that make a scan, for messages: "`track`, `polyline`, ... or `ornl`".
fn scan_function_list() -> String {
    let names: Vec<String> = names_making(Makes::Scan)
        .map(|n| format!("`{n}`"))
        .collect();
    match names.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}
